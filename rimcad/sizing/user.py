"""A user file (a base parameter file and a person's measurements) and the command line's size
flags; the reader of a parameter file or a user file alike."""

from __future__ import annotations

from pathlib import Path

from rimcad.errors import KEY_CHARS, InputError, shorten
from rimcad.params.load import _Reader, check_name, parse_hand, read_yaml
from rimcad.params.schema import FINGERS, SIDES, HandSpec
from rimcad.skins.measure import Measurements, measure
from rimcad.sizing.solve import scale_hand

USER_KEYS = ("base", "measurements")
USER_OPTIONAL = ("name", "side")
MEASUREMENT_KEYS = ("hand_length_mm", "hand_breadth_mm")
MEASUREMENT_OPTIONAL = ("finger_length_mm", "thumb_length_mm")


def is_user_file(tree: object) -> bool:
    return isinstance(tree, dict) and "base" in tree and "measurements" in tree


def load_user_hand(tree: dict, file: str) -> HandSpec:
    """A user file: ``base`` (a parameter file, relative to this one), ``measurements``, and
    optionally ``side`` and ``name`` (default: the file's name)."""
    r = _Reader(file)
    top = r.mapping(tree, "", USER_KEYS, USER_OPTIONAL)
    base_rel = r.text(top, "base", "")
    base_path = (Path(file).parent / base_rel)
    if not base_path.is_file():
        r.fail("base", "the base parameter file does not exist", base_rel,
               f"a parameter file, relative to {file}, e.g. rim_hand.yaml")
    base = load_hand(base_path, allow_user=False)
    side = r.text(top, "side", "", SIDES) if "side" in top else base.side
    name = r.text(top, "name", "") if "name" in top else Path(file).stem
    if not all(c.isalnum() or c in "_-" for c in name):
        r.fail("name" if "name" in top else "", "must be letters, digits, '_' or '-' (it names the output folder)",
               name, "e.g. my_hand (a file name like my_hand.yaml)")
    mnode = r.mapping(top["measurements"], "measurements", MEASUREMENT_KEYS, MEASUREMENT_OPTIONAL)
    values = {k: r.length(mnode, k, "measurements") for k in MEASUREMENT_KEYS + ("thumb_length_mm",) if k in mnode}
    fingers = {}
    if "finger_length_mm" in mnode:
        fnode = r.mapping(mnode["finger_length_mm"], "measurements.finger_length_mm", (), FINGERS)
        fingers = {f: r.length(fnode, f, "measurements.finger_length_mm") for f in fnode}
    return scale_hand(base, Measurements(finger_length_mm=fingers, **values), name, side, file)


def apply_flags(spec: HandSpec, hand_length_mm: float | None, hand_breadth_mm: float | None,
                side: str | None) -> HandSpec:
    """``rimcad build PARAMS --hand-length --hand-breadth --side``: ``spec`` sized and sided.
    The name says what changed (``rim_hand_L172_B78_left``); the base's own values change
    nothing, not even the name."""
    base_m = measure(spec)
    parts = [spec.name]
    for flag, value, key in (("L", hand_length_mm, "hand_length_mm"), ("B", hand_breadth_mm, "hand_breadth_mm")):
        if value is not None and value != base_m[key]:
            parts.append(f"{flag}{value:g}".replace(".", "p"))
    if side is not None and side != spec.side:
        parts.append(side)
    if len(parts) == 1:
        return spec
    m = Measurements(hand_length_mm=hand_length_mm, hand_breadth_mm=hand_breadth_mm)
    return scale_hand(spec, m, "_".join(parts), side, spec.source, where="--")


def load_hand(path: str | Path, allow_user: bool = True) -> HandSpec:
    """Read and validate a parameter file, or a user file naming its base parameter file and
    measurements (``allow_user=False`` for a base, which must be whole).

    Raises:
        InputError: the file is missing, unreadable, not YAML, or any value breaks a rule.
    """
    file = str(path)
    tree = read_yaml(path, "parameter file", "a readable YAML file, e.g. params/rim_hand.yaml")
    try:
        if is_user_file(tree):
            if not allow_user:
                raise InputError("a base must be a whole parameter set, not another user file", file=file,
                                 key="base", allowed="a parameter file such as params/rim_hand.yaml")
            # Its name is the user file's own name unless it gives one (a file name may hold
            # what a folder name elsewhere cannot); checked here, before the scaling's minute.
            if "name" in tree:
                check_name(_Reader(file), tree, "name", "e.g. my_hand")
            else:
                check_name(_Reader(file), {"name": Path(file).stem}, "name", "a 'name:' key, e.g. name: my_hand")
            return load_user_hand(tree, file)
        return parse_hand(tree, file)
    except InputError as exc:
        if not allow_user:
            exc.in_base = True
        elif getattr(exc, "in_base", False):
            raise _base_refused(exc, file, tree) from None
        raise
    except OSError as exc:  # a user file's base path the file system refuses (a name too long)
        raise InputError(f"the base cannot be read: {exc.strerror or exc}", file=file, key="base",
                         value=tree.get("base"), allowed="a parameter file, e.g. rim_hand.yaml") from None


def _base_refused(exc: InputError, file: str, tree: dict) -> InputError:
    """A user file's base that is not a valid parameter set, told as the user file's mistake:
    its ``base`` key and value, and what is wrong in the base without the base's contents (a
    ``base: /etc/passwd`` must not print the password file)."""
    if hasattr(exc, "unknown_under"):
        under = exc.unknown_under
        where = f" under its key '{shorten(under, KEY_CHARS)}'" if under else " at its top level"
    else:
        where = f" at its key '{shorten(exc.key, KEY_CHARS)}'" if exc.key else ""
    return InputError(f"the base is not a valid parameter set ({exc.message}{where})", file=file, key="base",
                      value=tree.get("base"), allowed="a whole parameter file, e.g. rim_hand.yaml")
