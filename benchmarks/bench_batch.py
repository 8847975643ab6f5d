"""Batch throughput: curves per second of ``rates`` and ``fit --model a11`` on a map.

    /work/venv/bin/python benchmarks/bench_batch.py [--side 32] [--repeats 3] [--workers 2]
                                                   [--dask]

The map is :func:`tapgrowth.analysis.synthetic.synthetic_force_volume` (``side × side``
pixels, 400 samples, J0·F_ext 10 → 20 nm along x, τN 143 µs, 0.05 nm noise) written to a
temporary force-volume file; the batch is :func:`tapgrowth.analysis.batch.run_batch`, the
path of ``tapgrowth rates/fit MAP --workers N``: workers read their pixels from the file.
Executors are started and warmed once (imports) before timing.  Medians of ``--repeats``
runs; parallel efficiency = (rate with N workers) / (N × serial rate).  Figures only:
nothing is asserted.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from tapgrowth.analysis.batch import plan_batch, run_batch
from tapgrowth.analysis.synthetic import synthetic_force_volume
from tapgrowth.io.forcevolume import write_force_volume
from tapgrowth.sweep import DaskExecutor, Executor, ProcessExecutor, SerialExecutor

JOBS: dict[str, tuple[str, dict[str, Any]]] = {
    "rates": ("rates", {"piezo_velocity": None}),
    "fit a11": ("fit", {"model": "a11", "t0": "auto"}),
}


def time_batch(plan: Any, kind: str, options: dict[str, Any], ex: Executor, repeats: int) -> float:
    """Median seconds of a full batch (every curve of the map)."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        rows = run_batch(plan, kind, options, executor=ex)
        times.append(time.perf_counter() - t)
        assert len(rows) == len(plan)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=32)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--dask", action="store_true", help="also a Dask LocalCluster")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "map.nc"
        m = synthetic_force_volume(args.side, args.side, seed=0)
        write_force_volume(path, **m.arrays())
        plan = plan_batch([path])
        n = len(plan)
        warm = plan_batch([path], curve="0,1")
        executors: list[tuple[str, Executor]] = [("serial", SerialExecutor())]
        executors.append((f"pool {args.workers}", ProcessExecutor(args.workers)))
        if args.dask:
            executors.append((f"dask {args.workers}", DaskExecutor(n_workers=args.workers)))
        results: dict[str, dict[str, float]] = {}
        try:
            for name, ex in executors:
                t = time.perf_counter()
                for kind, opts in JOBS.values():
                    run_batch(warm, kind, opts, executor=ex)
                start = time.perf_counter() - t
                results[name] = {"start": start}
                for job, (kind, opts) in JOBS.items():
                    results[name][job] = n / time_batch(plan, kind, opts, ex, args.repeats)
        finally:
            for _, ex in executors:
                ex.close()

    print(
        f"map {args.side} × {args.side} = {n} curves, 400 samples; medians of "
        f"{args.repeats} runs; curves per second"
    )
    header = f"{'executor':12s} {'warm-up [s]':>12s}" + "".join(f" {j:>12s}" for j in JOBS)
    header += "".join(f" {'eff. ' + j:>14s}" for j in JOBS)
    print(header)
    serial = results["serial"]
    for name, r in results.items():
        nw = 1 if name == "serial" else args.workers
        line = f"{name:12s} {r['start']:12.2f}" + "".join(f" {r[j]:12.1f}" for j in JOBS)
        line += "".join(f" {r[j] / (nw * serial[j]):14.2f}" for j in JOBS)
        print(line)


if __name__ == "__main__":
    main()
