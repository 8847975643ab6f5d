"""Check what a ``tapgrowth reproduce`` run wrote, with the installed tapgrowth.

Usage: python .ci/check_outputs.py OUTDIR [ID,ID...]   (no ids: every figure)

Every figure module must be importable (none skipped as absent), each selected figure's PNG
must exist, and so must paper_checks.csv and index.html.  Prints where tapgrowth was imported
from, so that the log shows which install ran.
"""

from __future__ import annotations

import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    import tapgrowth
    from tapgrowth.reproduce import FIGURE_MODULES, figure_modules

    out = Path(argv[0])
    mods = figure_modules()
    print(f"tapgrowth {tapgrowth.__version__} from {Path(tapgrowth.__file__).parent}")
    problems = []
    if len(mods) != len(FIGURE_MODULES):
        problems.append(f"{len(FIGURE_MODULES) - len(mods)} figure module(s) not importable")
    ids = argv[1].split(",") if len(argv) > 1 else list(mods)
    for name in [*(f"{i}.png" for i in ids), "paper_checks.csv", "index.html"]:
        p = out / name
        if not p.is_file() or p.stat().st_size == 0:
            problems.append(f"{p}: missing or empty")
    for p in problems:
        print(f"check_outputs: {p}", file=sys.stderr)
    if not problems:
        print(f"check_outputs: {out}: {len(ids)} figure(s), paper_checks.csv, index.html")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
