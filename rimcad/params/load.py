"""YAML → :class:`HandSpec`, with one precise message per mistake.

Every error names the file, the key path (``fingers.ring.width_mm.pip``), the value found and
what is allowed, and is raised before anything is drawn or written.
"""

from __future__ import annotations

import math
from pathlib import Path

import yaml

from rimcad.errors import InputError, show_value
from rimcad.params import rules
from rimcad.params.schema import (FINGER_JOINTS, FINGERS, SIDES, STATIONS, THUMB_JOINTS, THUMB_STATIONS,
                                  ActuatorSpec, AlignmentSpec, BallJointSpec, CmcSpec, FingerSpec, HandSpec,
                                  JointSpec, MaterialSpec, MeshSpec, NitinolSpec, PalmSpec, SkinMaterialSpec, TendonSpec,
                                  ThumbSpec)
from rimcad.params.skin import SKIN_KEYS, dump_skin, parse_skin


class _Reader:
    """Typed access to a parsed YAML tree that reports the offending key path."""

    def __init__(self, file: str):
        self.file = file

    def fail(self, path: str, message: str, value: object = None, allowed: str | None = None):
        raise InputError(message, file=self.file, key=path or None, value=value, allowed=allowed)

    def mapping(self, node: object, path: str, keys: tuple[str, ...],
                optional: tuple[str, ...] = ()) -> dict:
        if not isinstance(node, dict):
            self.fail(path, "must be a mapping", node, f"a mapping with keys {list(keys)}")
        unknown = [k for k in node if k not in keys and k not in optional]
        if unknown:
            # A key is shown as YAML gave it: text as it is, anything else (a number, a date,
            # null) as its value would be.
            name = unknown[0] if isinstance(unknown[0], str) else show_value(unknown[0])
            where = f"{path}.{name}" if path else name
            exc = InputError("unknown key", file=self.file, key=where, allowed=f"one of {list(keys + optional)}")
            exc.unknown_under = path  # where the key is: a base's own key names are its contents
            raise exc
        missing = [k for k in keys if k not in node]
        if missing:
            where = f"{path}.{missing[0]}" if path else missing[0]
            self.fail(where, "missing key", None, "the key must be given")
        return node

    def number(self, node: dict, key: str, path: str, lo: float | None = None,
               hi: float | None = None, lo_open: bool = False, unit: str = "") -> float:
        where = f"{path}.{key}" if path else key
        value = node[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(where, "must be a number", value, _bounds(lo, hi, lo_open, unit) or "a finite number")
        if isinstance(value, int) and abs(value) > MAX_INTEGER:  # 10**400 is no float at all
            self.fail(where, "too large", value, _bounds(lo, hi, lo_open, unit) or f"at most {MAX_INTEGER:.0e} in size")
        if not math.isfinite(value):
            self.fail(where, "must be a number", value, _bounds(lo, hi, lo_open, unit) or "a finite number")
        if (lo is not None and (value < lo or (lo_open and value == lo))) or (hi is not None and value > hi):
            self.fail(where, "out of range", value, _bounds(lo, hi, lo_open, unit))
        return float(value)

    def length(self, node: dict, key: str, path: str, hi: float | None = None) -> float:
        return self.number(node, key, path, lo=0.0, hi=hi, lo_open=True, unit="mm")

    def text(self, node: dict, key: str, path: str, choices: tuple[str, ...] | None = None) -> str:
        where = f"{path}.{key}" if path else key
        value = node[key]
        if not isinstance(value, str) or not value.strip():
            self.fail(where, "must be a non-empty string", value, "text" if not choices else f"one of {list(choices)}")
        if choices and value not in choices:
            self.fail(where, "invalid", value, f"one of {list(choices)}")
        return value

    def numbers(self, node: dict, key: str, path: str, count: int) -> tuple[float, ...]:
        where = f"{path}.{key}" if path else key
        value = node[key]
        if not isinstance(value, list) or len(value) != count:
            self.fail(where, f"must be a list of {count} numbers", value, f"[{', '.join(['number'] * count)}]")
        return tuple(self.number({str(i): v}, str(i), where) for i, v in enumerate(value))


# Integers beyond this are out of every range here, and past about 10**308 no float holds them
# (float() and math.isfinite() raise OverflowError).
MAX_INTEGER = 10**15


def _bounds(lo, hi, lo_open, unit) -> str:
    u = f" {unit}" if unit else ""
    if lo is not None and hi is not None:
        return f"{'>' if lo_open else '≥'} {lo:g}{u} and ≤ {hi:g}{u}"
    if lo is not None:
        return f"{'>' if lo_open else '≥'} {lo:g}{u}"
    if hi is not None:
        return f"≤ {hi:g}{u}"
    return ""


# A hand's name names its folders and files (out/<name>/, assembly/<name>.step, its staged
# '.<name>.step.<random>.part'): ASCII, so every file system and archive holds it, and short
# enough that the longest of those stays far inside a file name's 255 bytes.
NAME_CHARS = 64
NAME_ALLOWED = "ASCII letters, digits, '_' or '-'"


def check_name(r: "_Reader", node: dict, key: str, example: str) -> str:
    """The hand's name from ``node[key]``, refused unless it can name a folder anywhere."""
    name = r.text(node, key, "")
    if not all(c.isascii() and (c.isalnum() or c in "_-") for c in name):
        r.fail(key, f"must be {NAME_ALLOWED} (it names the output folder)", name, example)
    if len(name) > NAME_CHARS:
        r.fail(key, f"longer than {NAME_CHARS} characters (it names the output folder and files)", name,
               f"at most {NAME_CHARS} characters, {example}")
    return name


TOP_KEYS = ("name", "side", "joints", "fingers", "thumb", "palm", "nitinol", "tendon", "actuator", "alignment", "print",
            "skin", "mesh")
CMC_JOINTS = ("fixed", "rolling")


def load_hand(path: str | Path) -> HandSpec:
    """Read and validate a whole parameter file (a user file, which names a base and a person's
    measurements, is read by :func:`rimcad.sizing.load_hand`).

    Raises:
        InputError: the file is missing, unreadable, not YAML, or any value breaks a rule.
    """
    return parse_hand(read_yaml(path, "parameter file", "a readable YAML file, e.g. params/rim_hand.yaml"), str(path))


# Bounds on a parameter file (design choice: the default file is 15 kB, about 500 values and
# 5 levels deep; these leave room for comments and a far larger hand, and refuse what only a
# mistake or an attack gives: a file of megabytes, a YAML alias bomb, nesting that exhausts
# the YAML reader's recursion).
MAX_FILE_BYTES = 1_000_000
MAX_DEPTH = 32
MAX_VALUES = 100_000
MAX_INT_DIGITS = 1000


class _Refused(yaml.YAMLError):
    """A document the bounded reader refuses, with where and why."""

    def __init__(self, mark, problem: str, allowed: str):
        super().__init__(problem)
        self.problem_mark, self.problem, self.allowed = mark, problem, allowed


class _BoundedLoader(yaml.SafeLoader):
    """PyYAML's safe loader with bounds: nesting depth, the number of values once aliases are
    expanded (an alias stands for a copy of its anchor's whole value: a few lines of nested
    aliases stand for billions), and no key given twice in one mapping (PyYAML keeps the
    last silently: ``side: right`` then ``side: left`` built a left hand)."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._values = 0  # values the document holds with every alias expanded
        self._sizes: dict[int, int] = {}  # a node's expanded size, by id

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            mark = self.peek_event().start_mark
            node = super().compose_node(parent, index)
            self._count(self._sizes.get(id(node), 1), mark)
            return node
        mark = self.peek_event().start_mark
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise _Refused(mark, f"nested more than {MAX_DEPTH} levels deep", f"at most {MAX_DEPTH} levels of nesting")
        before = self._values
        node = super().compose_node(parent, index)
        self._depth -= 1
        self._count(1, mark)
        self._sizes[id(node)] = self._values - before
        return node

    def _count(self, n: int, mark) -> None:
        self._values += n
        if self._values > MAX_VALUES:
            raise _Refused(mark, f"the document expands to more than {MAX_VALUES:,} values (YAML aliases repeat "
                                 "their anchor's whole value)", f"at most {MAX_VALUES:,} values, aliases expanded")

    def construct_yaml_int(self, node):
        digits = len(node.value)
        if digits > MAX_INT_DIGITS:  # past Python's own limit int() raises a bare ValueError
            raise _Refused(node.start_mark, f"an integer of {digits:,} digits", "numbers of an ordinary size")
        return super().construct_yaml_int(node)

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # '<<: *defaults' then a key of its own: the override YAML means
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.setdefault(key, key_node.start_mark)
                except TypeError:
                    continue  # unhashable: PyYAML's own error names it
                if first is not key_node.start_mark:
                    raise _Refused(key_node.start_mark, f"key {show_value(key)} given twice (first on line "
                                                        f"{first.line + 1})", "each key once in a mapping")
        return super().construct_mapping(node, deep)


_BoundedLoader.add_constructor("tag:yaml.org,2002:int", _BoundedLoader.construct_yaml_int)


def read_yaml(path: str | Path, what: str, allowed: str) -> object:
    """A YAML file's tree, read within bounds; InputError naming ``path`` for a missing,
    unreadable, oversized, malformed or unbounded document (``what`` names the file's role in
    the messages, ``allowed`` what it should be)."""
    file = str(path)
    p = Path(path)
    try:
        if not p.exists():
            raise InputError(f"{what} does not exist", file=file, allowed=allowed)
        if not p.is_file():
            raise InputError(f"not a regular file ({'a folder' if p.is_dir() else 'a device or pipe'})", file=file,
                             allowed=allowed)
        with p.open("rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror or exc}", file=file, allowed=allowed) from None
    if len(data) > MAX_FILE_BYTES:
        raise InputError(f"the file is larger than {MAX_FILE_BYTES:,} bytes", file=file,
                         allowed=f"a parameter file under {MAX_FILE_BYTES:,} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"cannot read the file: not UTF-8 text (byte {exc.start})", file=file,
                         allowed="a readable UTF-8 YAML file") from None
    try:
        return yaml.load(text, Loader=_BoundedLoader)  # noqa: S506 (a SafeLoader, bounded)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        if isinstance(exc, _Refused):
            raise InputError(f"{where}{exc.problem}", file=file, allowed=exc.allowed) from None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(f"{where}malformed YAML: {problem}", file=file, allowed="valid YAML") from None
    except (RecursionError, MemoryError):  # a guard: the depth bound stops both first
        raise InputError("the document is too large or too deeply nested", file=file, allowed="valid YAML") from None


def parse_hand(tree: object, file: str = "<parameters>", check: bool = True) -> HandSpec:
    """A parameter tree as a spec; ``check=False`` skips the rules across values (for measuring
    a trial layout, rimcad.sizing), never the per-value ones."""
    r = _Reader(file)
    top = r.mapping(tree, "", TOP_KEYS)
    name = check_name(r, top, "name", "e.g. rim_hand")
    side = r.text(top, "side", "", SIDES)

    jnode = r.mapping(top["joints"], "joints", FINGER_JOINTS)
    joints = {}
    for j in FINGER_JOINTS:
        path = f"joints.{j}"
        keys = ("rolling_radius_mm", "rom_deg") + (("coupling_radius_mm",) if j != "mcp" else ())
        node = r.mapping(jnode[j], path, keys)
        radius = r.length(node, "rolling_radius_mm", path)
        human_max = rules.human_rom_max_deg(j)
        lo, hi = r.numbers(node, "rom_deg", path, 2)
        for value, label in ((lo, "0"), (hi, "1")):
            if not 0.0 <= value <= human_max:
                r.fail(f"{path}.rom_deg.{label}", "range of motion outside the human range (Table 6)",
                       value, f"0 to {human_max:g} deg")
        if hi <= lo:
            r.fail(f"{path}.rom_deg", "the range must increase", [lo, hi], "[min, max] with min < max")
        coupling = r.length(node, "coupling_radius_mm", path) if j != "mcp" else None
        joints[j] = JointSpec(j, radius, (lo, hi), coupling)

    fnode = r.mapping(top["fingers"], "fingers", FINGERS)
    fingers = {f: _finger(r, fnode[f], f) for f in FINGERS}
    thumb = _thumb(r, top["thumb"])

    path = "nitinol"
    n = r.mapping(top[path], path, ("diameter_mm", "bore_clearance_mm", "youngs_modulus_gpa",
                                     "crimp_sleeve_diameter_mm", "crimp_sleeve_length_mm",
                                     "crimp_clearance_mm", "mcp_pair_spacing_mm", "free_end_length_mm"))
    nitinol = NitinolSpec(
        diameter_mm=r.length(n, "diameter_mm", path, hi=3.0),
        bore_clearance_mm=r.length(n, "bore_clearance_mm", path, hi=1.0),
        youngs_modulus_gpa=r.number(n, "youngs_modulus_gpa", path, lo=0.0, lo_open=True, hi=250.0, unit="GPa"),
        crimp_sleeve_diameter_mm=r.length(n, "crimp_sleeve_diameter_mm", path),
        crimp_sleeve_length_mm=r.length(n, "crimp_sleeve_length_mm", path),
        crimp_clearance_mm=r.length(n, "crimp_clearance_mm", path, hi=1.0),
        mcp_pair_spacing_mm=r.length(n, "mcp_pair_spacing_mm", path),
        free_end_length_mm=r.length(n, "free_end_length_mm", path),
    )
    if nitinol.crimp_sleeve_diameter_mm <= nitinol.bore_diameter_mm:
        r.fail("nitinol.crimp_sleeve_diameter_mm", "the crimp sleeve must be wider than the wire's bore",
               nitinol.crimp_sleeve_diameter_mm, f"> {nitinol.bore_diameter_mm:g} mm")
    if nitinol.mcp_pair_spacing_mm <= nitinol.bore_diameter_mm:
        r.fail("nitinol.mcp_pair_spacing_mm", "the two MCP wires' bores would merge",
               nitinol.mcp_pair_spacing_mm, f"> {nitinol.bore_diameter_mm:g} mm")

    path = "tendon"
    t = r.mapping(top[path], path, ("diameter_mm", "channel_clearance_mm", "exit_setback_mm",
                                     "lumbrical_lateral_mm", "coupling_lateral_mm", "anchor_length_mm",
                                     "knot_pocket_diameter_mm"))
    tendon = TendonSpec(
        diameter_mm=r.length(t, "diameter_mm", path, hi=3.0),
        channel_clearance_mm=r.length(t, "channel_clearance_mm", path, hi=1.0),
        exit_setback_mm=r.number(t, "exit_setback_mm", path, lo=0.0, unit="mm"),
        lumbrical_lateral_mm=r.length(t, "lumbrical_lateral_mm", path),
        coupling_lateral_mm=r.length(t, "coupling_lateral_mm", path),
        anchor_length_mm=r.length(t, "anchor_length_mm", path),
        knot_pocket_diameter_mm=r.length(t, "knot_pocket_diameter_mm", path),
    )
    if tendon.knot_pocket_diameter_mm <= tendon.channel_diameter_mm:
        r.fail("tendon.knot_pocket_diameter_mm", "the knot pocket must be wider than the channel",
               tendon.knot_pocket_diameter_mm, f"> {tendon.channel_diameter_mm:g} mm")

    path = "palm"
    pm = r.mapping(top[path], path, tuple(PalmSpec.__dataclass_fields__))
    palm = PalmSpec(**{k: r.length(pm, k, path, hi=100.0) for k in PalmSpec.__dataclass_fields__})

    path = "actuator"
    act = r.mapping(top[path], path, ("stall_torque_nm", "spool_radius_mm", "routing_length_mm"))
    actuator = ActuatorSpec(r.number(act, "stall_torque_nm", path, lo=0.0, lo_open=True, hi=50.0, unit="N·m"),
                            r.length(act, "spool_radius_mm", path, hi=100.0),
                            r.length(act, "routing_length_mm", path, hi=2000.0))

    path = "alignment"
    a = r.mapping(top[path], path, ("tongue_width_mm", "tongue_height_mm", "clearance_mm"))
    alignment = AlignmentSpec(r.length(a, "tongue_width_mm", path), r.length(a, "tongue_height_mm", path),
                              r.length(a, "clearance_mm", path, hi=1.0))

    pr = r.mapping(top["print"], "print", ("material", "density_g_cm3", "min_wall_mm"), optional=("bed_mm", "infill_percent"))
    print_material = MaterialSpec(r.text(pr, "material", "print"),
                                  r.number(pr, "density_g_cm3", "print", lo=0.3, hi=8.0, unit="g/cm³"))
    min_wall = r.number(pr, "min_wall_mm", "print", lo=0.4, hi=5.0, unit="mm")
    bed = _bed(r, pr)
    infill = _infill(r, pr)
    sk = r.mapping(top["skin"], "skin", SKIN_KEYS)
    # Modulus bounds: castable skin silicones, from the softest Ecoflex (00-10, 100 % modulus
    # 55 kPa) to Dragon Skin 30 (593 kPa), with room either side.
    skin = SkinMaterialSpec(r.text(sk, "material", "skin"),
                            r.number(sk, "density_g_cm3", "skin", lo=0.5, hi=3.0, unit="g/cm³"),
                            r.number(sk, "modulus_kpa", "skin", lo=10.0, hi=2000.0, unit="kPa"))
    casting = parse_skin(r, sk, min_wall)
    m = r.mapping(top["mesh"], "mesh", ("tolerance_mm", "angular_tolerance_rad"))
    mesh = MeshSpec(r.number(m, "tolerance_mm", "mesh", lo=0.005, hi=1.0, unit="mm"),
                    r.number(m, "angular_tolerance_rad", "mesh", lo=0.01, hi=1.0, unit="rad"))

    spec = HandSpec(name=name, side=side, joints=joints, fingers=fingers, thumb=thumb, nitinol=nitinol,
                    tendon=tendon, actuator=actuator, palm=palm, alignment=alignment, print_material=print_material,
                    min_wall_mm=min_wall, bed_mm=bed, infill_percent=infill, skin_material=skin, mesh=mesh, skin=casting, source=file)
    if check:
        rules.check_hand(spec)
    return spec


# A bed from a small delta printer's to a large-format one; an older parameter file without
# the key gets a common 220 × 220 mm bed (the Ender-3 class; a Prusa MK4's is 250 × 210).
BED_RANGE_MM = (50.0, 1000.0)
DEFAULT_BED_MM = (220.0, 220.0)


def _bed(r: _Reader, pr: dict) -> tuple[float, float]:
    if "bed_mm" not in pr:
        return DEFAULT_BED_MM
    lo, hi = BED_RANGE_MM
    value = pr["bed_mm"]
    allowed = f"[x, y], each ≥ {lo:g} and ≤ {hi:g} mm"
    if not isinstance(value, list) or len(value) != 2 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and abs(v) <= MAX_INTEGER and math.isfinite(v)
            for v in value):
        r.fail("print.bed_mm", "must be two numbers, the bed's size in x and y", value, allowed)
    if not all(lo <= v <= hi for v in value):
        r.fail("print.bed_mm", "out of range", value, allowed)
    return (float(value[0]), float(value[1]))


# Older parameter files without the key get the README's "Printing" 20 % for the molds and
# params/rim_hand.yaml's 40 % for the skeleton (its comment gives the reason).
DEFAULT_INFILL_PERCENT = {"skeleton": 40.0, "molds": 20.0}


def _infill(r: _Reader, pr: dict) -> dict[str, float]:
    if "infill_percent" not in pr:
        return dict(DEFAULT_INFILL_PERCENT)
    node = r.mapping(pr["infill_percent"], "print.infill_percent", tuple(DEFAULT_INFILL_PERCENT))
    # 0 % prints walls and skins only (the slicer accepts it); 100 % is solid.
    return {k: r.number(node, k, "print.infill_percent", lo=0.0, hi=100.0, unit="%") for k in DEFAULT_INFILL_PERCENT}


def _finger(r: _Reader, node: object, finger: str) -> FingerSpec:
    path = f"fingers.{finger}"
    f = r.mapping(node, path, ("proximal_length_mm", "middle_length_mm", "distal_length_mm",
                               "metacarpal_length_mm", "carpal_offset_mm", "base_mm", "splay_deg",
                               "roll_deg", "cmc", "width_mm", "height_mm"))
    sections = {}
    for key in ("width_mm", "height_mm"):
        s = r.mapping(f[key], f"{path}.{key}", STATIONS)
        sections[key] = {st: r.length(s, st, f"{path}.{key}", hi=60.0) for st in STATIONS}
    return FingerSpec(
        name=finger,
        proximal_length_mm=r.length(f, "proximal_length_mm", path, hi=150.0),
        middle_length_mm=r.length(f, "middle_length_mm", path, hi=150.0),
        distal_length_mm=r.length(f, "distal_length_mm", path, hi=150.0),
        metacarpal_length_mm=r.length(f, "metacarpal_length_mm", path, hi=200.0),
        carpal_offset_mm=r.number(f, "carpal_offset_mm", path, lo=0.0, hi=60.0, unit="mm"),
        base_mm=r.numbers(f, "base_mm", path, 3),
        splay_deg=r.number(f, "splay_deg", path, lo=-30.0, hi=30.0, unit="deg"),
        roll_deg=r.number(f, "roll_deg", path, lo=-45.0, hi=45.0, unit="deg"),
        cmc=_cmc(r, f["cmc"], f"{path}.cmc"),
        width_mm=sections["width_mm"],
        height_mm=sections["height_mm"],
    )


def _rolling_joint(r: _Reader, node: object, path: str, name: str, human_max: float) -> JointSpec:
    node = r.mapping(node, path, ("rolling_radius_mm", "rom_deg"))
    lo, hi = r.numbers(node, "rom_deg", path, 2)
    for value, label in ((lo, "0"), (hi, "1")):
        if not 0.0 <= value <= human_max:
            r.fail(f"{path}.rom_deg.{label}", "range of motion outside the human range", value, f"0 to {human_max:g} deg")
    if hi <= lo:
        r.fail(f"{path}.rom_deg", "the range must increase", [lo, hi], "[min, max] with min < max")
    return JointSpec(name, r.length(node, "rolling_radius_mm", path, hi=30.0), (lo, hi), None)


# Human thumb flexion ranges, bounds for the thumb's MCP and IP (design choice: generous
# bounds, the paper's Table 6 covers the fingers only).
THUMB_HUMAN_MAX_DEG = {"mcp": 90.0, "ip": 90.0}
# The thinnest wall of a stock stainless tube of this size (4 mm × 0.5 mm is common).
MIN_TUBE_WALL_MM = 0.25


def _thumb(r: _Reader, node: object) -> ThumbSpec:
    path = "thumb"
    t = r.mapping(node, path, ("metacarpal_length_mm", "proximal_length_mm", "distal_length_mm", "joints", "cmc",
                               "width_mm", "height_mm"))
    jn = r.mapping(t["joints"], f"{path}.joints", THUMB_JOINTS)
    joints = {j: _rolling_joint(r, jn[j], f"{path}.joints.{j}", j, THUMB_HUMAN_MAX_DEG[j]) for j in THUMB_JOINTS}
    cpath = f"{path}.cmc"
    c = r.mapping(t["cmc"], cpath, tuple(BallJointSpec.__dataclass_fields__))
    angles = {k: r.number(c, k, cpath, lo=-90.0, hi=90.0, unit="deg") for k in ("splay_deg", "roll_deg", "flexion_deg")}
    cmc = BallJointSpec(
        centre_mm=r.numbers(c, "centre_mm", cpath, 3), **angles,
        rom_deg=r.number(c, "rom_deg", cpath, lo=0.0, lo_open=True, hi=90.0, unit="deg"),
        **{k: r.length(c, k, cpath, hi=60.0) for k in ("bearing_outer_diameter_mm", "bearing_width_mm",
                                                       "bearing_bore_mm", "shaft_diameter_mm", "shaft_bore_mm",
                                                       "shaft_fit_clearance_mm", "shaft_engagement_mm",
                                                       "base_gap_mm")},
        bearing_tilt_deg=r.number(c, "bearing_tilt_deg", cpath, lo=0.0, lo_open=True, hi=45.0, unit="deg"))
    if cmc.shaft_diameter_mm > cmc.bearing_bore_mm:
        r.fail(f"{cpath}.shaft_diameter_mm", "the shaft must pass through the bearing's bore", cmc.shaft_diameter_mm,
               f"≤ {cmc.bearing_bore_mm:g} mm")
    if cmc.shaft_bore_mm > cmc.shaft_diameter_mm - 2 * MIN_TUBE_WALL_MM:
        r.fail(f"{cpath}.shaft_bore_mm", "the shaft's tube needs a wall", cmc.shaft_bore_mm,
               f"≤ {cmc.shaft_diameter_mm - 2 * MIN_TUBE_WALL_MM:g} mm (shaft_diameter_mm less "
               f"2 × {MIN_TUBE_WALL_MM:g} mm)")
    sections = {}
    for key in ("width_mm", "height_mm"):
        s = r.mapping(t[key], f"{path}.{key}", THUMB_STATIONS)
        sections[key] = {st: r.length(s, st, f"{path}.{key}", hi=60.0) for st in THUMB_STATIONS}
    return ThumbSpec(name="thumb", metacarpal_length_mm=r.length(t, "metacarpal_length_mm", path, hi=150.0),
                     proximal_length_mm=r.length(t, "proximal_length_mm", path, hi=150.0),
                     distal_length_mm=r.length(t, "distal_length_mm", path, hi=150.0),
                     joints=joints, cmc=cmc, width_mm=sections["width_mm"], height_mm=sections["height_mm"])


def _cmc(r: _Reader, node: object, path: str) -> CmcSpec:
    if not isinstance(node, dict) or "joint" not in node:
        r.fail(f"{path}.joint" if isinstance(node, dict) else path, "missing key" if isinstance(node, dict)
               else "must be a mapping", None if isinstance(node, dict) else node, f"joint: one of {list(CMC_JOINTS)}")
    joint = r.text(node, "joint", path, CMC_JOINTS)
    if joint == "fixed":
        r.mapping(node, path, ("joint",))
        return CmcSpec("fixed")
    node = r.mapping(node, path, ("joint", "rolling_radius_mm", "rom_deg"))
    top = rules.cmc_rom_max_deg()
    lo, hi = r.numbers(node, "rom_deg", path, 2)
    for value, label in ((lo, "0"), (hi, "1")):
        if not 0.0 <= value <= top:
            r.fail(f"{path}.rom_deg.{label}", "CMC flexion outside the paper's range (Table 2)", value,
                   f"0 to {top:g} deg")
    if hi <= lo:
        r.fail(f"{path}.rom_deg", "the range must increase", [lo, hi], "[min, max] with min < max")
    return CmcSpec("rolling", r.length(node, "rolling_radius_mm", path, hi=30.0), (lo, hi))


def dump_hand(spec: HandSpec) -> dict:
    """The parameter tree of a spec, in the YAML file's own layout: ``parse_hand`` reads it
    back to an equal spec. A build writes it beside its manifest."""
    def finger(f: FingerSpec) -> dict:
        return {"proximal_length_mm": f.proximal_length_mm, "middle_length_mm": f.middle_length_mm,
                "distal_length_mm": f.distal_length_mm, "metacarpal_length_mm": f.metacarpal_length_mm,
                "carpal_offset_mm": f.carpal_offset_mm, "base_mm": list(f.base_mm), "splay_deg": f.splay_deg,
                "roll_deg": f.roll_deg, "cmc": cmc(f.cmc),
                "width_mm": dict(f.width_mm), "height_mm": dict(f.height_mm)}

    def cmc(c: CmcSpec) -> dict:
        if c.joint == "fixed":
            return {"joint": "fixed"}
        return {"joint": c.joint, "rolling_radius_mm": c.rolling_radius_mm, "rom_deg": list(c.rom_deg)}

    joints = {}
    for name, j in spec.joints.items():
        joints[name] = {"rolling_radius_mm": j.rolling_radius_mm, "rom_deg": list(j.rom_deg)}
        if j.coupling_radius_mm is not None:
            joints[name]["coupling_radius_mm"] = j.coupling_radius_mm
    th = spec.thumb
    cmc1 = {k: getattr(th.cmc, k) for k in BallJointSpec.__dataclass_fields__}
    cmc1["centre_mm"] = list(th.cmc.centre_mm)
    thumb = {"metacarpal_length_mm": th.metacarpal_length_mm, "proximal_length_mm": th.proximal_length_mm,
             "distal_length_mm": th.distal_length_mm,
             "joints": {k: {"rolling_radius_mm": j.rolling_radius_mm, "rom_deg": list(j.rom_deg)}
                        for k, j in th.joints.items()},
             "cmc": cmc1, "width_mm": dict(th.width_mm), "height_mm": dict(th.height_mm)}
    return {
        "name": spec.name, "side": spec.side, "joints": joints,
        "fingers": {name: finger(f) for name, f in spec.fingers.items()}, "thumb": thumb,
        "nitinol": {k: getattr(spec.nitinol, k) for k in NitinolSpec.__dataclass_fields__},
        "tendon": {k: getattr(spec.tendon, k) for k in TendonSpec.__dataclass_fields__},
        "actuator": {k: getattr(spec.actuator, k) for k in ActuatorSpec.__dataclass_fields__},
        "palm": {k: getattr(spec.palm, k) for k in PalmSpec.__dataclass_fields__},
        "alignment": {k: getattr(spec.alignment, k) for k in AlignmentSpec.__dataclass_fields__},
        "print": {"material": spec.print_material.name, "density_g_cm3": spec.print_material.density_g_cm3,
                  "min_wall_mm": spec.min_wall_mm, "bed_mm": list(spec.bed_mm),
                  "infill_percent": dict(spec.infill_percent)},
        "skin": {"material": spec.skin_material.name, "density_g_cm3": spec.skin_material.density_g_cm3,
                 "modulus_kpa": spec.skin_material.modulus_kpa,
                 **dump_skin(spec.skin)},
        "mesh": {"tolerance_mm": spec.mesh.tolerance_mm, "angular_tolerance_rad": spec.mesh.angular_tolerance_rad},
    }
