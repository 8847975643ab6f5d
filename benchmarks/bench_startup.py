"""Start-up time of the command line: process wall times, medians of repeats.

    python benchmarks/bench_startup.py [--repeats N]
    PYTHONPATH=/path/to/other/src python benchmarks/bench_startup.py   # another tree

Prints, side by side, the wall time of ``python -c pass`` (the interpreter alone), the
*numba floor* (a script holding one trivial ``@numba.njit(cache=True)`` function, called once
from numba's on-disk cache: what any numba program pays before its first compiled call),
``tapgrowth --help`` and ``tapgrowth simulate --duration 1ms --json`` (a whole growth run,
kernels loaded from numba's on-disk cache), each the median of ``--repeats`` processes after
one warm-up, with the median CPU time (user + system, less sensitive to a loaded machine).
Then, in one fresh process, where the short run's time goes: ``import numba``, importing
``tapgrowth.growth``, and the first call of a cached kernel, of which numba's own first-load
set-up (its typing and lowering registries, among them ``numba.np.arraymath``, which imports
``scipy.linalg`` to look for BLAS) is most.
The tree measured is the one on PYTHONPATH (else the installed package).

Machines here are shared and noisy: compare medians of alternate runs.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COMMANDS = {
    "python -c pass": [sys.executable, "-c", "pass"],
    "tapgrowth --help": [sys.executable, "-m", "tapgrowth", "--help"],
    "tapgrowth simulate --duration 1ms --json": [
        sys.executable,
        "-m",
        "tapgrowth",
        "simulate",
        "--duration",
        "1ms",
        "--json",
    ],
}


FLOOR_SCRIPT = """import numba
@numba.njit(cache=True)
def f(x):
    return x + 1.0
f(1.0)
"""

BREAKDOWN = """import time
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()
import tapgrowth.growth as g
from tapgrowth import GrowthParameters
t2 = time.perf_counter()
import sys
had_linalg = "scipy.linalg" in sys.modules
p = GrowthParameters().replace(duration=1e-3)
g.simulate(p, "kv")
t3 = time.perf_counter()
g.simulate(p, "kv")
t4 = time.perf_counter()
print(f"{t1 - t0:.3f} {t2 - t1:.3f} {t3 - t2:.3f} {t4 - t3:.5f} {int(had_linalg)}")
"""


def wall_time(cmd: list[str]) -> tuple[float, float]:
    """Seconds from spawn to exit of ``cmd`` (its output discarded), and the CPU seconds
    (user + system) it used; fails if it fails."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=9, help="processes per command (>= 7)")
    args = ap.parse_args()
    repeats = max(7, args.repeats)
    tree = os.environ.get("PYTHONPATH", "(installed package)")
    print(f"tree: {tree}; median of {repeats} processes each")
    tmp = Path(tempfile.mkdtemp(prefix="tapgrowth-floor-"))
    (tmp / "floor.py").write_text(FLOOR_SCRIPT)
    commands = {
        "python -c pass": COMMANDS["python -c pass"],
        "numba floor (one cached njit call)": [sys.executable, str(tmp / "floor.py")],
        **{k: v for k, v in COMMANDS.items() if k != "python -c pass"},
    }
    for label, cmd in commands.items():
        wall_time(cmd)  # warm the OS caches and numba's on-disk cache
        runs = [wall_time(cmd) for _ in range(repeats)]
        ts = sorted(w for w, _ in runs)
        cpu = statistics.median(c for _, c in runs)
        print(
            f"  {label:<42} {statistics.median(ts):7.3f} s  (min {ts[0]:.3f}, max {ts[-1]:.3f})"
            f"  CPU {cpu:.3f} s"
        )
    rows = []
    for _ in range(repeats):
        out = subprocess.run(
            [sys.executable, "-c", BREAKDOWN], check=True, capture_output=True, text=True
        ).stdout.split()
        rows.append([float(x) for x in out])
    med = [statistics.median(r[i] for r in rows) for i in range(4)]
    print(
        "  where a short run goes (in-process medians): import numba "
        f"{med[0]:.3f} s, import tapgrowth.growth {med[1]:.3f} s, first cached kernel call "
        f"{med[2]:.3f} s (numba's first-load set-up; scipy.linalg imported before it: "
        f"{'yes' if rows[0][4] else 'no'}), a second call {med[3] * 1e3:.2f} ms"
    )


if __name__ == "__main__":
    main()
