"""Optional readers through maintained libraries (skipped when the extra is missing)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tapgrowth.io import detect_format, load

DATA = Path(__file__).parents[1] / "data"
NANONIS = DATA / "nanonis_z_spectroscopy_small.dat"


def test_nanonis_dat():
    pytest.importorskip("nanonis_xarray", reason="nanonis-xarray not installed (extra)")
    assert detect_format(NANONIS) == "nanonis"
    cs = load(NANONIS)
    c = cs[0]
    assert [s.kind for s in c.segments] == ["approach", "retract"]
    app, ret = c.segments
    # written by hand: 20 points from -5 to 5 nm; amplitude 10 nm - 0.1 nm per point (fw),
    # 9 nm - 0.05 nm per point (bw, reversed into acquisition order); phase -90 deg + 1/point
    assert app.n_points == 20
    assert app.piezo[0] == pytest.approx(-5e-9) and ret.piezo[0] == pytest.approx(5e-9)
    assert app.amplitude[0] == pytest.approx(10e-9) and app.amplitude[-1] == pytest.approx(8.1e-9)
    assert ret.amplitude[0] == pytest.approx(9e-9 - 0.95e-9)
    assert app.phase[0] == pytest.approx(np.deg2rad(-90.0))


NANONIS_FM = DATA / "nanonis_fm_zspec" / "z.dat"


def test_nanonis_real_fm_file_approach_is_where_the_tip_nears_the_surface():
    """nanonis-xarray's test file (a real FM Z spectroscopy: Z rel −210 → 490 pm forward,
    3 sweeps): along the forward sweep the current falls from 748 pA to 0.03 pA and |Δf|
    from 17 to 2.5 Hz, so the tip leaves the surface: the forward sweep is the retract, and
    along the approach (the backward sweep, in acquisition order) both rise."""
    nx = pytest.importorskip("nanonis_xarray", reason="nanonis-xarray not installed (extra)")
    assert detect_format(NANONIS_FM) == "nanonis"
    cs = load(NANONIS_FM)
    assert len(cs) == 3
    ds = nx.read_dat(NANONIS_FM, quantify_vars=False, squeeze=False)
    for k, c in enumerate(cs):
        assert [s.kind for s in c.segments] == ["retract", "approach"]
        ret, app = c.segments
        assert ret.metadata["nanonis.sweep"] == "fw" and app.metadata["nanonis.sweep"] == "bw"
        # forward = Z increasing from -210 pm; the approach runs back down from 490 pm
        assert ret.piezo[0] == pytest.approx(-210e-12) and ret.piezo[-1] > ret.piezo[0]
        assert app.piezo[0] == pytest.approx(490e-12) and app.piezo[-1] < app.piezo[0]
        assert c.segment("approach") is app and c.retract is ret
        # the channels the reader does not keep, read independently along the approach
        sel = {"sweep": ds["sweep"].values[k], "direction": "bw"}
        cur = np.abs(ds["current"].sel(sel).values[::-1])  # acquisition order
        df = np.abs(ds["frequency_shift"].sel(sel).values[::-1])
        n = cur.size // 5
        assert cur[-n:].mean() > 100 * cur[:n].mean()  # tunnelling current rises
        assert df[-n:].mean() > 2 * df[:n].mean()  # |Δf| rises
        assert "Z increases" in ret.metadata["nanonis.direction"]


def test_nanonis_direction_from_the_z_convention_without_trends():
    """No channel with a clear trend: Nanonis Z is the tip height (+ away from the sample),
    so the sweep along which Z decreases is the approach."""
    from tapgrowth.io.extras import sweep_kinds

    z = np.linspace(0.0, 1e-9, 50)
    flat = np.random.default_rng(0).normal(10e-12, 1e-13, 50)  # a regulated amplitude
    assert sweep_kinds(z, {"amplitude": flat})[:2] == ("retract", "approach")
    assert sweep_kinds(z[::-1], {"amplitude": flat})[:2] == ("approach", "retract")
    assert sweep_kinds(z[::-1])[:2] == ("approach", "retract")
    # a clear trend decides: |I| rising along Z increasing contradicts the convention
    rising = np.exp(np.linspace(0, 5, 50))
    kinds = sweep_kinds(z, {"current": -rising})
    assert kinds[:2] == ("approach", "retract") and "against the Z convention" in kinds[2]
    # channels that disagree leave it to Z
    assert sweep_kinds(z, {"current": rising, "frequency_shift": -rising[::-1]})[:2] == (
        "retract",
        "approach",
    )


def test_nanonis_small_fixture_direction_from_its_amplitude():
    """The hand-written fixture: Z rel −5 → 5 nm forward with the amplitude falling 10 →
    8.1 nm: the amplitude trend (tapping amplitude falls as the tip engages) makes the
    forward sweep the approach, and the basis says that it goes against the Z convention."""
    pytest.importorskip("nanonis_xarray", reason="nanonis-xarray not installed (extra)")
    app, ret = load(NANONIS)[0].segments
    assert (app.kind, ret.kind) == ("approach", "retract")
    assert "amplitude falls" in app.metadata["nanonis.direction"]
    assert "against the Z convention" in app.metadata["nanonis.direction"]
