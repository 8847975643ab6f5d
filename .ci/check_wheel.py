"""Check a built wheel's contents against the source tree.

Usage: python3 .ci/check_wheel.py WHEEL SRC_ROOT

Every file of ``SRC_ROOT/src/tapgrowth`` that git tracks (code and every data file a command
reads at run time) must be in the wheel, and the wheel must hold nothing else under
``tapgrowth/`` (no caches, no stray build products).
"""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path


def main(argv: list[str]) -> int:
    wheel, root = Path(argv[0]), Path(argv[1])
    tracked = subprocess.run(
        ["git", "-C", str(root), "ls-files", "src/tapgrowth"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    want = {p.removeprefix("src/") for p in tracked}
    with zipfile.ZipFile(wheel) as z:
        have = {n for n in z.namelist() if n.startswith("tapgrowth/")}
    missing, extra = sorted(want - have), sorted(have - want)
    for p in missing:
        print(f"check_wheel: {wheel.name}: missing {p}", file=sys.stderr)
    for p in extra:
        print(f"check_wheel: {wheel.name}: not in the source tree: {p}", file=sys.stderr)
    if not missing and not extra:
        data = sorted(p for p in have if not p.endswith(".py"))
        print(f"check_wheel: {wheel.name}: {len(have)} files, as tracked; data: {', '.join(data)}")
    return 1 if missing or extra else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
