"""Long work of the app in a worker process (:meth:`tapgrowth.app.tasks.Task.run_in_process`):
the same numbers as a direct run, progress, a Cancel that ends the run within a second, the
worker's errors as the page shows them, and the server's event loop free meanwhile."""

from __future__ import annotations

import asyncio
import itertools
import time
from typing import Any

import numpy as np
import pytest
from app_support import run_async

from tapgrowth.app.dynamics import WARM_UP, DynamicsRequest, curve_job, run_curve, warm_up
from tapgrowth.app.tasks import Cancelled, Task, WorkerPool, error_text
from tapgrowth.errors import ParameterError

SMALL = DynamicsRequest(values={"periods_per_point": 40, "steps_per_period": 128}, zc_step=2e-9)
#: the run of the issue: 6000 periods per point (tens of seconds here)
LONG = DynamicsRequest(values={"periods_per_point": 6000})

CHANNELS = ("zc", "amplitude", "phase_deg", "dissipated_energy", "height", "max_force")


@pytest.fixture(scope="module")
def pool() -> Any:
    p = WorkerPool((warm_up, (WARM_UP,)))
    p.start()
    yield p
    p.shutdown()


def test_a_curve_in_a_worker_is_the_direct_run_bit_for_bit(pool: WorkerPool) -> None:
    seen: list[tuple[int, int]] = []
    task = Task()
    got = run_async(
        lambda: task.run_in_process(
            curve_job, (SMALL,), lambda d, n: seen.append((d, n)), pool=pool
        )
    )
    ref = run_curve(SMALL)  # in this process: an independent run of the same kernels
    for ch in CHANNELS:
        assert np.array_equal(getattr(got, ch), getattr(ref, ch)), ch
    n = ref.zc.size
    assert seen[-1] == (n, n)  # every point counted once (progress accumulates chunks)
    assert all(a[0] <= b[0] for a, b in itertools.pairwise(seen))


def test_progress_counts_the_points_done() -> None:
    seen: list[tuple[int, int]] = []

    class Rec(Task):
        def report(self, done: int, total: int | None = None) -> None:
            super().report(done, total)
            seen.append((self.done, self.total))

    res = run_curve(SMALL, Rec())
    n = res.zc.size
    assert seen[0] == (0, n) and seen[-1] == (n, n)
    assert [d for d, _ in seen] == sorted({d for d, _ in seen})  # strictly increasing


def test_cancel_ends_a_long_run_within_a_second_and_the_loop_stays_free(
    pool: WorkerPool,
) -> None:
    async def scenario() -> tuple[float, float, int, Any]:
        task = Task()
        run = asyncio.ensure_future(task.run_in_process(curve_job, (LONG,), pool=pool))
        # the event loop answers while the worker computes: ticks every 50 ms
        lags = []
        deadline = time.monotonic() + 600
        while task.done < 1:  # at least one chunk done: the kernels are running
            t = time.monotonic()
            await asyncio.sleep(0.05)
            lags.append(time.monotonic() - t - 0.05)
            assert time.monotonic() < deadline, "no progress from the worker"
            assert not run.done(), run
        t0 = time.monotonic()
        task.cancel()
        with pytest.raises(Cancelled):
            await run
        return time.monotonic() - t0, max(lags), task.total, task

    stopped, lag, total, task = run_async(scenario)
    assert stopped < 1.0, f"the run took {stopped:.2f} s to stop after Cancel"
    assert 0 < task.done < total  # stopped in the middle
    assert lag < 1.0, f"the event loop was blocked {lag:.2f} s while the worker ran"


def test_the_workers_error_is_the_pages_one_line_message(pool: WorkerPool) -> None:
    bad = DynamicsRequest(values={"tip_radius": -1.0})
    with pytest.raises(ParameterError, match="tip_radius") as info:
        run_async(lambda: Task().run_in_process(curve_job, (bad,), pool=pool))
    assert error_text(info.value).startswith("tip_radius")
    # the worker survives a failed job: the next run in it works
    got = run_async(lambda: Task().run_in_process(curve_job, (SMALL,), pool=pool))
    assert got.zc.size == run_curve(SMALL).zc.size


def test_a_worker_that_dies_is_an_error_not_a_hang(pool: WorkerPool) -> None:
    async def scenario() -> None:
        task = Task()
        worker = pool.take()
        pool._idle.insert(0, worker)
        run = asyncio.ensure_future(task.run_in_process(curve_job, (LONG,), pool=pool))
        while task.done < 1:
            await asyncio.sleep(0.05)
        worker.process.kill()  # as if it crashed
        with pytest.raises(RuntimeError, match="worker process stopped"):
            await asyncio.wait_for(run, timeout=30)

    run_async(scenario)
