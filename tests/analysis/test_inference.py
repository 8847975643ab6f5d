"""Posterior sampling (analysis.inference): agreement with the Laplace approximation,
calibration of the intervals on synthetic curves of known truth, diagnostics, every
registered model, the compiled χ², and the CLI contract."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner, Result
from hypothesis import given
from hypothesis import strategies as st
from scipy.stats import binom

from tapgrowth.analysis.fit_models import fit_model, fit_model_names
from tapgrowth.analysis.fitting import fit_problem, model_z
from tapgrowth.analysis.inference import (
    QUANTILES,
    Posterior,
    parse_priors,
    prior_bounds,
    sample_posterior,
)
from tapgrowth.analysis.linear_likelihood import linear_chi2
from tapgrowth.analysis.synthetic import curve_from_function
from tapgrowth.cli import main
from tapgrowth.errors import ParameterError
from tapgrowth.io.curves import Curve

# the paper's Sec. IV regime (Figs. 10-11): A_f = 36 nm, J0·F_ext = 20 nm, τN = 143 µs,
# d_c = 3 nm, v_p = 400 nm/s, noise 0.05 nm
AF, VP = 36e-9, 400e-9
TRUE = {"p": 20e-9 / math.pi * math.sqrt(2 * 3e-9), "beta": 1 / 143e-6, "alpha": 1.0}
DURATION, N_POINTS, LEAD, NOISE = 0.0068, 300, 10, 0.05e-9
T0 = LEAD * DURATION / (N_POINTS - 1)


def a11_curve(seed: int, n_points: int = N_POINTS) -> Curve:
    return curve_from_function(
        lambda t: model_z("a11", t, TRUE, AF, VP),
        AF,
        VP,
        DURATION,
        n_points=n_points,
        noise=NOISE,
        seed=seed,
        lead=LEAD,
    )


@pytest.fixture(scope="module")
def posterior() -> Posterior:
    return sample_posterior(a11_curve(3), "a11", t0=T0, walkers=24, steps=2500, burn=700, seed=3)


def test_posterior_matches_laplace_approximation(posterior: Posterior) -> None:
    """Eq. A11 is nearly linear in its parameters over their posterior width at this noise,
    so the posterior is close to the Gaussian of the least-squares covariance (Laplace):
    medians at the optimum, widths the standard errors."""
    fit = posterior.fit
    q = posterior.quantiles()
    for n in TRUE:
        se = fit.stderr(n)
        assert abs(q[n]["median"] - fit.value(n)) < 0.2 * se
        half68 = 0.5 * (q[n]["q84"] - q[n]["q16"])
        assert half68 == pytest.approx(se, rel=0.15)
        # a Gaussian's 95 % interval is 1.96/0.994 times its 68 % one
        assert (q[n]["q975"] - q[n]["q025"]) / (2 * half68) == pytest.approx(1.97, rel=0.1)
    s = posterior.samples
    r = np.corrcoef(s[:, 0], s[:, 1])[0, 1]
    assert r == pytest.approx(fit.correlations["p,beta"], abs=0.1)


def test_diagnostics_and_json(posterior: Posterior) -> None:
    d = posterior.to_json_dict()
    assert d["method"] == "mcmc"
    assert set(d["posterior"]) == set(TRUE)
    for v in d["posterior"].values():
        assert set(v) == {"median", "q16", "q84", "q025", "q975", "unit"}
        assert v["q025"] < v["q16"] < v["median"] < v["q84"] < v["q975"]
    g = d["diagnostics"]
    assert {
        "acceptance_fraction",
        "autocorr_time",
        "n_effective",
        "rhat",
        "converged",
        "message",
    } <= set(g)
    assert 0.2 < g["acceptance_fraction"] < 0.9
    n = 24 * (2500 - 700)
    for k in TRUE:
        assert g["n_effective"][k] == pytest.approx(n / g["autocorr_time"][k])
    assert g["converged"] is True, g["message"]
    json.dumps(d)


def test_short_run_is_flagged_not_converged() -> None:
    post = sample_posterior(a11_curve(4), "a11", t0=T0, walkers=8, steps=60, burn=10, seed=1)
    assert not post.converged
    assert post.message.startswith("NOT CONVERGED")
    assert "autocorrelation time" in post.message


@pytest.mark.parametrize("model", fit_model_names())
def test_every_registered_model_samples(model: str) -> None:
    """Every model of the registry gives a posterior with the contract's keys (a short run:
    the nonlinear models take ~1 ms a parameter set)."""
    c = a11_curve(5, n_points=120)
    fix = {"cutoff_distance": 3e-9} if model in ("kv", "map") else {}
    walkers = max(8, 2 * sum(n not in fix for n in fit_model(model).names))  # emcee: ≥ 2k
    post = sample_posterior(c, model, t0=T0, fix=fix, walkers=walkers, steps=40, burn=10, seed=2)
    assert post.names == tuple(n for n in post.problem.model.names if n not in fix)
    lo, hi = post.prior[:, 0], post.prior[:, 1]
    assert np.all((post.samples > lo) & (post.samples < hi))
    assert set(post.summary()) == set(post.names)
    assert np.all(np.isfinite(post.log_prob))


def test_compiled_chi2_equals_problem_chi2() -> None:
    """The compiled closed form against the registry's vectorised residual."""
    rng = np.random.default_rng(0)
    for model in ("a11", "a9"):
        pr = fit_problem(a11_curve(6), model, t0=T0)
        th = np.array([TRUE["p"], TRUE["beta"], TRUE["alpha"]]) * (
            1 + 0.3 * rng.standard_normal((50, 3))
        )
        got = linear_chi2(model, th, pr.t, pr.z, pr.sigma, AF, VP)
        np.testing.assert_allclose(got, pr.chi2(th), rtol=1e-10)


def test_start_ball_of_an_optimum_near_a_wide_priors_edge_has_independent_walkers() -> None:
    """τN's prior spans 1e-9 to 1e4 times the span: an optimum of 50 µs on a 9 ms curve lies
    within 1e-6 of the prior's width from its lower edge, where a clip at that margin put
    every walker at one value (emcee refused the start: 'large condition number')."""
    from emcee.ensemble import walkers_independent

    from tapgrowth import GrowthParameters
    from tapgrowth.analysis.fitting import fit_curve
    from tapgrowth.analysis.inference import _start_ball, posterior_problem
    from tapgrowth.analysis.synthetic import curve_from_result
    from tapgrowth.growth import simulate

    p = GrowthParameters.from_flat(free_amplitude=10e-9, j0_fext=14e-9, relaxation_time=50e-6)
    res = simulate(p, "kv")
    c = curve_from_result(res, n_points=300, duration=res.time[-1], noise=0.05e-9, seed=0, lead=10)
    fix = {"cutoff_distance": 3e-9}
    fit = fit_curve(c, "kv", fix=fix)
    problem = posterior_problem(fit, fix)
    bounds = prior_bounds(problem)
    j = problem.free.index("relaxation_time")
    lo, hi = bounds[j]
    assert fit.value("relaxation_time") - lo < 1e-6 * (hi - lo)  # the case
    p0 = _start_ball(fit, problem, bounds, 8, np.random.default_rng(0))
    assert np.all((p0 > bounds[:, 0]) & (p0 < bounds[:, 1]))
    assert np.ptp(p0[:, j]) > 0.1 * fit.stderr("relaxation_time")
    assert walkers_independent(p0)
    post = sample_posterior(c, "kv", t0=fit.t0, fix=fix, walkers=8, steps=40, burn=10, seed=1)
    assert np.all(np.isfinite(post.log_prob))


def test_priors_bound_the_samples_and_are_validated() -> None:
    c = a11_curve(7)
    pr = fit_problem(c, "a11", t0=T0)
    b = prior_bounds(pr)
    assert np.all(np.isfinite(b)) and np.all(b[:, 0] < b[:, 1])
    lo, hi = 0.999, 1.001
    post = sample_posterior(
        c, "a11", t0=T0, priors={"alpha": (lo, hi)}, walkers=8, steps=80, burn=20, seed=0
    )
    a = post.samples[:, 2]
    assert a.min() > lo and a.max() < hi
    with pytest.raises(ParameterError):
        prior_bounds(pr, {"gamma": (0, 1)})
    with pytest.raises(ParameterError):
        parse_priors(["beta=5:1"], "a11")
    assert parse_priors(["relaxation_time=10us:1ms"], "kv") == {
        "relaxation_time": pytest.approx((1e-5, 1e-3))
    }


def test_bad_run_options() -> None:
    with pytest.raises(ParameterError):
        sample_posterior(a11_curve(1), "a11", t0=T0, walkers=3)
    with pytest.raises(ParameterError):
        sample_posterior(a11_curve(1), "a11", t0=T0, steps=100, burn=100)


def test_intervals_are_calibrated_a11() -> None:
    """50 curves of Eq. A11 (Sec. IV regime, known truth and noise): the 68 % and 95 %
    intervals contain the truth at their nominal rates, within the 99.7 % binomial range."""
    n_seeds = 50
    hits = {n: {"68": 0, "95": 0} for n in TRUE}
    for s in range(n_seeds):
        post = sample_posterior(
            a11_curve(100 + s), "a11", t0=T0, walkers=16, steps=1000, burn=300, seed=s
        )
        q = post.quantiles()
        for n, v in TRUE.items():
            hits[n]["68"] += q[n]["q16"] <= v <= q[n]["q84"]
            hits[n]["95"] += q[n]["q025"] <= v <= q[n]["q975"]
    for level, prob in (("68", 0.68), ("95", 0.95)):
        lo, hi = binom.interval(0.997, n_seeds, prob)
        for n in TRUE:
            assert lo <= hits[n][level] <= hi, (n, level, hits)
    assert QUANTILES["q16"] == 0.16


def kv_curve(seed: int) -> tuple[Curve, float]:
    """A curve of the continuous Kelvin-Voigt model in the Sec. IV regime (α = 1: the sample
    moves at v_p), 400 points to the return of the amplitude, 20 of them before the onset,
    noise 0.05 nm; and its onset [s]."""
    from tapgrowth.analysis.synthetic import curve_from_result
    from tapgrowth.growth import simulate
    from tapgrowth.params import GrowthParameters

    p = GrowthParameters().replace(
        j0_fext=TRUE_KV["j0_fext"],
        relaxation_time=TRUE_KV["relaxation_time"],
        cutoff_distance=3e-9,
        piezo_velocity=VP,
        free_amplitude=AF,
    )
    r = simulate(p, model="kv")
    dur = float(r.time[-1])
    c = curve_from_result(r, n_points=400, duration=dur, noise=NOISE, seed=seed, lead=20)
    return c, 20 * dur / 399


TRUE_KV = {"j0_fext": 20e-9, "relaxation_time": 143e-6, "alpha": 1.0}


def test_intervals_are_calibrated_kv() -> None:
    """20 curves of the continuous Kelvin-Voigt model (Sec. IV regime, d_c held at its true
    3 nm, known noise), sampled with the kv model through its compiled likelihood: the 68 %
    and 95 % intervals contain the truth at their nominal rates, within the 99.7 % binomial
    range (68 %: 7 … 19 of 20; 95 %: 15 … 20 of 20)."""
    n_seeds = 20
    hits = {n: {"68": 0, "95": 0} for n in TRUE_KV}
    for s in range(n_seeds):
        c, t0 = kv_curve(100 + s)
        post = sample_posterior(
            c,
            "kv",
            t0=t0,
            fix={"cutoff_distance": 3e-9},
            walkers=16,
            steps=1000,
            burn=300,
            seed=s,
        )
        q = post.quantiles()
        for n, v in TRUE_KV.items():
            hits[n]["68"] += q[n]["q16"] <= v <= q[n]["q84"]
            hits[n]["95"] += q[n]["q025"] <= v <= q[n]["q975"]
    for level, prob in (("68", 0.68), ("95", 0.95)):
        lo, hi = binom.interval(0.997, n_seeds, prob)
        for n in TRUE_KV:
            assert lo <= hits[n][level] <= hi, (n, level, hits)


@pytest.fixture(scope="module")
def csv_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    c = a11_curve(11)
    seg = c.retract
    assert seg.time is not None
    p = tmp_path_factory.mktemp("mcmc") / "curve.csv"
    rows = "\n".join(
        f"{ti * 1e3:.9g},{zi * 1e9:.9g},{ai * 1e9:.9g}"
        for ti, zi, ai in zip(seg.time, seg.piezo, seg.amplitude, strict=True)
    )
    p.write_text("# segment: retract\ntime [ms],z [nm],amplitude [nm]\n" + rows + "\n")
    return p


def run(*args: object) -> Result:
    return CliRunner().invoke(main, [str(a) for a in args])


COMMON = ("--free-amplitude", "36nm", "--piezo-velocity", "400nm/s")


def test_cli_mcmc_json_contract(csv_file: Path) -> None:
    r = run(
        "fit",
        csv_file,
        *COMMON,
        "--method",
        "mcmc",
        "--walkers",
        "12",
        "--steps",
        "300",
        "--burn",
        "100",
        "--seed",
        "4",
        "--json",
    )
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert set(d["posterior"]) == set(TRUE)
    assert d["posterior"]["beta"]["unit"] == "1/s"
    assert set(d["diagnostics"]["rhat"]) == set(TRUE)
    assert isinstance(d["diagnostics"]["converged"], bool)
    # deterministic for a seed
    r2 = run(
        "fit",
        csv_file,
        *COMMON,
        "--method",
        "mcmc",
        "--walkers",
        "12",
        "--steps",
        "300",
        "--burn",
        "100",
        "--seed",
        "4",
        "--json",
    )
    assert json.loads(r2.output)["posterior"] == d["posterior"]


def test_cli_mcmc_text_warns_and_out_files(csv_file: Path, tmp_path: Path) -> None:
    import arviz as az

    out = tmp_path / "o"
    r = run(
        "fit",
        csv_file,
        *COMMON,
        "--method",
        "mcmc",
        "--walkers",
        "8",
        "--steps",
        "60",
        "--burn",
        "10",
        "--out",
        out,
    )
    assert r.exit_code == 0, r.output
    assert "WARNING: NOT CONVERGED" in r.output
    assert "95 %" in r.output
    for name in ("posterior.json", "posterior.nc", "corner.png", "band.png"):
        assert (out / name).stat().st_size > 0
    idata = az.from_netcdf(out / "posterior.nc")  # type: ignore[no-untyped-call]
    assert set(idata.posterior.data_vars) == set(TRUE)
    assert idata.posterior.sizes["chain"] == 8
    assert idata.log_likelihood["z"].shape[-1] == idata.observed_data["z"].size


def test_cli_bad_prior_is_exit_2(csv_file: Path) -> None:
    r = run("fit", csv_file, *COMMON, "--method", "mcmc", "--prior", "gamma=0:1")
    assert r.exit_code == 2
    assert "gamma" in r.output
    r = run("fit", csv_file, *COMMON, "--prior", "beta=1:2")
    assert r.exit_code == 2


def test_profile_determined_matches_laplace_on_the_full_curve() -> None:
    """On the whole Sec. IV curve Eq. A11 is nearly linear in its parameters: the 95 %
    profile interval is the optimum ± 1.96 standard errors (Wilks / Laplace)."""
    from tapgrowth.analysis.fitting import fit_curve
    from tapgrowth.analysis.identifiability import identifiability

    c = a11_curve(1)
    fit = fit_curve(c, "a11", t0=T0)
    ident = identifiability(c, fit)
    for n in TRUE:
        d = ident[n]
        assert d["verdict"] == "determined"
        se = fit.stderr(n)
        assert d["profile_lower"] == pytest.approx(fit.value(n) - 1.96 * se, abs=0.25 * se)
        assert d["profile_upper"] == pytest.approx(fit.value(n) + 1.96 * se, abs=0.25 * se)


@given(
    best=st.floats(-1e3, 1e3),
    sigma=st.floats(1e-6, 1e3),
    k0=st.floats(0.0, 1.9),
    k1=st.floats(2.0, 60.0),
)
def test_profile_crossing_is_exact_for_a_quadratic_profile(
    best: float, sigma: float, k0: float, k1: float
) -> None:
    """Between a point inside the 95 % interval (k0 σ from the optimum) and one outside
    (k1 σ, Δχ² up to 3600), the interpolated end of a quadratic profile Δχ² = ((x − x̂)/σ)²
    is x̂ + 1.96 σ, however far the outer point (interpolating Δχ² linearly gave x̂ + 0.07 σ
    at k1 = 60)."""
    from tapgrowth.analysis.identifiability import DELTA_CHI2_95, _crossing

    x0, x1 = best + k0 * sigma, best + k1 * sigma
    got = _crossing(x0, ((x0 - best) / sigma) ** 2, x1, ((x1 - best) / sigma) ** 2)
    want = best + math.sqrt(DELTA_CHI2_95) * sigma
    assert got == pytest.approx(want, rel=1e-9, abs=1e-9 * (abs(best) + k1 * sigma))


def test_profile_short_window_leaves_alpha_undetermined() -> None:
    """A curve cut at 0.25 ms (≈ 1.7 τN, long before the minimum of z): the slope term
    α v_p t is ≲ 0.1 nm there, at the noise — the velocity ratio is not determined, while the
    growth's amplitude and rate still are."""
    from tapgrowth.analysis.fitting import fit_curve
    from tapgrowth.analysis.identifiability import identifiability

    c = a11_curve(1)
    fit = fit_curve(c, "a11", t0=T0, t_end=0.25e-3)
    ident = identifiability(c, fit)
    assert ident["alpha"]["verdict"] == "not determined"
    assert ident["p"]["verdict"] == "determined"


def test_cli_profile_json(csv_file: Path) -> None:
    r = run("fit", csv_file, *COMMON, "--profile", "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert {v["verdict"] for v in d["identifiability"].values()} == {"determined"}
    r = run("fit", csv_file, *COMMON, "--profile")
    assert "identifiability" in r.output


def test_cli_without_arviz_refuses_what_needs_it_before_sampling(
    csv_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """ArviZ (extra mcmc) is needed only for posterior.nc and WAIC/LOO: without it those are
    refused with the extra's name, exit 2, before any sampling and with nothing written."""
    import sys

    import tapgrowth.analysis.inference as inference

    def no_sampling(*a: object, **k: object) -> None:
        raise AssertionError("sampled before refusing")

    monkeypatch.setitem(sys.modules, "arviz", None)  # `import arviz` now fails
    monkeypatch.setattr(inference, "sample_posterior", no_sampling)
    mc = ("--method", "mcmc", "--walkers", "8", "--steps", "60", "--burn", "10")
    for extra in (("--out", str(tmp_path / "o")), ("--compare", "a11,a9")):
        r = run("fit", csv_file, *COMMON, *mc, *extra)
        assert r.exit_code == 2, r.output
        assert "arviz is required for this feature: pip install 'tapgrowth[mcmc]'" in r.output
    assert not (tmp_path / "o").exists()
