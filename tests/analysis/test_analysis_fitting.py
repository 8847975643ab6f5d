"""Fits: recovery of known parameters from synthetic noisy curves (within 3 standard errors)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tapgrowth import GrowthParameters
from tapgrowth.analysis.fitting import (
    fit_batch,
    fit_curve,
    fit_row,
    invert_linear_observables,
    model_z,
)
from tapgrowth.analysis.synthetic import curve_from_function, curve_from_result
from tapgrowth.errors import DataError
from tapgrowth.growth import simulate
from tapgrowth.growth.linear import coefficients

AF, VP = 36e-9, 400e-9
TRUE_LIN = {"p": 15e-9 / math.pi * math.sqrt(2 * 3e-9), "beta": 1 / 143e-6, "alpha": 0.6}


def _linear_curve(model, seed, **kw):
    return curve_from_function(
        lambda t: model_z(model, t, TRUE_LIN, AF, VP),
        AF,
        VP,
        0.02,
        n_points=800,
        noise=0.05e-9,
        seed=seed,
        lead=30,
        **kw,
    )


@pytest.mark.parametrize("model", ["a11", "a9"])
def test_linear_recovery_within_3_stderr(model):
    pulls = []
    for seed in range(8):
        r = fit_curve(_linear_curve(model, seed), model)
        assert r.success
        assert 0.6 < r.reduced_chi2 < 1.5
        pulls.append([(r.value(k) - v) / r.stderr(k) for k, v in TRUE_LIN.items()])
    pulls = np.array(pulls)
    assert np.all(np.abs(pulls) < 3.0)
    assert np.all(np.abs(pulls.mean(axis=0)) < 1.5)


def test_fixed_parameter_is_fixed():
    r = fit_curve(_linear_curve("a11", 0), "a11", fix={"alpha": 0.6})
    assert r.parameters["alpha"] == {"value": 0.6, "stderr": None, "vary": False, "unit": ""}
    assert abs(r.value("beta") - TRUE_LIN["beta"]) < 3 * r.stderr("beta")


def test_explicit_t0():
    c = _linear_curve("a11", 2)
    t0 = 30 * 0.02 / 799  # 30 lead samples
    r = fit_curve(c, "a11", t0=t0)
    assert r.t0 == t0 and r.t0_stderr is None
    assert abs(r.value("p") - TRUE_LIN["p"]) < 3 * r.stderr("p")


def test_exact_inverse_of_observables():
    for model in ("a11", "a9"):
        co = coefficients(TRUE_LIN["p"], TRUE_LIN["beta"], AF, VP)
        a = TRUE_LIN["alpha"]
        slope = (
            a * (1 + co.c * co.beta / co.beta_e)
            if model == "a11"
            else co.c * co.beta / co.beta_e + a
        ) * VP
        got = invert_linear_observables(model, co.s_e, co.beta_e, slope, AF, VP)
        for k, v in TRUE_LIN.items():
            assert got[k] == pytest.approx(v, rel=1e-10)


def test_a11_and_a9_differ_unless_alpha_is_one():
    t = np.linspace(0, 5e-3, 50)
    z11 = model_z("a11", t, TRUE_LIN, AF, VP)
    z9 = model_z("a9", t, TRUE_LIN, AF, VP)
    assert np.max(np.abs(z11 - z9)) > 1e-11
    one = {**TRUE_LIN, "alpha": 1.0}
    np.testing.assert_allclose(
        model_z("a11", t, one, AF, VP), model_z("a9", t, one, AF, VP), rtol=1e-12, atol=1e-20
    )


@pytest.fixture(scope="module")
def kv_curves():
    p = GrowthParameters().replace(free_amplitude=10e-9)
    r = simulate(p, model="kv")
    return [
        curve_from_result(r, n_points=600, duration=r.time[-1], noise=0.05e-9, seed=s, lead=20)
        for s in range(3)
    ]


def test_kv_recovery_within_3_stderr(kv_curves):
    truth = {"j0_fext": 15e-9, "relaxation_time": 143e-6, "alpha": 1.0}
    for c in kv_curves:
        r = fit_curve(c, "kv", fix={"cutoff_distance": 3e-9})
        assert r.reduced_chi2 < 1.5
        for k, v in truth.items():
            assert abs(r.value(k) - v) < 3 * r.stderr(k), (k, r.value(k), r.stderr(k))


def test_kv_with_free_cutoff_at_small_amplitude(kv_curves):
    """At A_f = 10 nm (large relative change) d_c is identifiable on its own."""
    r = fit_curve(kv_curves[0], "kv")
    assert abs(r.value("cutoff_distance") - 3e-9) < 3 * r.stderr("cutoff_distance")
    assert abs(r.value("j0_fext") - 15e-9) < 3 * r.stderr("j0_fext")


def test_a11_misfits_the_nonlinear_model_at_small_amplitude(kv_curves):
    """The linearisation fails when z/A_f is not small: χ² well above 1 (the paper's point)."""
    r = fit_curve(kv_curves[0], "a11")
    assert r.reduced_chi2 > 3.0


def test_map_model_fit_runs():
    p = GrowthParameters().replace(free_amplitude=12e-9)
    r = simulate(p, model="map")
    c = curve_from_result(r, n_points=400, duration=r.time[-1], noise=0.05e-9, seed=9, lead=10)
    f = fit_curve(c, "map", fix={"cutoff_distance": 3e-9})
    assert abs(f.value("j0_fext") - 15e-9) < 3 * f.stderr("j0_fext")


def test_errors_and_batch_rows():
    c = _linear_curve("a11", 0)
    with pytest.raises(ValueError, match="parameters"):
        fit_curve(c, "a11", fix={"tau": 1.0})
    with pytest.raises(ValueError, match="model"):
        fit_curve(c, "bogus")
    flat = curve_from_function(lambda t: 0 * t, AF, VP, 0.01, noise=0.05e-9)
    with pytest.raises(DataError, match="no growth event"):
        fit_curve(flat, "a11")
    rows = fit_batch([c, flat], "a11")
    assert list(rows["status"]) == ["ok", "failed"]
    assert "no growth event" in rows["reason"].iloc[1]
    row = fit_row(c, "a9")
    assert {"p", "p_stderr", "beta", "beta_stderr", "alpha", "alpha_stderr"} <= set(row)
