"""The force-volume container: writer, lazy reader, dispatcher, inspect, bad files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from tapgrowth.analysis.synthetic import synthetic_force_volume
from tapgrowth.cli import main
from tapgrowth.errors import DataError
from tapgrowth.io import detect_format, load
from tapgrowth.io.forcevolume import (
    is_force_volume,
    load_force_volume,
    pixel_curve,
    write_force_volume,
)

pytest.importorskip("h5netcdf")


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def small_map():
    return synthetic_force_volume(3, 4, seed=3, n_samples=120, duration=0.01, lead=10)


def test_roundtrip_shared_piezo(tmp_path, small_map):
    p = write_force_volume(tmp_path / "m.nc", **small_map.arrays(), spring_constant=2.5)
    assert is_force_volume(p) and detect_format(p) == "forcevolume"
    with load_force_volume(p) as fv:
        assert fv.shape == (3, 4) and fv.n_samples == 120 and len(fv) == 12
        assert fv.channels == {"amplitude": "m", "piezo": "m", "time": "s"}
        assert fv.metadata.piezo_velocity == 400e-9 and fv.metadata.spring_constant == 2.5
        c = fv.curve(2, 1)
        assert c.label == "2,1" and c.index == 9
        assert c.metadata.free_amplitude == pytest.approx(36e-9)
        seg = c.retract
        assert seg.kind == "retract"
        np.testing.assert_array_equal(seg.amplitude, small_map.amplitude[2, 1])
        np.testing.assert_array_equal(seg.piezo, small_map.piezo)
        labels = [lab for (lab, _c) in fv.iter_curves()]
        assert labels[:5] == [(0, 0), (0, 1), (0, 2), (0, 3), (1, 0)]
    cs = load(p)  # the dispatcher: every pixel a curve
    assert cs.format == "forcevolume" and len(cs) == 12 and cs[5].label == "1,1"


def test_per_pixel_channels_units_segments_and_calibration(tmp_path):
    ny, nx, ns = 2, 3, 40
    rng = np.random.default_rng(0)
    z_nm = np.concatenate([np.linspace(0, 10, 20), np.linspace(10, 0, 20)])  # approach, back
    piezo = np.broadcast_to(z_nm, (ny, nx, ns)) + np.arange(nx)[None, :, None]
    amp_v = 2.0 + 0.01 * rng.standard_normal((ny, nx, ns))
    fa = np.full((ny, nx), 2.0)
    fa[1, 2] = 2.5
    p = write_force_volume(
        tmp_path / "m.h5",
        amp_v,
        piezo,
        amplitude_unit="V",
        phase=np.full((ny, nx, ns), 90.0),
        segment=["approach"] * 20 + ["retract"] * 20,
        free_amplitude=fa,
        x=[0.0, 1e-8, 2e-8],
        y=[0.0, 1e-8],
    )
    # rewrite units as an instrument might store them: piezo in nm, phase in degrees
    import h5py

    with h5py.File(p, "r+") as f:
        f["piezo"].attrs["units"] = "nm"
        f["phase"].attrs["units"] = "deg"
    with load_force_volume(p, sensitivity=10e-9) as fv:
        assert fv.amplitude_unit == "V"
        assert fv.channels["piezo"] == "nm" and fv.channels["phase"] == "deg"
        np.testing.assert_allclose(fv.x, [0, 1e-8, 2e-8])
        c = fv.curve(1, 2)
        assert [s.kind for s in c.segments] == ["approach", "retract"]
        assert c.amplitude_unit == "m"  # calibrated by the sensitivity
        np.testing.assert_allclose(c.segment("approach").piezo, (z_nm[:20] + 2) * 1e-9)
        np.testing.assert_allclose(c.retract.amplitude, amp_v[1, 2, 20:] * 10e-9)
        np.testing.assert_allclose(c.retract.phase, math.pi / 2)
        assert c.metadata.free_amplitude == pytest.approx(25e-9)  # per pixel, calibrated
        d = fv.describe()
        assert d["free_amplitude_per_pixel"] and d["dims"] == {"y": 2, "x": 3, "sample": 40}


def test_pixel_cache_rereads_a_changed_file(tmp_path, small_map):
    p = tmp_path / "m.nc"
    write_force_volume(p, **small_map.arrays())
    a = pixel_curve(str(p), 0, 0).retract.amplitude.copy()
    arrays = small_map.arrays()
    arrays["amplitude"] = small_map.amplitude + 1e-9
    import os
    import time

    time.sleep(0.01)
    write_force_volume(p, **arrays)
    os.utime(p, ns=(time.time_ns(), time.time_ns() + 10**9))
    b = pixel_curve(str(p), 0, 0).retract.amplitude
    np.testing.assert_allclose(b - a, 1e-9)


def test_inspect_shows_dims_channels_units(tmp_path, small_map):
    p = write_force_volume(tmp_path / "m.nc", **small_map.arrays())
    r = run("inspect", p)
    assert r.exit_code == 0, r.output
    assert "3 × 4 pixels = 12 curve(s), 120 samples" in r.output
    assert "y = 3, x = 4, sample = 120" in r.output
    assert "amplitude [m], piezo [m], time [s]" in r.output
    assert "piezo_velocity: 400 nm/s" in r.output
    r = run("inspect", p, "--json")
    d = json.loads(r.output)
    assert d["format"] == "forcevolume" and d["shape"] == [3, 4]
    assert d["channels"]["time"] == "s" and d["segments"][0]["kind"] == "retract"


def test_not_a_force_volume_and_missing_variable(tmp_path):
    import xarray as xr

    plain = tmp_path / "plain.nc"
    xr.Dataset({"a": ("t", np.arange(3.0))}).to_netcdf(plain, engine="h5netcdf")
    with pytest.raises(DataError, match="not a tapgrowth force-volume file"):
        load(plain)
    r = run("inspect", plain)
    assert r.exit_code == 2 and "plain.nc" in r.output and len(r.output.splitlines()) == 1
    nopiezo = tmp_path / "nopiezo.nc"
    xr.Dataset(
        {"amplitude": (("y", "x", "sample"), np.ones((1, 1, 10)))},
        attrs={"tapgrowth_format": "force-volume"},
    ).to_netcdf(nopiezo, engine="h5netcdf")
    with pytest.raises(DataError, match="no 'piezo' variable; variables found: amplitude"):
        load_force_volume(nopiezo)
    garbage = tmp_path / "garbage.h5"
    garbage.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(range(256)))
    r = run("fit", garbage, "--out", tmp_path / "out")
    assert r.exit_code == 2 and "garbage.h5" in r.output and not (tmp_path / "out").exists()


def test_writer_validates_shapes(tmp_path):
    with pytest.raises(ValueError, match="expected shape"):
        write_force_volume(tmp_path / "x.nc", np.ones((3, 10)), np.ones(10))
    with pytest.raises(ValueError, match="piezo: shape"):
        write_force_volume(tmp_path / "x.nc", np.ones((1, 2, 10)), np.ones(9))
    assert not list(tmp_path.iterdir())  # nothing half-written
