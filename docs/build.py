"""Build the documentation site into docs/_build/html, warnings as errors.

    python docs/build.py          # what .ci/run runs (pip install -e ".[docs]" first)
    python docs/build.py --open   # build, then open the site in the browser

Every ```python block of docs/*.md, every docs/examples script and ``tapgrowth reproduce`` run
during the build (docs/_ext/tapgrowth_sphinx.py); one that fails fails the build, as does a
page that would load anything from the network.  Prints the wall time and the site's size.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
import webbrowser
from pathlib import Path

DOCS = Path(__file__).resolve().parent
OUT = DOCS / "_build" / "html"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--open", action="store_true", help="open the built site")
    args = parser.parse_args()
    t0 = time.perf_counter()
    # -E: a fresh environment (autodoc does not see a changed docstring otherwise);
    # -W --keep-going: every warning reported, then the build fails
    cmd = [
        sys.executable,
        "-m",
        "sphinx",
        "-E",
        "-W",
        "--keep-going",
        "-q",
        "-b",
        "html",
        str(DOCS),
        str(OUT),
    ]
    rc = subprocess.call(cmd)
    wall = time.perf_counter() - t0
    if rc != 0:
        print(f"docs: build FAILED after {wall:.0f} s", file=sys.stderr)
        return rc
    size = sum(p.stat().st_size for p in OUT.rglob("*") if p.is_file())
    print(f"docs: built {OUT / 'index.html'} in {wall:.0f} s, {size / 1e6:.1f} MB")
    if args.open:
        webbrowser.open((OUT / "index.html").as_uri())
    return 0


if __name__ == "__main__":
    sys.exit(main())
