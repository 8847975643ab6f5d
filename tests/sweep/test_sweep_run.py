"""Sweeps end to end: identical Datasets on every executor, resuming, refusing, round trips."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
import sweep_helpers
import xarray as xr

import tapgrowth
from tapgrowth.growth import simulate
from tapgrowth.params import GrowthParameters
from tapgrowth.sweep import (
    DaskExecutor,
    PointResult,
    ProcessExecutor,
    StoreMismatchError,
    open_dataset,
    parse_config,
    run_sweep,
    store_path_for,
)

KV = """
title = "test grid"
model = "kv"
[fixed]
relaxation_time = "143us"
[axes]
free_amplitude = {start = "7nm", stop = "20nm", num = 5}
j0_fext = {start = "5nm", stop = "40nm", num = 4, log = true}
"""

TOY = """
model = "sweep_helpers:TOY"
[fixed]
offset = 0.5
[axes]
a = ["-1nm", "1nm", "2nm", "3nm", "4nm", "5nm"]
b = {start = "1nm", stop = "4nm", num = 4}
"""


@pytest.fixture(scope="module")
def kv_serial() -> xr.Dataset:
    out = run_sweep(parse_config(KV))
    assert out.dataset is not None
    return out.dataset


def test_dataset_content(kv_serial: xr.Dataset) -> None:
    ds = kv_serial
    assert ds["min_amplitude"].dims == ("free_amplitude", "j0_fext")
    assert ds["min_amplitude"].attrs["units"] == "m"
    assert ds["initial_growth_rate"].attrs["units"] == "m/s"
    assert ds["free_amplitude"].attrs["units"] == "m"
    assert ds["collapsed"].dtype == bool and ds["collapse_cycle"].dtype == np.int64
    assert ds.attrs["tapgrowth_version"] == tapgrowth.__version__
    assert ds.attrs["config_toml"] == KV
    assert ds.attrs["model"] == "kv" and ds.attrs["title"] == "test grid"
    assert json.loads(ds.attrs["fixed_parameters"]) == {
        "relaxation_time": {"value": 1.43e-4, "unit": "s"}
    }
    assert not ds["failed"].any() and ds.attrs["n_failed"] == 0
    # one point against a direct call of the model
    af, j = float(ds.free_amplitude[2]), float(ds.j0_fext[1])
    s = simulate(GrowthParameters().replace(free_amplitude=af, j0_fext=j), "kv").summary
    pt = ds.sel(free_amplitude=af, j0_fext=j)
    assert float(pt.min_amplitude) == s.min_amplitude
    assert float(pt.recovery_time) == s.recovery_time or np.isnan(s.recovery_time)
    assert bool(pt.collapsed) == s.collapsed
    # the grid shows both behaviours (small A_f, large J0·F_ext collapse)
    assert ds["collapsed"].any() and not ds["collapsed"].all()


def test_process_pool_gives_identical_dataset(kv_serial: xr.Dataset) -> None:
    with ProcessExecutor(2) as ex:
        ds = run_sweep(parse_config(KV), executor=ex, chunk_size=3).dataset
    xr.testing.assert_identical(ds, kv_serial)


def test_dask_local_cluster_processes_gives_identical_dataset(kv_serial: xr.Dataset) -> None:
    """A real LocalCluster of 2 worker processes: the path a remote scheduler takes."""
    with DaskExecutor(n_workers=2, processes=True) as ex:
        ds = run_sweep(parse_config(KV), executor=ex, chunk_size=4).dataset
    xr.testing.assert_identical(ds, kv_serial)


def test_per_point_failures_recorded() -> None:
    ds = run_sweep(parse_config(TOY)).dataset
    assert ds is not None
    assert ds["failed"].sel(a=-1e-9).all() and not ds["failed"].sel(a=slice(1e-9, None)).any()
    assert ds.attrs["n_failed"] == 4
    err = str(ds["error"].sel(a=-1e-9, b=1e-9).item())
    assert err == "ValueError: a = -1e-09 m is negative"
    assert str(ds["error"].sel(a=2e-9, b=1e-9).item()) == ""
    assert np.isnan(ds["y"].sel(a=-1e-9)).all()
    assert (ds["n"].sel(a=-1e-9) == -1).all() and not ds["big"].sel(a=-1e-9).any()
    np.testing.assert_array_equal(ds["y"].sel(a=3e-9).values, 3e-9 * ds.b.values + 0.5)
    np.testing.assert_array_equal(ds["big"].sel(a=3e-9).values, 3e-9 > ds.b.values)
    assert ds["y"].attrs["units"] == "m**2"


class _KillAfter:
    """A progress hook that 'kills' the run (KeyboardInterrupt) after ``n`` tasks."""

    def __init__(self, n: int) -> None:
        self.n, self.seen = n, 0
        self.todo = -1

    def start(self, total: int, todo: int) -> None:
        self.todo = todo

    def advance(self, results: Sequence[PointResult]) -> None:
        self.seen += 1
        if self.seen >= self.n:
            raise KeyboardInterrupt


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_resume_after_kill_computes_only_missing(tmp_path: Path, suffix: str) -> None:
    cfg = parse_config(TOY)
    reference = run_sweep(cfg).dataset
    assert len(sweep_helpers.CALLS) == 24
    sweep_helpers.CALLS.clear()

    out = tmp_path / f"r{suffix}"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(cfg, out, chunk_size=5, progress=_KillAfter(2))
    assert not out.exists()  # nothing final written
    first = len(sweep_helpers.CALLS)
    assert first == 10  # two chunks of 5 were computed and stored
    store = store_path_for(out)
    assert len(list((store / "points").glob("*.json"))) == 2

    sweep_helpers.CALLS.clear()
    hook = _KillAfter(10**6)
    res = run_sweep(parse_config(TOY), out, chunk_size=5, progress=hook)
    assert hook.todo == 14 and len(sweep_helpers.CALLS) == 14
    assert res.computed == 14 and res.reused == 10
    computed_now = {(c["a"], c["b"]) for c in sweep_helpers.CALLS}
    assert len(computed_now) == 14  # each missing point exactly once
    xr.testing.assert_identical(res.dataset, reference)
    xr.testing.assert_identical(open_dataset(out), reference)
    assert not store.exists()  # the store goes once the result is written

    # a third run with the same config: nothing to compute
    sweep_helpers.CALLS.clear()
    again = run_sweep(parse_config(TOY), out)
    assert again.computed == 0 and sweep_helpers.CALLS == []
    xr.testing.assert_identical(again.dataset, reference)


def test_changed_config_refused_unless_overwrite(tmp_path: Path) -> None:
    out = tmp_path / "r.nc"
    cfg = parse_config(TOY)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(cfg, out, chunk_size=4, progress=_KillAfter(1))
    changed = parse_config(TOY.replace("offset = 0.5", "offset = 0.25"))
    with pytest.raises(StoreMismatchError, match=r"different config.*--overwrite"):
        run_sweep(changed, out)
    assert len(list((store_path_for(out) / "points").glob("*.json"))) == 1  # untouched
    sweep_helpers.CALLS.clear()
    res = run_sweep(changed, out, overwrite=True)
    assert len(sweep_helpers.CALLS) == 24 and res.reused == 0
    assert float(res.dataset["y"].sel(a=1e-9, b=1e-9)) == pytest.approx(0.25)
    # a finished result is refused too
    with pytest.raises(StoreMismatchError, match=r"exists and was made by a different config"):
        run_sweep(cfg, out)
    xr.testing.assert_identical(open_dataset(out), res.dataset)


def test_retry_failed_recomputes_only_failures(tmp_path: Path) -> None:
    out = tmp_path / "r.nc"
    run_sweep(parse_config(TOY), out)
    sweep_helpers.CALLS.clear()
    res = run_sweep(parse_config(TOY), out, retry_failed=True)
    assert sorted(c["a"] for c in sweep_helpers.CALLS) == [-1e-9] * 4
    assert res.computed == 4 and res.reused == 20 and len(res.failures) == 4


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_file_round_trip(tmp_path: Path, kv_serial: xr.Dataset, suffix: str) -> None:
    from tapgrowth.sweep import write_dataset

    path = write_dataset(kv_serial, tmp_path / f"kv{suffix}")
    back = open_dataset(path)
    xr.testing.assert_identical(back, kv_serial)
    assert [p.name for p in tmp_path.iterdir()] == [f"kv{suffix}"]  # no temporary left


def test_bad_output_suffix() -> None:
    with pytest.raises(ValueError, match=r"must end in \.nc"):
        run_sweep(parse_config(TOY), "out.csv")


def test_sigkilled_cli_run_resumes(tmp_path: Path) -> None:
    """A real kill -9 of `tapgrowth sweep`; the rerun computes only what is missing."""
    cfg = tmp_path / "slow.toml"
    cfg.write_text(
        'model = "sweep_helpers:TOY"\n[options]\nsleep = 0.01\n'
        '[axes]\na = {start = "1nm", stop = "10nm", num = 10}\nb = {start = 1, stop = 8, num = 8}\n'
    )
    out = tmp_path / "slow.nc"
    env = dict(os.environ, PYTHONPATH=str(Path(sweep_helpers.__file__).parent))
    cmd = [
        sys.executable,
        "-c",
        "from tapgrowth.cli import main; main()",
        "sweep",
        str(cfg),
        "--out",
        str(out),
        "--chunk-size",
        "4",
        "--no-progress",
        "--json",
    ]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    points = store_path_for(out) / "points"
    deadline = time.monotonic() + 20

    def finished() -> int:  # complete point files only (temporary names end in .part)
        return len([f for f in points.glob("*.json") if not f.name.startswith(".tmp-")])

    while time.monotonic() < deadline and finished() < 3:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()  # reap it and close its pipes
    assert not out.exists()
    stored = finished()
    assert 3 <= stored < 20
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    report = json.loads(done.stdout)
    assert report["reused"] >= 4 * stored and report["computed"] == 80 - report["reused"]
    ref = run_sweep(parse_config(cfg.read_text())).dataset
    got = open_dataset(out)
    assert got.attrs["config_toml"] == cfg.read_text()
    xr.testing.assert_identical(got, ref)


def test_a_changed_spectrum_file_is_a_changed_config(tmp_path: Path) -> None:
    """A finished sweep that read a Prony file is reused while the file is unchanged and
    refused (not mixed, not silently reused) once the file's content has changed."""
    path = tmp_path / "spectrum.txt"
    path.write_text("1e-4 1e6\n1e-2 1e5\n")  # tau_i [s], G_i [Pa]
    text = (
        f'model = "kv"\n[options]\nprony = "{path.as_posix()}"\n'
        'equilibrium_modulus = "0.1MPa"\n[axes]\nj0_fext = ["12nm", "15nm"]\n'
    )
    out = tmp_path / "r.nc"
    first = run_sweep(parse_config(text), out)
    assert first.computed == 2
    assert json.loads(open_dataset(out).attrs["option_files"]) == dict(parse_config(text).files)
    again = run_sweep(parse_config(text), out)
    assert again.computed == 0
    path.write_text("1e-4 1e6\n1e-2 1e4\n")  # the slow arm ten times softer
    with pytest.raises(StoreMismatchError, match=r"exists and was made by a different config"):
        run_sweep(parse_config(text), out)
    redone = run_sweep(parse_config(text), out, overwrite=True)
    assert redone.computed == 2
    assert not np.array_equal(
        redone.dataset["min_amplitude"].values, first.dataset["min_amplitude"].values
    )
