"""The people of a batch: a table of measurements (PEOPLE.csv), or a sample drawn from the
survey the sizing already holds (ANSUR II's women and men, rimcad.sizing.coverage).

A table has one row per person: ``id`` (it names the hand's folder, out/<id>/), the
measurements a user file takes (README, "Sizing a hand to a person"), by the same names:
``hand_length_mm``, ``hand_breadth_mm``, and optionally ``finger_length_mm.index`` (and
``.middle``, ``.ring``, ``.little``), ``thumb_length_mm``; optionally ``side`` (left or right;
empty: the base's) and ``sex`` (kept in the results, read by nothing). A table that cannot be
read as that (a missing or unknown column, a value that is not a number, an id twice) is bad
input, refused whole before anything is built; a person the sizing cannot make a hand for is a
result (rimcad.batch.tasks), not an error.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rimcad.errors import FILE_CHARS, InputError, shorten
from rimcad.params.load import _Reader, check_name
from rimcad.params.schema import FINGERS, SIDES
from rimcad.sizing.coverage import populations

REQUIRED = ("id", "hand_length_mm", "hand_breadth_mm")
FINGER_COLUMNS = tuple(f"finger_length_mm.{f}" for f in FINGERS)
OPTIONAL = (*FINGER_COLUMNS, "thumb_length_mm", "side", "sex")
MAX_PEOPLE = 100_000  # far past a clinic's or a study's table; a bound on what one file makes us plan
MAX_TABLE_BYTES = 20_000_000
SEXES = ("female", "male")
SAMPLE_MM = 1.0  # a sampled measurement is rounded as the survey recorded it (whole mm)


@dataclass(frozen=True)
class Person:
    id: str
    hand_length_mm: float
    hand_breadth_mm: float
    finger_length_mm: dict[str, float] = field(default_factory=dict)
    thumb_length_mm: float | None = None
    side: str | None = None
    sex: str | None = None
    source: str = ""  # where the row came from, for messages: "people.csv row 3"

    def inputs(self) -> dict:
        """The measurements as the results show them (empty ones left out)."""
        out = {"hand_length_mm": self.hand_length_mm, "hand_breadth_mm": self.hand_breadth_mm}
        if self.finger_length_mm:
            out["finger_length_mm"] = dict(self.finger_length_mm)
        for key in ("thumb_length_mm", "side", "sex"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        return out


def read_people(path: str | Path) -> list[Person]:
    """PEOPLE.csv's rows; InputError (the file, the row and column, the value, what is allowed)
    on a table that cannot be read."""
    path = Path(path)
    name = shorten(str(path), FILE_CHARS)
    try:
        if path.stat().st_size > MAX_TABLE_BYTES:
            raise InputError(f"too large ({path.stat().st_size} bytes)", file=name,
                             allowed=f"a table of at most {MAX_TABLE_BYTES} bytes")
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise InputError("no such file", file=name, allowed="a CSV table of people (README, 'Batches')") from None
    except IsADirectoryError:
        raise InputError("is a folder", file=name, allowed="a CSV table of people (README, 'Batches')") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start})", file=name, allowed="a CSV table in UTF-8") from None
    except OSError as exc:
        raise InputError(f"cannot be read: {exc.strerror or exc}", file=name) from None
    try:
        rows = list(csv.reader(text.splitlines()))
    except csv.Error as exc:
        raise InputError(f"not a CSV table: {exc}", file=name) from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if not rows:
        raise InputError("empty", file=name, allowed=f"a header row naming {', '.join(REQUIRED)}, then one row per person")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise InputError(f"the header lacks {', '.join(missing)}", file=name, value=",".join(header),
                         allowed=f"columns {', '.join(REQUIRED)}, optionally {', '.join(OPTIONAL)}")
    for column in header:
        if column not in REQUIRED + OPTIONAL or header.count(column) > 1:
            raise InputError("unknown column" if column not in REQUIRED + OPTIONAL else "column given twice",
                             file=name, key=column or "(empty)", allowed=f"{', '.join(REQUIRED + OPTIONAL)}, each once")
    if len(rows) - 1 > MAX_PEOPLE:
        raise InputError(f"{len(rows) - 1} people", file=name, allowed=f"at most {MAX_PEOPLE} per batch")
    people, seen = [], {}
    for number, cells in enumerate(rows[1:], start=2):
        where = f"{name} row {number}"
        if len(cells) != len(header):
            raise InputError(f"{len(cells)} cells under a header of {len(header)}", file=where,
                             allowed="one cell per column (an empty cell for a measurement not taken)")
        row = {h: c.strip() for h, c in zip(header, cells)}
        person = _person(row, where)
        if person.id in seen:
            raise InputError(f"id given twice (first at row {seen[person.id]})", file=where, key="id", value=person.id,
                             allowed="one row per person")
        seen[person.id] = number
        people.append(person)
    return people


def _person(row: dict[str, str], where: str) -> Person:
    check_name(_Reader(where), row, "id", "e.g. p001 (it names the hand's folder, out/<id>/)")

    def length(column: str, required: bool) -> float | None:
        text = row.get(column, "")
        if not text:
            if required:
                raise InputError("empty", file=where, key=column, allowed="a length in mm")
            return None
        try:
            value = float(text)
        except ValueError:
            raise InputError("not a number", file=where, key=column, value=text, allowed="a length in mm") from None
        if not math.isfinite(value) or value <= 0:
            raise InputError("must be a positive length", file=where, key=column, value=text, allowed="> 0 mm")
        return value

    side = row.get("side") or None
    if side is not None and side not in SIDES:
        raise InputError("invalid", file=where, key="side", value=side, allowed=f"one of {list(SIDES)}, or empty")
    sex = row.get("sex") or None
    fingers = {c.split(".")[1]: v for c in FINGER_COLUMNS if (v := length(c, False)) is not None}
    return Person(row["id"], length("hand_length_mm", True), length("hand_breadth_mm", True), fingers,
                  length("thumb_length_mm", False), side, sex, where)


def sample_people(n: int, seed: int) -> list[Person]:
    """``n`` people drawn from the survey: each a woman or a man with even odds, their hand
    length and breadth from that sex's bivariate normal (means, SDs and correlation of
    rimcad/data/ansur2_hand_stats.csv), rounded to whole mm as the survey measured them, and a
    left or a right hand with even odds (the hand a prosthesis replaces). The same ``n`` and
    ``seed`` draw the same people (numpy's PCG64), ids p001, p002, ..."""
    if not 1 <= n <= MAX_PEOPLE:
        raise InputError("out of range", key="--sample", value=n, allowed=f"1 to {MAX_PEOPLE} people")
    pops = populations()
    rng = np.random.default_rng(seed)
    width = max(3, len(str(n)))
    people = []
    for i in range(n):
        sex = SEXES[int(rng.integers(2))]
        p = pops[sex]
        cov = [[p.length_sd ** 2, p.r * p.length_sd * p.breadth_sd], [p.r * p.length_sd * p.breadth_sd, p.breadth_sd ** 2]]
        length, breadth = rng.multivariate_normal([p.length_mean, p.breadth_mean], cov)
        side = SIDES[int(rng.integers(2))]
        people.append(Person(f"p{i + 1:0{width}d}", float(np.round(length / SAMPLE_MM) * SAMPLE_MM),
                             float(np.round(breadth / SAMPLE_MM) * SAMPLE_MM), side=side, sex=sex,
                             source=f"sample of {n} (seed {seed}), person {i + 1}"))
    return people


def people_csv(people: list[Person]) -> str:
    """A table :func:`read_people` reads back as these people (a sample kept, to be rebuilt or edited)."""
    import io

    columns = [*REQUIRED, *OPTIONAL]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(columns)
    for p in people:
        row = {"id": p.id, "hand_length_mm": f"{p.hand_length_mm:g}", "hand_breadth_mm": f"{p.hand_breadth_mm:g}",
               "thumb_length_mm": "" if p.thumb_length_mm is None else f"{p.thumb_length_mm:g}",
               "side": p.side or "", "sex": p.sex or "",
               **{f"finger_length_mm.{f}": f"{v:g}" for f, v in p.finger_length_mm.items()}}
        writer.writerow([row.get(c, "") for c in columns])
    return out.getvalue()
