"""The 3MF file format, as the print plates use it: one core model of mesh objects, every object
on the build plate, written deterministically (a plate's bytes depend on its contents only) and
read back with its package's parts checked."""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import numpy as np

_ZIP_DATE = (2026, 1, 1, 0, 0, 0)  # fixed, so a plate's bytes depend on its contents only
CONTENT_TYPES = ('<?xml version="1.0" encoding="UTF-8"?>\n'
                 '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
                 '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
                 '<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>'
                 '</Types>\n')
RELS = ('<?xml version="1.0" encoding="UTF-8"?>\n'
        '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
        '<Relationship Target="/3D/3dmodel.model" Id="rel0" '
        'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>\n')
MODEL_NS = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"


def model_xml(title: str, placed: list) -> str:
    """The 3MF core model: one mesh object per part (each with ``name``, ``vertices`` in mm on
    the bed and ``faces``), every object on the build plate."""
    out = ['<?xml version="1.0" encoding="UTF-8"?>\n',
           f'<model unit="millimeter" xml:lang="en-US" xmlns="{MODEL_NS}">\n',
           f' <metadata name="Title">{title}</metadata>\n <resources>\n']
    for i, p in enumerate(placed, start=1):
        out.append(f'  <object id="{i}" name="{p.name}" type="model"><mesh><vertices>\n')
        out.append("".join(f'<vertex x="{x:.4f}" y="{y:.4f}" z="{z:.4f}"/>\n' for x, y, z in p.vertices))
        out.append("</vertices><triangles>\n")
        out.append("".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>\n' for a, b, c in p.faces))
        out.append("</triangles></mesh></object>\n")
    out.append(" </resources>\n <build>\n")
    out += [f'  <item objectid="{i}"/>\n' for i in range(1, len(placed) + 1)]
    out.append(" </build>\n</model>\n")
    return "".join(out)


def threemf_bytes(title: str, placed: list) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, text in (("[Content_Types].xml", CONTENT_TYPES), ("_rels/.rels", RELS),
                           ("3D/3dmodel.model", model_xml(title, placed))):
            info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, text.encode("utf-8"))
    return buf.getvalue()


def read_3mf(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """A plate read back: object name → (vertices, triangles). Checks the package's parts."""
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        for required in ("[Content_Types].xml", "_rels/.rels", "3D/3dmodel.model"):
            if required not in names:
                raise ValueError(f"{path.name}: no {required}")
        root = ET.fromstring(z.read("3D/3dmodel.model"))
    ns = {"m": MODEL_NS}
    if root.get("unit") != "millimeter":
        raise ValueError(f"{path.name}: unit {root.get('unit')!r}, expected millimeter")
    out = {}
    for obj in root.findall("m:resources/m:object", ns):
        v = np.array([[float(e.get(k)) for k in "xyz"] for e in obj.findall("m:mesh/m:vertices/m:vertex", ns)])
        f = np.array([[int(e.get(k)) for k in ("v1", "v2", "v3")] for e in obj.findall("m:mesh/m:triangles/m:triangle", ns)])
        out[obj.get("name")] = (v, f)
    built = {int(i.get("objectid")) for i in root.findall("m:build/m:item", ns)}
    if len(built) != len(out):
        raise ValueError(f"{path.name}: {len(out)} objects, {len(built)} on the build plate")
    return out
