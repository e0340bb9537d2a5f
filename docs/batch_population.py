"""Draw the README's population plot (docs/batch_population.svg) from a batch's folder: the
same drawing as its batch.html's (rimcad.batch.results.population_svg), from its kept rows.

    python docs/batch_population.py DIR [--out docs/batch_population.svg]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rimcad.batch.results import population_svg
from rimcad.batch.tasks import ROWS_DIR

HERE = Path(__file__).resolve().parent


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dir", type=Path, help="a folder rimcad batch wrote")
    p.add_argument("--out", type=Path, default=HERE / "batch_population.svg")
    a = p.parse_args(argv)
    rows = [json.loads(f.read_text(encoding="utf-8")) for f in sorted((a.dir / ROWS_DIR).glob("*.json"))]
    if not rows:
        print(f"no rows under {a.dir / ROWS_DIR}", file=sys.stderr)
        return 2
    a.out.write_text(population_svg(rows), encoding="utf-8")
    print(f"{a.out}: {len(rows)} people")
    return 0


if __name__ == "__main__":
    sys.exit(main())
