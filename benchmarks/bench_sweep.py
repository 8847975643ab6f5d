"""Sweep throughput: points per second serial, with a 2-process pool, with Dask; overheads.

    /work/venv/bin/python benchmarks/bench_sweep.py [--side 40] [--repeats 5] [--workers 2]

The grid is the collapse map of docs/examples/sweep_collapse.toml (continuous model, A_f ×
J0·F_ext) at ``side × side`` points.  Executors are started and warmed once (imports, numba
cache loads) before timing; their start-up time is printed separately.  Medians of
``--repeats`` runs.  Figures only: nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tapgrowth.sweep import (
    DaskExecutor,
    Executor,
    ProcessExecutor,
    SerialExecutor,
    default_chunk_size,
    parse_config,
    run_sweep,
    run_tasks,
)

CONFIG = """
model = "kv"
[fixed]
piezo_velocity = "{velocity}"
relaxation_time = "143us"
cutoff_distance = "3nm"
[axes]
free_amplitude = {{start = "6nm", stop = "30nm", num = {side}}}
j0_fext = {{start = "3nm", stop = "60nm", num = {side}, log = true}}
"""


def noop(x: Any) -> Any:
    return x


def median_time(fn: Callable[[], Any], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=40, help="grid points per axis (default 40)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tasks", type=int, default=400, help="no-op tasks for the overhead")
    ap.add_argument(
        "--velocity",
        default="400nm/s",
        help="piezo velocity (lower: more cycles, costlier points; default 400nm/s)",
    )
    args = ap.parse_args()
    cfg = parse_config(CONFIG.format(side=args.side, velocity=args.velocity))
    n = cfg.size
    w = args.workers
    print(
        f"grid: model kv, v_p = {args.velocity}, {args.side} x {args.side} = {n} points; "
        f"{os.cpu_count()} cores; "
        f"medians of {args.repeats}; load average {os.getloadavg()[0]:.2f} at start "
        "(other processes on the machine distort the parallel figures)"
    )

    serial = SerialExecutor()
    run_sweep(cfg, executor=serial)  # compile / load the numba cache
    t_serial = median_time(lambda: run_sweep(cfg, executor=serial), args.repeats)

    with tempfile.TemporaryDirectory() as tmp:
        k = [0]

        def stored() -> None:
            k[0] += 1
            run_sweep(cfg, Path(tmp) / f"r{k[0]}.nc", executor=serial)

        t_store = median_time(stored, args.repeats)

    t0 = time.perf_counter()
    pool = ProcessExecutor(w)
    run_tasks(noop, list(range(w * 4)), executor=pool, chunk_size=1)
    run_sweep(cfg, executor=pool)
    t_pool_start = time.perf_counter() - t0
    t_pool = median_time(lambda: run_sweep(cfg, executor=pool), args.repeats)

    t0 = time.perf_counter()
    dask: Executor = DaskExecutor(n_workers=w, processes=True)
    run_sweep(cfg, executor=dask)
    t_dask_start = time.perf_counter() - t0
    t_dask = median_time(lambda: run_sweep(cfg, executor=dask), args.repeats)

    items = list(range(args.tasks))
    per_task = {}
    for name, ex in (("serial", serial), ("pool", pool), ("dask", dask)):
        run_tasks(noop, items[:20], executor=ex, chunk_size=1)
        per_task[name] = median_time(
            lambda ex=ex: run_tasks(noop, items, executor=ex, chunk_size=1), args.repeats
        ) / len(items)
    pool.close()
    dask.close()
    load_end = os.getloadavg()[0]

    chunk = default_chunk_size(n, w)
    pps = {"serial": n / t_serial, "pool": n / t_pool, "dask": n / t_dask}
    print()
    print(f"{'executor':<34}{'wall [s]':>10}{'points/s':>12}{'speed-up':>10}{'efficiency':>12}")
    print(f"{'serial (in memory)':<34}{t_serial:>10.3f}{pps['serial']:>12.0f}{1:>10.2f}{1:>12.0%}")
    print(
        f"{'serial + resumable store + .nc':<34}{t_store:>10.3f}{n / t_store:>12.0f}"
        f"{t_serial / t_store:>10.2f}{'':>12}"
    )
    for name, label in (
        ("pool", f"process pool, {w} workers"),
        ("dask", f"dask LocalCluster, {w} workers"),
    ):
        sp = pps[name] / pps["serial"]
        print(f"{label:<34}{n / pps[name]:>10.3f}{pps[name]:>12.0f}{sp:>10.2f}{sp / w:>12.0%}")
    print()
    print(f"default chunk: {chunk} points per task ({-(-n // chunk)} tasks)")
    print(
        f"start-up (first run, warm-up included): pool {t_pool_start:.2f} s, "
        f"dask LocalCluster {t_dask_start:.2f} s"
    )
    print(
        f"per-task overhead (no-op tasks, chunk 1): serial {per_task['serial'] * 1e6:.0f} us, "
        f"pool {per_task['pool'] * 1e6:.0f} us, dask {per_task['dask'] * 1e6:.0f} us"
    )
    over = (t_dask - t_pool) / n
    print(
        f"dask overhead per point over the pool at chunk {chunk}: {over * 1e6:.1f} us "
        f"(per-task dask overhead / chunk = {per_task['dask'] / chunk * 1e6:.1f} us); "
        f"mean point cost serial {t_serial / n * 1e6:.0f} us"
    )
    print(f"load average at the end: {load_end:.2f}")


if __name__ == "__main__":
    main()
