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
