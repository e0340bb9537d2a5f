"""The assembled hand as one STEP: every part's solid (read back from its own STEP file, so
the assembly holds exactly the printed geometry), placed by the skeleton, named and coloured."""

from __future__ import annotations

from pathlib import Path

import cadquery as cq
import numpy as np
from OCP.gp import gp_Trsf

from rimcad.atomic import atomic_path
from rimcad.cad.export import fixed_header


def write_assembly_step(name: str, frames: dict[str, np.ndarray], steps: dict[str, Path],
                        colours: dict[str, tuple[int, int, int]], path: Path) -> None:
    asm = cq.Assembly(name=name)
    for part, frame in frames.items():
        shape = cq.importers.importStep(str(steps[part])).val()
        t = gp_Trsf()
        t.SetValues(*(float(v) for v in np.asarray(frame)[:3].ravel()))
        r, g, b = colours[part]
        asm.add(shape, name=part, loc=cq.Location(t), color=cq.Color(r / 255, g / 255, b / 255))
    with atomic_path(path) as tmp:
        asm.export(str(tmp), exportType="STEP")
        tmp.write_text(fixed_header(tmp.read_text(encoding="utf-8")), encoding="utf-8")
