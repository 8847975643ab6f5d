"""The sweep map plot (API) and the `tapgrowth sweep` command."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from tapgrowth.cli import main
from tapgrowth.plotting import pyplot
from tapgrowth.sweep import open_dataset, parse_config, run_sweep

KV3 = """
model = "kv"
[axes]
free_amplitude = {start = "7nm", stop = "20nm", num = 4}
j0_fext = {start = "5nm", stop = "40nm", num = 3, log = true}
cutoff_distance = ["2nm", "3nm"]
"""

TOY = """
model = "sweep_helpers:TOY"
[axes]
a = ["-1nm", "1nm", "2nm"]
b = ["1nm", "3nm"]
"""


@pytest.fixture(scope="module")
def kv3() -> xr.Dataset:
    ds = run_sweep(parse_config(KV3)).dataset
    assert ds is not None
    return ds


def test_map_with_collapse_boundary(kv3: xr.Dataset) -> None:
    from matplotlib.collections import QuadMesh

    from tapgrowth.plotting.sweep import plot_sweep_map

    ax = plot_sweep_map(kv3, "min_amplitude", at={"cutoff_distance": 3e-9})
    meshes = [c for c in ax.collections if isinstance(c, QuadMesh)]
    assert len(meshes) == 1
    shown = np.asarray(meshes[0].get_array()).reshape(3, 4)  # y (j0_fext) × x (free_amplitude)
    expected = kv3["min_amplitude"].sel(cutoff_distance=3e-9).transpose("j0_fext", ...).values
    np.testing.assert_allclose(shown, expected * 1e9)  # shown in nm
    assert ax.get_xlabel() == "free_amplitude [nm]" and ax.get_yscale() == "log"
    assert len(ax.collections) > 1  # the collapse boundary contour
    pyplot().close("all")


def test_plot_needs_value_for_extra_axis(kv3: xr.Dataset) -> None:
    from tapgrowth.plotting.sweep import plot_sweep_map

    with pytest.raises(ValueError, match=r"cutoff_distance.*--at"):
        plot_sweep_map(kv3, "min_amplitude")
    with pytest.raises(ValueError, match="no quantity 'nope'"):
        plot_sweep_map(kv3, "nope", at={"cutoff_distance": 3e-9})


def test_one_axis_and_bool_and_failed_points(kv3: xr.Dataset) -> None:
    from tapgrowth.plotting.sweep import plot_sweep_map

    ax = plot_sweep_map(
        kv3, "collapsed", x="j0_fext", y="free_amplitude", at={"cutoff_distance": 2e-9}
    )
    assert ax.get_ylabel() == "free_amplitude [nm]"
    ds = run_sweep(parse_config(TOY)).dataset
    ax = plot_sweep_map(ds, "y", x="a", at={"b": 1e-9})
    assert len(ax.lines) == 2  # the curve and the failed marker
    pyplot().close("all")


def _run(args: list[str], cwd: Path) -> tuple[int, str, str]:
    runner = CliRunner()
    import os

    old = os.getcwd()
    os.chdir(cwd)
    try:
        r = runner.invoke(main, args, catch_exceptions=False)
    finally:
        os.chdir(old)
    return r.exit_code, r.stdout, r.stderr


def test_cli_run_json_plot_and_rerun(tmp_path: Path) -> None:
    (tmp_path / "grid.toml").write_text(KV3)
    code, out, err = _run(
        [
            "sweep",
            "grid.toml",
            "--json",
            "--workers",
            "2",
            "--no-progress",
            "--plot",
            "min_amplitude",
            "--at",
            "cutoff_distance=3nm",
        ],
        tmp_path,
    )
    assert code == 0, err
    rep = json.loads(out)
    assert rep["output"] == "grid.nc" and rep["points"] == 24 and rep["computed"] == 24
    assert rep["failed"] == 0 and rep["executor"] == "process pool of 2"
    assert (tmp_path / "grid.nc").exists() and (tmp_path / "grid_min_amplitude.png").exists()
    assert not (tmp_path / "grid.nc.sweep").exists()
    ds = open_dataset(tmp_path / "grid.nc")
    assert ds.attrs["config_toml"] == KV3
    # rerun: nothing computed
    code, out, _ = _run(["sweep", "grid.toml", "--json", "--no-progress"], tmp_path)
    assert code == 0 and json.loads(out)["computed"] == 0
    # plot from the result file
    code, out, err = _run(
        [
            "sweep",
            "grid.nc",
            "--plot",
            "collapsed",
            "--at",
            "cutoff_distance=2nm",
            "--plot-out",
            "c.png",
        ],
        tmp_path,
    )
    assert code == 0, err
    assert (tmp_path / "c.png").stat().st_size > 1000
    # a changed config is refused with a one-line message, and allowed with --overwrite
    (tmp_path / "grid.toml").write_text(KV3.replace("num = 4", "num = 5"))
    code, out, err = _run(["sweep", "grid.toml", "--no-progress"], tmp_path)
    assert code == 2 and err.count("\n") == 1 and "--overwrite" in err and "Traceback" not in err
    code, out, err = _run(["sweep", "grid.toml", "--no-progress", "--overwrite"], tmp_path)
    assert code == 0, err
    assert open_dataset(tmp_path / "grid.nc").sizes["free_amplitude"] == 5


def test_cli_failures_summary_and_dask(tmp_path: Path) -> None:
    (tmp_path / "toy.toml").write_text(TOY)
    code, out, err = _run(
        ["sweep", "toy.toml", "--out", "toy.zarr", "--dask", "--workers", "1"], tmp_path
    )
    assert code == 0, err
    assert "2 points failed:" in err and "2 × ValueError: a = -1e-09 m is negative" in err
    assert "dask LocalCluster" in out
    assert "sweep: 100%" in err and "pt/s" in err  # the progress bar
    ds = open_dataset(tmp_path / "toy.zarr")
    assert int(ds["failed"].sum()) == 2


@pytest.mark.parametrize(
    ("config", "args", "fragment"),
    [
        ('model = "kv"\n[axes]\nfree_amplitude = ["1 zork"]', [], "axes.free_amplitude[0]"),
        ('model = "kv"\n[axes]\nfree_amplitude = ["8nm"]', ["--out", "x.csv"], "must end in"),
        ('model = "kv"\n[axes]\nfree_amplitude = ["8nm"]', ["--plot", "nope"], "no quantity"),
        (
            'model = "kv"\n[axes]\nfree_amplitude = ["8nm"]',
            ["--at", "j0_fext=1nm", "--plot", "collapsed"],
            "not an axis",
        ),
        (
            'model = "kv"\n[axes]\nfree_amplitude = ["8nm"]',
            ["--workers", "2", "--scheduler", "tcp://127.0.0.1:9"],
            "drop one of them",
        ),
        ("garbage = [", [], "not valid TOML"),
    ],
)
def test_cli_bad_input(tmp_path: Path, config: str, args: list[str], fragment: str) -> None:
    (tmp_path / "c.toml").write_text(config)
    code, _out, err = _run(["sweep", "c.toml", "--no-progress", *args], tmp_path)
    assert code == 2
    assert fragment in err and err.startswith("error: ") and err.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]  # nothing written


def test_cli_missing_config(tmp_path: Path) -> None:
    code, _, err = _run(["sweep", "nope.toml"], tmp_path)
    assert code == 2 and "no such file" in err
