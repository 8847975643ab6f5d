"""Start-up time of the command line: process wall times, medians of repeats.

    python benchmarks/bench_startup.py [--repeats N]
    PYTHONPATH=/path/to/other/src python benchmarks/bench_startup.py   # another tree

Prints, side by side, the wall time of ``python -c pass`` (the interpreter alone), the
*numba floor* (a script holding one trivial ``@numba.njit(cache=True)`` function, called once
from numba's on-disk cache: what any numba program pays before its first compiled call) with
numba as it is and with numba taken from ``tapgrowth._jit`` (whose BLAS probe does not import
scipy.linalg), ``tapgrowth --help`` and ``tapgrowth simulate --duration 1ms --json`` (a whole
growth run, kernels loaded from numba's on-disk cache) with the deferred probe and with
``TAPGROWTH_EAGER_BLAS_PROBE=1`` (numba's own), each the median of ``--repeats`` processes after
one warm-up, with the median CPU time (user + system, less sensitive to a loaded machine).
The pairs are measured alternately, process by process, so that a change in the machine's load
falls on both.
Then, in one fresh process, where the short run's time goes: ``import numba``, importing
``tapgrowth.growth``, and the first call of a cached kernel, most of which is numba's own
first-load set-up (its typing and lowering registries).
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
FLOOR_JIT_SCRIPT = FLOOR_SCRIPT.replace("import numba", "from tapgrowth._jit import numba")
EAGER = {"TAPGROWTH_EAGER_BLAS_PROBE": "1"}

BREAKDOWN = """import time
t0 = time.perf_counter()
from tapgrowth._jit import numba
t1 = time.perf_counter()
import tapgrowth.growth as g
from tapgrowth import GrowthParameters
t2 = time.perf_counter()
p = GrowthParameters().replace(duration=1e-3)
g.simulate(p, "kv")
t3 = time.perf_counter()
g.simulate(p, "kv")
t4 = time.perf_counter()
import sys
had_linalg = "scipy.linalg" in sys.modules
print(f"{t1 - t0:.3f} {t2 - t1:.3f} {t3 - t2:.3f} {t4 - t3:.5f} {int(had_linalg)}")
"""


def wall_time(cmd: list[str], env: dict[str, str] | None = None) -> tuple[float, float]:
    """Seconds from spawn to exit of ``cmd`` (its output discarded; ``env`` added to the
    environment), and the CPU seconds (user + system) it used; fails if it fails."""
    full = {k: v for k, v in os.environ.items() if k not in EAGER}
    full.update(env or {})
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=full)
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
    (tmp / "floor_jit.py").write_text(FLOOR_JIT_SCRIPT)
    simulate = COMMANDS["tapgrowth simulate --duration 1ms --json"]
    # (label, command, environment added, whether numba probes for a BLAS its own way)
    groups: list[list[tuple[str, list[str], dict[str, str] | None, bool]]] = [
        [("python -c pass", COMMANDS["python -c pass"], None, False)],
        [
            (
                "numba floor (one cached njit call)",
                [sys.executable, str(tmp / "floor.py")],
                None,
                True,
            ),
            (
                "  the same, numba from tapgrowth._jit",
                [sys.executable, str(tmp / "floor_jit.py")],
                None,
                False,
            ),
        ],
        [("tapgrowth --help", COMMANDS["tapgrowth --help"], None, False)],
        [
            ("tapgrowth simulate --duration 1ms --json", simulate, None, False),
            ("  the same, numba's own BLAS probe", simulate, EAGER, True),
        ],
    ]
    for group in groups:
        for _, cmd, env, _ in group:
            wall_time(cmd, env)  # warm the OS caches and numba's on-disk cache
        runs: list[list[tuple[float, float]]] = [[] for _ in group]
        for _ in range(repeats):
            for i, (_, cmd, env, _) in enumerate(group):
                runs[i].append(wall_time(cmd, env))
        medians = []
        for (label, _, _, _), rs in zip(group, runs, strict=True):
            ts = sorted(w for w, _ in rs)
            cpu = statistics.median(c for _, c in rs)
            medians.append(statistics.median(ts))
            print(
                f"  {label:<42} {medians[-1]:7.3f} s  (min {ts[0]:.3f}, max {ts[-1]:.3f})"
                f"  CPU {cpu:.3f} s"
            )
        if len(group) == 2:  # a pair: numba's own probe and the deferred one
            eager = [own for *_, own in group].index(True)
            saved = medians[eager] - medians[1 - eager]
            print(
                f"  {'':<42} deferring the BLAS probe saves {saved:.3f} s"
                f" (numba's own / deferred = {medians[eager] / medians[1 - eager]:.2f})"
            )
    rows = []
    for _ in range(repeats):
        out = subprocess.run(
            [sys.executable, "-c", BREAKDOWN], check=True, capture_output=True, text=True
        ).stdout.split()
        rows.append([float(x) for x in out])
    med = [statistics.median(r[i] for r in rows) for i in range(4)]
    print(
        "  where a short run goes (in-process medians): import numba (through tapgrowth._jit) "
        f"{med[0]:.3f} s, import tapgrowth.growth {med[1]:.3f} s, first cached kernel call "
        f"{med[2]:.3f} s (numba's first-load set-up; scipy.linalg imported by then: "
        f"{'yes' if rows[0][4] else 'no'}), a second call {med[3] * 1e3:.2f} ms"
    )


if __name__ == "__main__":
    main()
