"""Print the README command marked ``<!-- ci:NAME -->``: the one line of the fenced code block
that follows the marker.  ``.ci/run`` runs what this prints, so CI runs the README's commands
as written; ``tests/test_readme.py`` checks the markers.

Usage: python3 .ci/readme_command.py NAME [README]   (exit 2, a message, when not found)
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

MARKER = re.compile(r"^<!-- ci:([a-z-]+) -->$")


def commands(text: str) -> dict[str, list[str]]:
    """``{name: lines}``: for each marker, the non-empty lines of the next fenced block."""
    lines = text.splitlines()
    out: dict[str, list[str]] = {}
    for i, line in enumerate(lines):
        m = MARKER.match(line.strip())
        if not m:
            continue
        j = i + 1
        while j < len(lines) and not lines[j].strip():
            j += 1
        if j >= len(lines) or not lines[j].startswith("```"):
            raise ValueError(f"marker {line.strip()}: no fenced block follows it")
        body = []
        for k in range(j + 1, len(lines)):
            if lines[k].startswith("```"):
                break
            body.append(lines[k])
        else:
            raise ValueError(f"marker {line.strip()}: its fenced block is not closed")
        if m.group(1) in out:
            raise ValueError(f"marker {line.strip()}: given twice")
        out[m.group(1)] = [b for b in body if b.strip()]
    return out


def main(argv: list[str]) -> int:
    if not 1 <= len(argv) <= 2:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    path = Path(argv[1]) if len(argv) == 2 else Path(__file__).resolve().parent.parent / "README.md"
    try:
        found = commands(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        print(f"readme_command: {path}: {exc}", file=sys.stderr)
        return 2
    body = found.get(argv[0])
    if body is None or len(body) != 1:
        what = "no such marker" if body is None else f"{len(body)} lines, expected one command"
        print(f"readme_command: {path}: <!-- ci:{argv[0]} -->: {what}", file=sys.stderr)
        return 2
    print(body[0])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
