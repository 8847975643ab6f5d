"""Fig. 4 growth rates: validated on model curves of known truth, and run on the real file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tapgrowth import GrowthParameters
from tapgrowth.analysis.rates import STATUS_NO_EVENT, growth_rate, rate_row
from tapgrowth.analysis.synthetic import curve_from_function, curve_from_result
from tapgrowth.growth import simulate
from tapgrowth.io import load

DATA = Path(__file__).parents[1] / "data" / "wsxm_dynamic"
VP = 400e-9


@pytest.fixture(scope="module", params=["kv", "map"])
def model_run(request):
    p = GrowthParameters().replace(free_amplitude=10e-9)
    return simulate(p, model=request.param)


def test_initial_rate_recovers_model_truth(model_run):
    """Truth: −dA/dt at 0⁺ = dh/dt(0⁺) − v_p (Eqs. 2, 14), from the model itself."""
    truth = model_run.summary.initial_growth_rate - VP
    pulls, line = [], []
    for seed in range(6):
        c = curve_from_result(
            model_run, n_points=2000, duration=2e-3, noise=0.02e-9, seed=seed, lead=20
        )
        g = growth_rate(c)
        assert g.ok and g.amplitude_unit == "m"
        pulls.append((g.initial_rate - truth) / g.initial_rate_stderr)
        line.append(g.rate / truth)
        # the onset: 20 samples of 1 µs at 400 nm/s, found within 3 samples
        assert abs(g.onset_travel - 20 * 1.0005e-6 * VP) < 3 * 1e-6 * VP
        assert g.height_rate == pytest.approx(g.rate + VP)
    assert np.max(np.abs(pulls)) < 3.0
    assert abs(np.mean(pulls)) < 1.5
    # the straight line averages a concave start: below the initial slope, by < 25 %
    assert all(0.75 < r < 1.0 for r in line)


def test_rate_on_analytic_a11_curve():
    """Eq. A11 curve: exact dz/dt(0) = S_e β_e − α(1 + cβ/β_e) v_p."""
    from tapgrowth.growth.linear import a11_z, coefficients

    af, p, beta, alpha = 30e-9, 3.7e-13, 7000.0, 0.5
    co = coefficients(p, beta, af, VP)
    truth = co.s_e * co.beta_e - alpha * (1 + co.c * co.beta / co.beta_e) * VP
    c = curve_from_function(
        lambda t: a11_z(t, p, beta, alpha, af, VP),
        af,
        VP,
        3e-3,
        n_points=3000,
        noise=0.01e-9,
        seed=1,
    )
    g = growth_rate(c)
    assert abs(g.initial_rate - truth) < 3 * g.initial_rate_stderr + 0.02 * truth


def test_coarse_sampling_is_flagged():
    """512 points over 20 nm (the paper's scan): the decrease spans a few points only."""
    r = simulate(GrowthParameters().replace(free_amplitude=10e-9), model="kv")
    c = curve_from_result(r, n_points=512, duration=0.05, noise=0.1e-9, seed=0)
    g = growth_rate(c)
    assert g.ok
    assert "only" in g.note
    assert g.rate < r.summary.initial_growth_rate  # an average, lower than the initial rate


def test_no_event_on_flat_or_rising_curve():
    flat = curve_from_function(lambda t: 0 * t, 20e-9, VP, 0.01, noise=0.1e-9, seed=3)
    g = growth_rate(flat)
    assert g.status == STATUS_NO_EVENT and not g.ok
    assert np.isnan(g.rate)
    rising = curve_from_function(
        lambda t: 5e-9 - VP * 1e2 * t, 20e-9, VP, 0.01, noise=0.05e-9, seed=4, clip=False
    )
    assert growth_rate(rising).status == STATUS_NO_EVENT


def test_real_wsxm_curves_have_no_growth_event():
    """On retract the amplitude sits at zero (contact) and recovers abruptly: no decrease."""
    rows = [rate_row(c) for c in load(DATA / "WSxM1DReader_spectrocurve_0001_Amplitude.f.curves")]
    assert len(rows) == 5
    for r in rows:
        assert r["status"] == STATUS_NO_EVENT
        assert "starts at its lowest level" in r["reason"]
        assert r["amplitude_unit"] == "V"


def test_rate_row_records_failures():
    c = curve_from_function(lambda t: 0 * t, 20e-9, VP, 0.01, n_points=5)
    row = rate_row(c)
    assert row["status"] == "failed" and "too few points" in row["reason"]
