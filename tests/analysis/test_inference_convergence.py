"""Posteriors that converge by default (issue 18): the whitened coordinates keep the density,
the adaptive run stops when converged or at max_steps and says so, a fixed --steps run is
the old fixed-length run, and a best fit whose reduced χ² the noise model cannot make is
said to be so."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner, Result
from scipy.stats import chi2

from tapgrowth.analysis.fitting import model_z
from tapgrowth.analysis.inference import (
    CHECK_EVERY,
    TAU_FACTOR,
    Coordinates,
    run_ensemble,
    sample_posterior,
)
from tapgrowth.analysis.synthetic import curve_from_function
from tapgrowth.cli import main
from tapgrowth.io.curves import Curve

AF, VP = 36e-9, 400e-9
TRUE = {"p": 20e-9 / math.pi * math.sqrt(2 * 3e-9), "beta": 1 / 143e-6, "alpha": 1.0}
DURATION, N_POINTS, LEAD, NOISE = 0.0068, 300, 10, 0.05e-9
T0 = LEAD * DURATION / (N_POINTS - 1)


def a11_curve(seed: int, noise: float = NOISE) -> Curve:
    return curve_from_function(
        lambda t: model_z("a11", t, TRUE, AF, VP),
        AF,
        VP,
        DURATION,
        n_points=N_POINTS,
        noise=noise,
        seed=seed,
        lead=LEAD,
    )


def run(*args: object) -> Result:
    return CliRunner().invoke(main, [str(a) for a in args])


def write_csv(c: Curve, p: Path) -> Path:
    """The curve as tapgrowth's CSV (as tests/analysis/test_inference.py writes it)."""
    seg = c.retract
    assert seg.time is not None
    rows = "\n".join(
        f"{ti * 1e3:.9g},{zi * 1e9:.9g},{ai * 1e9:.9g}"
        for ti, zi, ai in zip(seg.time, seg.piezo, seg.amplitude, strict=True)
    )
    p.write_text("# segment: retract\ntime [ms],z [nm],amplitude [nm]\n" + rows + "\n")
    return p


COMMON = ("--free-amplitude", "36nm", "--piezo-velocity", "400nm/s")


# ---------------------------------------------------------------- the coordinates


def _gaussian(mean: np.ndarray, cov: np.ndarray):  # type: ignore[no-untyped-def]
    prec = np.linalg.inv(cov)

    def logp(th: np.ndarray) -> np.ndarray:
        d = np.atleast_2d(th) - mean
        inside = np.all(np.atleast_2d(th) > 0, axis=1)
        return np.where(inside, -0.5 * np.einsum("ni,ij,nj->n", d, prec, d), -np.inf)

    return logp


def test_whitened_log_coordinates_sample_a_known_gaussian() -> None:
    """θ ~ N(μ, Σ) (correlation 0.9, μ/σ ≥ 5: the positive box truncates nothing), sampled in
    log coordinates whitened by a deliberately wrong covariance: the moments are μ and Σ.
    Without the Jacobian (Σ ln θ) the samples would have the density p(θ)/∏θ, the means
    lower by about σ²/μ (0.2 and 0.8 here, many MC errors)."""
    mean = np.array([5.0, 20.0])
    sd = np.array([1.0, 4.0])
    cov = np.array([[1.0, 0.9], [0.9, 1.0]]) * np.outer(sd, sd)
    coords = Coordinates(
        log=np.array([True, True]),
        centre=np.log(mean) + 0.1,
        chol=np.diag([0.3, 0.1]),
    )
    rng = np.random.default_rng(0)
    p0 = mean + 0.1 * sd * rng.standard_normal((16, 2))
    r = run_ensemble(_gaussian(mean, cov), p0, coords, ("a", "b"), steps=2000, burn=300, seed=1)
    s = r.chain.reshape(-1, 2)
    n_eff = s.shape[0] / max(r.autocorr_time.values())
    err = sd / math.sqrt(n_eff)
    np.testing.assert_array_less(np.abs(s.mean(axis=0) - mean), 4 * err)
    c = np.cov(s.T)
    np.testing.assert_allclose(np.sqrt(np.diag(c)), sd, rtol=0.1)
    assert c[0, 1] / math.sqrt(c[0, 0] * c[1, 1]) == pytest.approx(0.9, abs=0.03)
    # the log density returned is that of θ (the Jacobian taken off again)
    np.testing.assert_allclose(r.log_prob.ravel(), _gaussian(mean, cov)(s), rtol=1e-9)


def test_log_coordinates_carry_the_jacobian_of_a_flat_density() -> None:
    """A uniform density on [1, 10]²: mean 5.5, variance 81/12.  Without the Jacobian the log
    coordinates would sample ln θ uniformly: mean 9/ln 10 = 3.9."""

    def logp(th: np.ndarray) -> np.ndarray:
        th = np.atleast_2d(th)
        return np.where(np.all((th > 1) & (th < 10), axis=1), 0.0, -np.inf)

    coords = Coordinates(log=np.array([True, True]), centre=np.zeros(2), chol=np.eye(2))
    p0 = np.random.default_rng(2).uniform(2, 9, (16, 2))
    r = run_ensemble(logp, p0, coords, ("a", "b"), steps=1500, burn=200, seed=3)
    s = r.chain.reshape(-1, 2)
    np.testing.assert_allclose(s.mean(axis=0), 5.5, atol=0.25)
    np.testing.assert_allclose(s.var(axis=0), 81 / 12, rtol=0.12)
    assert s.min() > 1 and s.max() < 10


def test_whitened_and_native_samplers_give_the_same_posterior() -> None:
    """The a11 posterior of one curve by both samplers: medians within 0.15 and 68 % half
    widths within 10 % of each other (MC error of ~1500 effective samples each: ≈ 0.04 and 2 %)."""
    c = a11_curve(3)
    a = sample_posterior(c, "a11", t0=T0, steps=2000, burn=400, seed=3)
    b = sample_posterior(c, "a11", t0=T0, steps=2000, burn=400, seed=3, sampler="native")
    assert a.sampler == "whitened" and b.sampler == "native"
    qa, qb = a.quantiles(), b.quantiles()
    for n in TRUE:
        hw = 0.5 * (qb[n]["q84"] - qb[n]["q16"])
        assert abs(qa[n]["median"] - qb[n]["median"]) < 0.15 * hw, n
        assert 0.5 * (qa[n]["q84"] - qa[n]["q16"]) == pytest.approx(hw, rel=0.1), n


# ---------------------------------------------------------------- the adaptive run


@pytest.fixture(scope="module")
def adaptive() -> object:
    return sample_posterior(a11_curve(1), "a11", t0=T0, seed=2)


def test_default_run_samples_until_converged(adaptive: object) -> None:
    post = adaptive
    assert post.stopped == "converged" and post.converged, post.message  # type: ignore[attr-defined]
    assert post.steps % CHECK_EVERY == 0  # type: ignore[attr-defined]
    kept = post.chain.shape[1]  # type: ignore[attr-defined]
    assert kept == post.steps - post.burn  # type: ignore[attr-defined]
    assert all(kept > TAU_FACTOR * t for t in post.autocorr_time.values())  # type: ignore[attr-defined]
    d = post.diagnostics()  # type: ignore[attr-defined]
    assert d["stopped"] == "converged" and d["steps"] == post.steps  # type: ignore[attr-defined]
    assert d["max_steps"] == 20000


def test_adaptive_run_is_reproducible_and_stops_at_max_steps() -> None:
    c = a11_curve(4)
    a = sample_posterior(c, "a11", t0=T0, walkers=8, max_steps=200, seed=5)
    b = sample_posterior(c, "a11", t0=T0, walkers=8, max_steps=200, seed=5)
    np.testing.assert_array_equal(a.chain, b.chain)
    assert a.steps == 200 and a.stopped == "max_steps" and not a.converged
    assert "--max-steps 200" in a.message and "raise --max-steps" in a.message


def test_fixed_steps_run_is_a_fixed_length_run() -> None:
    post = sample_posterior(a11_curve(4), "a11", t0=T0, walkers=8, steps=300, burn=100, seed=5)
    assert (post.steps, post.burn, post.chain.shape[1]) == (300, 100, 200)
    assert post.stopped == "steps" and post.max_steps is None
    assert not post.converged and "run more --steps" in post.message


# ---------------------------------------------------------------- the noise model


def test_reduced_chi2_range_is_the_chi2_distribution(adaptive: object) -> None:
    post = adaptive
    lo, hi = post.chi2_range  # type: ignore[attr-defined]
    nu = post.fit.n_points - 3  # type: ignore[attr-defined]  # p, β, α (the onset given)
    assert (lo, hi) == pytest.approx((chi2.ppf(1e-6, nu) / nu, chi2.isf(1e-6, nu) / nu))
    assert lo < post.fit.reduced_chi2 < hi and post.warnings == []  # type: ignore[attr-defined]


def test_a_noiseless_curve_says_the_noise_model_fails(tmp_path: Path) -> None:
    """Without noise σ is estimated from the curve's roundoff and interpolation, the best fit
    is hundreds of σ off somewhere: the posterior says the noise model does not describe it."""
    c = a11_curve(0, noise=0.0)
    post = sample_posterior(c, "a11", t0=T0, walkers=8, steps=60, burn=10, seed=0)
    assert post.fit.reduced_chi2 > post.chi2_range[1]
    assert len(post.warnings) == 1 and "noise model" in post.warnings[0]
    assert post.to_json_dict()["warnings"] == post.warnings
    args = (write_csv(c, tmp_path / "noiseless.csv"), *COMMON)
    r = run("fit", *args, "--method", "mcmc", "--walkers", "8", "--steps", "60", "--burn", "10")
    assert r.exit_code == 0, r.output
    assert "WARNING: reduced chi2" in r.output and "noise model" in r.output
    r = run(
        "fit",
        *args,
        "--method",
        "mcmc",
        "--walkers",
        "8",
        "--steps",
        "60",
        "--burn",
        "10",
        "--json",
    )
    d = json.loads(r.output)
    assert len(d["warnings"]) == 1 and d["diagnostics"]["stopped"] == "steps"
    assert d["diagnostics"]["steps"] == 60


def test_cli_max_steps_is_refused_where_it_does_nothing(tmp_path: Path) -> None:
    args = (write_csv(a11_curve(0), tmp_path / "c.csv"), *COMMON)
    r = run("fit", *args, "--method", "mcmc", "--steps", "100", "--max-steps", "500")
    assert r.exit_code == 2 and "--max-steps" in r.output and "--steps" in r.output
    r = run("fit", *args, "--max-steps", "500")
    assert r.exit_code == 2 and "--max-steps" in r.output and "mcmc" in r.output
    r = run("fit", *args, "--method", "mcmc", "--max-steps", "50")
    assert r.exit_code == 2 and "max_steps" in r.output
