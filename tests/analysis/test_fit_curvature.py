"""The least-squares check of the curvature matrix (a ridge warns, a well-conditioned fit does
not) and profiles that stop at a parameter's bound (issue 18, "Fits that mislead")."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import lmfit
import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tapgrowth import GrowthParameters
from tapgrowth.analysis.fitting import (
    RIDGE_FACTOR,
    curvature_check,
    fit_curve,
    model_z,
    result_row,
)
from tapgrowth.analysis.identifiability import DELTA_CHI2_95, model_domain, profile_likelihood
from tapgrowth.analysis.synthetic import curve_from_function, curve_from_result
from tapgrowth.cli import main
from tapgrowth.growth import simulate

sys.path.insert(0, str(Path(__file__).parent))
from curve_files import write_retract_csv

J0, DC = 20e-9, 3e-9
NOISE = (0.9, -1.1, 0.7, -0.8, 1.2)


@pytest.fixture(scope="module")
def ridge_curve():
    """The issue's case: Kelvin–Voigt, A_f 20 nm, J0·F_ext 20 nm, d_c 3 nm, τN 143 µs,
    v_p 400 nm/s, noise 0.05 nm — at A_f 20 nm J0·F_ext and d_c enter almost only through
    p = (J0·F_ext/π)√(2d_c) (Eq. A11's parameter), so the fit with d_c free lies on a ridge."""
    p = GrowthParameters().replace(free_amplitude=20e-9, j0_fext=J0, cutoff_distance=DC)
    r = simulate(p, model="kv")
    return curve_from_result(r, n_points=600, duration=r.time[-1], noise=0.05e-9, seed=1, lead=20)


@pytest.fixture(scope="module")
def ridge_fit(ridge_curve):
    return fit_curve(ridge_curve, "kv")


# ---------------------------------------------------------------- the check itself


def _lmfit(residual, **values):
    params = lmfit.Parameters()
    for k, v in values.items():
        params.add(k, value=v, min=-100.0, max=100.0)
    return lmfit.Minimizer(residual, params).minimize(method="leastsq")


def test_a_quadratic_chi2_gives_3_84_at_the_ends():
    """Independent check: for a model linear in its parameters χ² is exactly quadratic, so
    Δχ² at θ̂ ± 1.96σ along the covariance's path is 3.84 (whatever the correlation)."""
    x = np.linspace(0.0, 1.0, 50)
    rng = np.random.default_rng(3)
    y = 1.0 + 2.0 * x + 0.1 * rng.standard_normal(x.size)

    def residual(p):
        return (y - (p["a"].value + p["b"].value * x)) / 0.1

    res = _lmfit(residual, a=0.5, b=0.5)
    curv, warnings = curvature_check(residual, res.params, res.covar, res.redchi, res.var_names)
    assert warnings == ()
    for ends in curv["delta_chi2_95"].values():
        assert ends == pytest.approx([DELTA_CHI2_95, DELTA_CHI2_95], rel=1e-3)
    # the intercept and slope of points on [0, 1] are correlated: −√3/2 ≈ −0.87 for many points
    assert curv["max_correlation"] == pytest.approx(-0.866, abs=0.03)


def test_a_flat_direction_is_flagged():
    """r_1 = ½ tanh(a − 1): χ² grows as (a − 1)²/4 near the optimum (σ_a = 2) but levels off
    at 1/4, so at the quadratic 95 % ends (a − 1 = ±3.9) Δχ² is 0.25, not 3.84: a flat
    ridge, whose quadratic error is far too small."""

    def residual(p):
        a, b = p["a"].value, p["b"].value
        r = [0.5 * math.tanh(a - 1.0), (b - 1.0) / 0.5 + 0.3 * (a - 1.0)]
        return np.array([*r, *NOISE])  # constant residuals: a reduced χ² of order 1

    res = _lmfit(residual, a=1.5, b=1.5)
    curv, warnings = curvature_check(residual, res.params, res.covar, res.redchi, res.var_names)
    assert "a" in curv["ridge"]
    assert curv["delta_chi2_95"]["a"] == pytest.approx([0.25, 0.25], abs=0.01)
    assert warnings and "--profile" in warnings[0] and "a" in warnings[0]


def test_a_singular_curvature_matrix_is_flagged():
    """χ² independent of b: no covariance at all."""

    def residual(p):
        return np.array([p["a"].value - 1.0, 2.0 * (p["a"].value - 1.0), *NOISE])

    res = _lmfit(residual, a=1.5, b=1.5)
    curv, warnings = curvature_check(residual, res.params, res.covar, res.redchi, res.var_names)
    assert res.covar is None
    assert curv["ridge"] == ["a", "b"] and "singular" in warnings[0]


def test_ridge_fit_warns_naming_the_parameters(ridge_fit):
    r = ridge_fit
    assert r.success
    assert r.warnings, r.curvature
    w = r.warnings[0]
    assert "j0_fext" in w and "cutoff_distance" in w and "--profile" in w
    assert {"j0_fext", "cutoff_distance"} <= set(r.curvature["ridge"])
    assert abs(r.curvature["max_correlation"]) > 0.999
    d = r.to_json_dict()
    assert d["warnings"] == list(r.warnings)
    assert d["curvature"]["ridge"] == r.curvature["ridge"]
    json.dumps(d["curvature"])  # plain JSON
    row = result_row({"file": "f", "curve": "0", "model": "kv"}, r)
    assert row["fit_warning"] == " | ".join(r.warnings)


def test_fixed_cutoff_does_not_warn(ridge_curve):
    """The same curve with d_c held at its true value: the curvature matrix is well
    conditioned and χ² quadratic over the intervals (the warning can stay silent)."""
    r = fit_curve(ridge_curve, "kv", fix={"cutoff_distance": DC})
    assert r.warnings == ()
    assert r.curvature["ridge"] == []
    lo, hi = DELTA_CHI2_95 / RIDGE_FACTOR**2, DELTA_CHI2_95 * RIDGE_FACTOR**2
    for ends in r.curvature["delta_chi2_95"].values():
        assert all(lo <= e <= hi for e in ends)
    assert abs(r.value("j0_fext") - J0) < 3 * r.stderr("j0_fext")


def test_clean_a11_fit_does_not_warn():
    af, vp = 32e-9, 400e-9
    true = {"p": 7.8 * 1e-9**1.5, "beta": 5000.0, "alpha": 0.25}
    c = curve_from_function(
        lambda t: model_z("a11", t, true, af, vp), af, vp, 6e-3, noise=0.05e-9, seed=1, lead=20
    )
    r = fit_curve(c, "a11")
    assert r.warnings == () and r.to_json_dict()["warnings"] == []
    assert r.curvature["condition_number"] < 1e3
    assert result_row({"file": "f", "curve": "0", "model": "a11"}, r)["fit_warning"] == ""


def test_fit_numbers_do_not_depend_on_the_check(ridge_curve):
    """The check only adds: the values and errors are those of the fit without it."""
    a = fit_curve(ridge_curve, "kv", fix={"cutoff_distance": DC})
    b = fit_curve(ridge_curve, "kv", fix={"cutoff_distance": DC}, check_curvature=False)
    assert a.parameters == b.parameters and a.reduced_chi2 == b.reduced_chi2
    assert b.curvature == {} and b.warnings == ()


# ---------------------------------------------------------------- profiles at a bound


def test_profile_of_the_ridge_stops_at_the_domain_and_covers_the_truth(ridge_curve, ridge_fit):
    """Before: a step of the j0_fext scan went to 65 µm and the core refused it (exit 2).
    Now the scan ends at the model's domain (10 µm), reported open, at bound."""
    pr = profile_likelihood(ridge_curve, ridge_fit, "j0_fext")
    assert model_domain("kv", "j0_fext") == (0.0, 10e-6)
    assert pr.upper <= 10e-6 and pr.upper_at_bound and not pr.bounded_above
    assert pr.upper_note
    assert pr.lower <= J0 <= pr.upper  # the profile interval covers the truth
    assert np.all(pr.values <= 10e-6)
    assert pr.below_fit <= 0.0


def test_profile_reports_chi2_below_the_ridge_fit(ridge_curve, ridge_fit):
    """On the ridge the least-squares fit stops short of the minimum (here with d_c held at
    its true 3 nm, χ² is 1.2 lower — measured with fit_curve, t0 held): the profile of d_c
    meets values below the fit's χ² and says so instead of hiding them (Δχ²_p ≥ 0)."""
    pr = profile_likelihood(ridge_curve, ridge_fit, "cutoff_distance")
    assert pr.below_fit < -0.1
    assert pr.below_fit_at < ridge_fit.value("cutoff_distance")


def _cli(ridge_curve, tmp_path, *extra):
    f = write_retract_csv(ridge_curve, tmp_path / "kv20.csv")
    args = ["fit", str(f), "--model", "kv", "--free-amplitude", "20nm", "--piezo-velocity"]
    return CliRunner().invoke(main, [*args, "400nm/s", *extra])


def test_cli_warns_of_the_ridge(ridge_curve, tmp_path):
    res = _cli(ridge_curve, tmp_path, "--json")
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert d["warnings"] and "--profile" in d["warnings"][0]
    assert {"j0_fext", "cutoff_distance"} <= set(d["curvature"]["ridge"])
    txt = _cli(ridge_curve, tmp_path)
    assert txt.exit_code == 0 and "WARNING: the standard errors of j0_fext" in txt.output
    fixed = _cli(ridge_curve, tmp_path, "--fix", "cutoff_distance=3nm")
    assert fixed.exit_code == 0 and "WARNING" not in fixed.output


def _check_open_ends(ident):
    for v in ident.values():
        assert v["lower_at_bound"] == (not v["bounded_below"])
        assert v["upper_at_bound"] == (not v["bounded_above"])
        assert v["profile_lower"] <= v["profile_upper"]


def test_cli_profile_json_carries_the_open_ends(ridge_curve, tmp_path):
    res = _cli(
        ridge_curve, tmp_path, "--fix", "relaxation_time=143us", "--fix", "alpha=1", "--profile"
    )
    assert res.exit_code == 0, res.output
    js = _cli(
        ridge_curve,
        tmp_path,
        *("--fix", "relaxation_time=143us", "--fix", "alpha=1", "--profile", "--json"),
    )
    ident = json.loads(js.output)["identifiability"]
    assert set(ident) == {"j0_fext", "cutoff_distance"}
    _check_open_ends(ident)


@pytest.mark.slow
def test_cli_profile_of_the_issue_case(ridge_curve, tmp_path):
    """The issue's command: every parameter free, --profile (exit 2 before; ≈ 90 s)."""
    res = _cli(ridge_curve, tmp_path, "--profile", "--json")
    assert res.exit_code == 0, res.output
    ident = json.loads(res.output)["identifiability"]
    _check_open_ends(ident)
    assert ident["j0_fext"]["upper_at_bound"] and ident["j0_fext"]["profile_upper"] <= 10e-6


def _a11_curve(seed: int):
    af, vp = 32e-9, 400e-9
    true = {"p": 7.8 * 1e-9**1.5, "beta": 5000.0, "alpha": 0.25}
    return curve_from_function(
        lambda t: model_z("a11", t, true, af, vp), af, vp, 6e-3, noise=0.05e-9, seed=seed, lead=20
    )


@pytest.fixture(scope="module")
def a11_fit():
    c = _a11_curve(2)
    return c, fit_curve(c, "a11", t0=fit_curve(c, "a11").t0)


@settings(
    max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    name=st.sampled_from(["p", "beta", "alpha"]),
    below=st.floats(0.0, 4.0),
    above=st.floats(0.0, 4.0),
)
def test_profile_near_a_bound_never_crashes(a11_fit, name, below, above):
    """Property: with the scanned interval's bounds anywhere from the optimum itself to 4σ
    from it, the profile never raises, stays within the bounds, brackets the optimum, and
    each end is either a Δχ² crossing or marked at bound."""
    c, fit = a11_fit
    best, se = fit.value(name), fit.stderr(name)
    lo, hi = best - below * se, best + above * se
    pr = profile_likelihood(c, fit, name, bounds=(lo, hi))
    assert lo <= pr.lower <= best <= pr.upper <= hi
    assert np.all((pr.values >= lo) & (pr.values <= hi))
    for bounded, at_bound, note in (
        (pr.bounded_below, pr.lower_at_bound, pr.lower_note),
        (pr.bounded_above, pr.upper_at_bound, pr.upper_note),
    ):
        assert at_bound == (not bounded)
        assert bool(note) == at_bound
    # a side with the bound beyond the 95 % point (≈ 1.96σ) is closed by the curve, one with
    # the bound well inside it is open at the bound (a11's χ² is near quadratic here)
    for dist, bounded in ((below, pr.bounded_below), (above, pr.bounded_above)):
        if dist > 2.5:
            assert bounded
        if dist < 1.5:
            assert not bounded
    assert math.isfinite(pr.lower) and math.isfinite(pr.upper)
