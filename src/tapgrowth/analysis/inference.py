"""Posterior sampling of the fit parameters, model comparison and identifiability.

Works for every model of the fit registry (:data:`~tapgrowth.analysis.fit_models.FIT_MODELS`)
through its :class:`~tapgrowth.analysis.fit_models.FitProblem` (the prepared points, σ, and
a residual vectorised over parameter sets).

Likelihood.  The points z_i = A_f − A_i are independent Gaussian about the model with the
noise σ of the amplitude *estimated from the data*
(:func:`~tapgrowth.io.curves.estimate_noise`: the median absolute second difference, which
the smooth parts of the curve — its flat lead-in and its slow tail — do not bias), the
weight of the least-squares fit: ln L(θ) = −χ²(θ)/2 − n ln(σ√(2π)), χ² = Σ r_i²,
r_i = (z_i − z(t_i; θ))/σ.  σ is not a parameter of the posterior: with hundreds of points
its own relative error (≈ 1/√(2n)) is a few %, below the binomial error of any coverage
check.  The points, σ and the onset t0 are those of the least-squares fit
(:func:`posterior_problem`): t0 is conditioned on, not marginalised, and every model fitted
to a curve sees the same points (comparable WAIC/LOO).

Priors.  Uniform within each parameter's bounds (the registry's); an infinite bound is
replaced by :data:`UNBOUNDED_FACTOR` × the parameter's scale (e.g. β ≤ 10⁴/span: a relaxation
time down to 10⁻⁴ of the fitted span, far below the sampling interval), so that the posterior
is proper even where the data do not bound a parameter.  ``priors={NAME: (lo, hi)}``
(``--prior NAME=lo:hi``) replaces a parameter's interval.

Sampler.  emcee's affine-invariant ensemble sampler (Foreman-Mackey et al., PASP 125, 306
(2013); maintained, pure Python, and it evaluates all walkers in one call of the vectorised
residual).  Affine invariance makes it insensitive to the very different scales and the
strong linear correlations of the parameters (p and β trade off); walkers start in a small
ball about the least-squares optimum.

Diagnostics.  The integrated autocorrelation time τ of each parameter is emcee's estimate
over the ensemble (Goodman & Weare; :func:`emcee.autocorr.integrated_time`), the right one
for an ensemble whose walkers are not independent chains; the effective sample size is
n_walkers × n_kept / τ.  The rank-normalised split R-hat of Vehtari et al. (Bayesian
Analysis 16, 667 (2021); :func:`~tapgrowth.analysis.rhat.split_rhat_rank`, the computation of
:func:`arviz.rhat`) over :data:`RHAT_GROUPS` disjoint groups of walkers checks that the
walkers agree.  A run is ``converged`` when the kept chain is longer
than :data:`TAU_FACTOR` τ of every parameter (emcee's advice) and every R-hat is below
:data:`RHAT_MAX`; otherwise the ``message`` says why and the intervals must not be trusted.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.analysis.fit_models import FitProblem, fit_model
from tapgrowth.analysis.fitting import FitResult, fit_curve
from tapgrowth.analysis.rhat import split_rhat_rank
from tapgrowth.errors import MissingExtraError, ParameterError
from tapgrowth.io.curves import Curve

__all__ = [
    "DEFAULT_BURN",
    "DEFAULT_STEPS",
    "DEFAULT_WALKERS",
    "QUANTILES",
    "RHAT_MAX",
    "TAU_FACTOR",
    "UNBOUNDED_FACTOR",
    "Posterior",
    "check_run",
    "log_likelihood_pointwise",
    "parse_priors",
    "posterior_problem",
    "prior_bounds",
    "sample_posterior",
]

FloatArray = NDArray[np.float64]

DEFAULT_WALKERS = 32
DEFAULT_STEPS = 3000
DEFAULT_BURN = 1000
#: an infinite bound of the prior is this many times the parameter's scale
UNBOUNDED_FACTOR = 1e4
#: converged: the kept chain is longer than this many autocorrelation times
TAU_FACTOR = 50.0
#: converged: every R-hat below this
RHAT_MAX = 1.01
#: the quantiles reported: name -> probability
QUANTILES = {"q025": 0.025, "q16": 0.16, "median": 0.5, "q84": 0.84, "q975": 0.975}


def _emcee() -> Any:
    try:
        import emcee
    except ImportError:  # pragma: no cover - the extra is in the test environment
        raise MissingExtraError("emcee", "mcmc") from None
    return emcee


def _arviz() -> Any:
    import warnings

    try:
        with warnings.catch_warnings():  # its announcement of a refactor, at import
            warnings.simplefilter("ignore", FutureWarning)
            import arviz
    except ImportError:  # pragma: no cover
        raise MissingExtraError("arviz", "mcmc") from None
    return arviz


def prior_bounds(
    problem: FitProblem, priors: Mapping[str, tuple[float, float]] | None = None
) -> FloatArray:
    """The uniform prior's interval [SI] of each free parameter, shape ``(len(free), 2)``.

    The registry's bounds, an infinite one replaced by ±:data:`UNBOUNDED_FACTOR` × scale;
    ``priors`` overrides a parameter (a finite ``lo < hi``, else :class:`ParameterError`).
    """
    priors = dict(priors or {})
    unknown = sorted(set(priors) - set(problem.free))
    if unknown:
        raise ParameterError(
            f"--prior {unknown}: the free parameters of {problem.model.name} are "
            f"{', '.join(problem.free)}"
        )
    out = np.empty((len(problem.free), 2))
    for k, name in enumerate(problem.free):
        par = problem.model.parameter(name)
        lo, hi = par.bounds(problem.context)
        s = par.scale(problem.context)
        if not math.isfinite(lo):
            lo = -UNBOUNDED_FACTOR * s
        if not math.isfinite(hi):
            hi = UNBOUNDED_FACTOR * s
        if name in priors:
            lo, hi = (float(v) for v in priors[name])
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ParameterError(
                    f"--prior {name}={lo:g}:{hi:g}: need finite lo < hi [{par.unit or '1'}]"
                )
        out[k] = lo, hi
    return out


def _chi2_function(problem: FitProblem) -> Callable[[FloatArray], FloatArray]:
    """χ²(θ) for arrays of parameter sets ``(n, k)``: one compiled call for all of them —
    the closed form for a11/a9 with every parameter free
    (:mod:`tapgrowth.analysis.linear_likelihood`), the core's integrator in a compiled loop
    for the models of a growth model (kv, map and their creep-shape forms such as
    kv-spectrum: :mod:`tapgrowth.analysis.kv_likelihood`, the fixed parameters filled in) —
    else the problem's own vectorised residual."""
    from tapgrowth.analysis.kv_likelihood import (
        NONLINEAR_MODELS,
        PARAMETERS,
        make_setup,
        nonlinear_chi2,
    )
    from tapgrowth.analysis.linear_likelihood import LINEAR_MODELS, linear_chi2

    name = problem.model.name
    ctx = problem.context
    if name in LINEAR_MODELS and problem.free == ("p", "beta", "alpha"):

        def fast(theta: FloatArray) -> FloatArray:
            return linear_chi2(
                name,
                theta,
                problem.t,
                problem.z,
                problem.sigma,
                ctx.free_amplitude,
                ctx.piezo_velocity,
            )

        return fast
    growth = problem.model.growth_model
    sets = problem.model.creep_sets
    names = problem.model.names
    if growth is not None and growth in NONLINEAR_MODELS and (names == PARAMETERS or sets):
        setup = make_setup(problem.t, ctx.free_amplitude, ctx.piezo_velocity)
        free_cols = [names.index(n) for n in problem.free]
        full0 = np.array([problem.fixed.get(n, math.nan) for n in names])

        def nonlinear(theta: FloatArray) -> FloatArray:
            th = np.atleast_2d(np.asarray(theta, dtype=np.float64))
            full = np.repeat(full0[None, :], th.shape[0], axis=0)
            full[:, free_cols] = th
            core, elements = sets(full) if sets is not None else (full, None)
            return nonlinear_chi2(
                growth,
                core,
                problem.t,
                problem.z,
                problem.sigma,
                ctx.free_amplitude,
                ctx.piezo_velocity,
                setup,
                problem.model.spectrum if sets is None else None,
                elements,
            )

        return nonlinear
    return problem.chi2


def _log_posterior(problem: FitProblem, bounds: FloatArray) -> Callable[[FloatArray], FloatArray]:
    """ln p(θ | data) up to a constant, for an array of parameter sets ``(n, k)``: −χ²/2
    inside the prior box, −∞ outside (emcee's ``vectorize=True`` form).  For a11/a9 with
    every parameter free, the prior test and χ² are one compiled call
    (:func:`~tapgrowth.analysis.linear_likelihood.linear_log_posterior`)."""
    from tapgrowth.analysis.linear_likelihood import LINEAR_MODELS, linear_log_posterior

    name = problem.model.name
    if name in LINEAR_MODELS and problem.free == ("p", "beta", "alpha"):
        t = np.ascontiguousarray(problem.t, dtype=np.float64)
        z = np.ascontiguousarray(problem.z, dtype=np.float64)
        b = np.ascontiguousarray(bounds, dtype=np.float64)
        af, vp = problem.context.free_amplitude, problem.context.piezo_velocity

        def linear(theta: FloatArray) -> FloatArray:
            return linear_log_posterior(name, theta, b, t, z, problem.sigma, af, vp)

        return linear
    lo, hi = bounds[:, 0], bounds[:, 1]
    chi2 = _chi2_function(problem)

    def logp(theta: FloatArray) -> FloatArray:
        th = np.atleast_2d(np.asarray(theta, dtype=np.float64))
        inside = np.all((th > lo) & (th < hi), axis=1)
        out = np.full(th.shape[0], -np.inf)
        if np.any(inside):
            out[inside] = -0.5 * chi2(th[inside])
        return out

    return logp


def log_likelihood_pointwise(problem: FitProblem, theta: FloatArray) -> FloatArray:
    """ln N(z_i | z(t_i; θ), σ²) of every point for parameter sets ``theta`` (..., k):
    shape (..., n_points).  What WAIC and PSIS-LOO need."""
    r = problem.residual(theta)
    return np.asarray(
        -0.5 * r**2 - math.log(problem.sigma * math.sqrt(2.0 * math.pi)), dtype=np.float64
    )


@dataclass(frozen=True)
class Posterior:
    """A sampled posterior of a fit's free parameters (SI units).

    Attributes
    ----------
    fit : FitResult
        The least-squares fit the walkers started from (its t0 and window are used).
    problem : FitProblem
        The points, σ [m] and model sampled.
    chain : ndarray (n_walkers, n_kept, k)
        The samples after the burn-in [SI, the :attr:`names` in order].
    log_prob : ndarray (n_walkers, n_kept)
        ln posterior of each sample (up to a constant).
    prior : ndarray (k, 2)
        The uniform prior's interval of each parameter [SI].
    acceptance_fraction : float
        Mean acceptance fraction of the walkers.
    autocorr_time : dict
        ``{name: τ}`` in steps.
    rhat : dict
        ``{name: R-hat}`` (rank-normalised split, over groups of walkers).
    steps, burn, seed : int
        The run: steps per walker, steps discarded, seed of the sampler.
    """

    fit: FitResult
    problem: FitProblem
    chain: FloatArray
    log_prob: FloatArray
    prior: FloatArray
    acceptance_fraction: float
    autocorr_time: dict[str, float]
    rhat: dict[str, float]
    steps: int
    burn: int
    seed: int
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def model(self) -> str:
        """The fit model's name."""
        return self.problem.model.name

    @property
    def names(self) -> tuple[str, ...]:
        """The sampled (free) parameters."""
        return self.problem.free

    @property
    def units(self) -> dict[str, str]:
        """``{name: SI unit}`` of the sampled parameters."""
        u = self.problem.model.units
        return {n: u[n] for n in self.names}

    @property
    def samples(self) -> FloatArray:
        """All kept samples, shape ``(n_walkers × n_kept, k)`` [SI]."""
        return self.chain.reshape(-1, self.chain.shape[-1])

    @property
    def n_effective(self) -> dict[str, float]:
        """Effective sample size n_walkers × n_kept / τ of each parameter."""
        n = self.chain.shape[0] * self.chain.shape[1]
        return {k: n / v if v > 0 else float(n) for k, v in self.autocorr_time.items()}

    @property
    def converged(self) -> bool:
        """Chain longer than :data:`TAU_FACTOR` τ and every R-hat below :data:`RHAT_MAX`."""
        return not self._problems()

    def _problems(self) -> list[str]:
        out = []
        n_kept = self.chain.shape[1]
        for name, tau in self.autocorr_time.items():
            if not (math.isfinite(tau) and n_kept > TAU_FACTOR * tau):
                out.append(
                    f"{name}: autocorrelation time {tau:.3g} steps, the chain after burn-in "
                    f"({n_kept}) is shorter than {TAU_FACTOR:g} of them"
                )
        for name, r in self.rhat.items():
            if not (math.isfinite(r) and r < RHAT_MAX):
                out.append(f"{name}: R-hat {r:.4g} ≥ {RHAT_MAX}")
        return out

    @property
    def message(self) -> str:
        """Why the run is not converged (intervals not to be trusted), or that it is."""
        probs = self._problems()
        if not probs:
            return (
                f"converged: {self.chain.shape[1]} steps after burn-in > {TAU_FACTOR:g} τ, "
                f"R-hat < {RHAT_MAX}"
            )
        return (
            "NOT CONVERGED, the intervals are not reliable (run more --steps or a longer "
            "--burn): " + "; ".join(probs)
        )

    def quantiles(self) -> dict[str, dict[str, float]]:
        """``{name: {"q025", "q16", "median", "q84", "q975": value}}`` [SI]."""
        s = self.samples
        qs = np.quantile(s, list(QUANTILES.values()), axis=0)
        return {
            n: {q: float(qs[j, k]) for j, q in enumerate(QUANTILES)}
            for k, n in enumerate(self.names)
        }

    def summary(self) -> dict[str, dict[str, Any]]:
        """The ``"posterior"`` object of ``fit --json``: quantiles and unit per parameter."""
        out: dict[str, dict[str, Any]] = {}
        for n, q in self.quantiles().items():
            out[n] = {
                "median": q["median"],
                "q16": q["q16"],
                "q84": q["q84"],
                "q025": q["q025"],
                "q975": q["q975"],
                "unit": self.units[n],
            }
        return out

    def diagnostics(self) -> dict[str, Any]:
        """The ``"diagnostics"`` object of ``fit --json``."""
        return {
            "acceptance_fraction": self.acceptance_fraction,
            "autocorr_time": dict(self.autocorr_time),
            "n_effective": self.n_effective,
            "rhat": dict(self.rhat),
            "converged": self.converged,
            "message": self.message,
            "walkers": int(self.chain.shape[0]),
            "steps": self.steps,
            "burn": self.burn,
            "seed": self.seed,
        }

    def to_json_dict(self) -> dict[str, Any]:
        """The ``fit --method mcmc --json`` object: the least-squares one plus
        ``method``, ``posterior``, ``prior`` and ``diagnostics``."""
        d = self.fit.to_json_dict()
        d["method"] = "mcmc"
        d["posterior"] = self.summary()
        d["prior"] = {
            n: {"lo": float(self.prior[k, 0]), "hi": float(self.prior[k, 1])}
            for k, n in enumerate(self.names)
        }
        d["diagnostics"] = self.diagnostics()
        return d

    def thinned(self, max_draws: int = 1000) -> FloatArray:
        """Samples thinned evenly along each walker to at most ``max_draws`` in all,
        shape ``(n_walkers, n_draws, k)``."""
        nw, nk, _ = self.chain.shape
        step = max(1, math.ceil(nw * nk / max_draws))
        return self.chain[:, ::step, :]

    def inference_data(self, max_draws: int = 1000) -> Any:
        """An ArviZ InferenceData: ``posterior`` (every kept sample, walkers as chains) and,
        on thinned draws, ``log_likelihood`` (pointwise, variable ``z``) and
        ``observed_data``."""
        az = _arviz()
        post = {n: self.chain[:, :, k] for k, n in enumerate(self.names)}
        th = self.thinned(max_draws)
        ll = log_likelihood_pointwise(self.problem, th)
        return az.from_dict(
            posterior=post,
            log_likelihood={"z": ll},
            observed_data={"z": self.problem.z},
            dims={"z": ["point"]},
            attrs={
                "model": self.model,
                "noise_m": self.problem.sigma,
                "units": ", ".join(f"{n}: {u or '1'}" for n, u in self.units.items()),
            },
        )

    def predictive_band(self, max_draws: int = 400, seed: int = 0) -> dict[str, FloatArray]:
        """Posterior-predictive quantiles of z at the fitted times [m]: the model on thinned
        draws plus Gaussian noise of σ; keys ``q025``, ``q16``, ``median``, ``q84``,
        ``q975`` (arrays like ``problem.t``)."""
        th = self.thinned(max_draws).reshape(-1, len(self.names))
        zm = self.problem.z - self.problem.residual(th) * self.problem.sigma
        rng = np.random.default_rng(seed)
        zp = zm + self.problem.sigma * rng.standard_normal(zm.shape)
        qs = np.quantile(zp, list(QUANTILES.values()), axis=0)
        return {q: np.asarray(qs[j]) for j, q in enumerate(QUANTILES)}

    def figure_corner(self, **kwargs: Any) -> Any:
        """The corner plot, a Figure (:func:`tapgrowth.plotting.inference.figure_corner`)."""
        from tapgrowth.plotting.inference import figure_corner

        return figure_corner(self, **kwargs)

    def plot_band(self, ax: Any = None, **kwargs: Any) -> Any:
        """Data with the 68/95 % posterior-predictive band
        (:func:`tapgrowth.plotting.inference.plot_band`)."""
        from tapgrowth.plotting.inference import plot_band

        return plot_band(self, ax, **kwargs)


#: walkers are pooled into this many groups for R-hat
RHAT_GROUPS = 4


def _grouped_rhat(chain: FloatArray, names: Sequence[str]) -> dict[str, float]:
    """Rank-normalised split R-hat with the walkers pooled into :data:`RHAT_GROUPS` groups,
    each group's walkers concatenated into one series.  One walker of an ensemble is a short
    correlated series (n_kept/τ effective samples): R-hat over single walkers would
    fluctuate by ~τ/n_kept above 1 however long the chain; groups compare disjoint sets of
    walkers (and, split, the two halves of each set)."""
    nw = chain.shape[0]
    g = RHAT_GROUPS if nw % RHAT_GROUPS == 0 else 2
    grouped = chain.reshape(g, nw // g * chain.shape[1], chain.shape[2])
    return {n: split_rhat_rank(grouped[:, :, j]) for j, n in enumerate(names)}


def posterior_problem(fit: FitResult, fix: Mapping[str, float] | None = None) -> FitProblem:
    """The :class:`FitProblem` of a least-squares fit: its points and σ, times from its
    (fitted) onset, a point before the onset seen by the model at t − t0 = 0, as in the fit.
    Every model fitted to a curve thus sees the same points (comparable likelihoods)."""
    from tapgrowth.analysis.fit_models import FitContext

    span = float(fit.time[-1]) if fit.time[-1] > 0 else 1.0
    ctx = FitContext(
        free_amplitude=fit.free_amplitude, piezo_velocity=fit.piezo_velocity, span=span
    )
    return FitProblem(
        fit_model(fit.model),
        np.ascontiguousarray(np.maximum(fit.time, 0.0)),
        np.ascontiguousarray(fit.z),
        float(fit.noise),
        ctx,
        dict(fix or {}),
    )


def check_run(walkers: int, steps: int, burn: int, k: int) -> None:
    """Refuse a run of ``walkers`` × ``steps`` (``burn`` discarded) for ``k`` free parameters
    that the sampler cannot make (:class:`ParameterError` naming the values)."""
    if walkers < 2 * k or walkers % 2:
        raise ParameterError(
            f"walkers = {walkers}: need an even number ≥ {2 * k} (twice the {k} parameters)"
        )
    if burn < 0 or steps <= burn + 10:
        raise ParameterError(f"steps = {steps}, burn = {burn}: need 0 ≤ burn < steps − 10")


def _start_ball(
    fit: FitResult, problem: FitProblem, bounds: FloatArray, walkers: int, rng: Any
) -> FloatArray:
    k = len(problem.free)
    best = np.array([fit.value(n) for n in problem.free])
    width = np.empty(k)
    for j, n in enumerate(problem.free):
        se = fit.stderr(n)
        s = problem.model.parameter(n).scale(problem.context)
        width[j] = se if (math.isfinite(se) and se > 0) else 1e-4 * s
    lo, hi = bounds[:, 0], bounds[:, 1]
    inside = np.all((best > lo) & (best < hi))
    if not inside:  # a prior that excludes the optimum: start spread over the prior
        return np.asarray(lo + (hi - lo) * rng.uniform(0.05, 0.95, (walkers, k)))
    width = np.minimum(width, 0.01 * (hi - lo))
    p0 = best + width * rng.standard_normal((walkers, k))
    # a draw past an edge is reflected into the prior (a clip would put every such walker at
    # one value: walkers that are not linearly independent, which emcee refuses, or a
    # coordinate that never moves); then the walkers are kept off the edges by less than the
    # optimum's own distance to them (a prior spanning decades, τN from 1e-9 to 1e4 spans,
    # has an optimum within 1e-6 of its width from the lower edge)
    p0 = np.where(p0 < lo, 2.0 * lo - p0, p0)
    p0 = np.where(p0 > hi, 2.0 * hi - p0, p0)
    margin = np.minimum(1e-6 * (hi - lo), 1e-3 * np.minimum(best - lo, hi - best))
    return np.asarray(np.clip(p0, lo + margin, hi - margin))


def sample_posterior(
    curve: Curve,
    model: str = "a11",
    *,
    walkers: int = DEFAULT_WALKERS,
    steps: int = DEFAULT_STEPS,
    burn: int = DEFAULT_BURN,
    seed: int = 0,
    priors: Mapping[str, tuple[float, float]] | None = None,
    fit: FitResult | None = None,
    **fit_options: Any,
) -> Posterior:
    """Sample the posterior of ``model``'s free parameters for ``curve`` (module doc).

    Parameters
    ----------
    curve : Curve
        The data (its retract segment, as :func:`~tapgrowth.analysis.fitting.fit_curve`).
    model : str
        A registered fit model.
    walkers, steps, burn : int
        Ensemble size (even, ≥ 2k), steps per walker, steps discarded as burn-in.
    seed : int
        Seed of the starting ball and of the sampler (the run is deterministic).
    priors : mapping, optional
        ``{name: (lo, hi)}`` [SI] uniform prior intervals replacing the default.
    fit : FitResult, optional
        The least-squares fit to start from (default: made here with ``fit_options``).
    **fit_options
        ``free_amplitude``, ``piezo_velocity``, ``t0``, ``fix``, ``t_end``
        (:func:`~tapgrowth.analysis.fitting.fit_curve`).
    """
    emcee = _emcee()
    fm = fit_model(model)
    fix = dict(fit_options.get("fix") or {})
    fm.check_fixed(fix)
    if fit is None:
        fit = fit_curve(curve, model, **fit_options)
    problem = posterior_problem(fit, fix)
    k = len(problem.free)
    if k == 0:
        raise ParameterError(f"model {model}: every parameter is fixed, nothing to sample")
    check_run(walkers, steps, burn, k)
    bounds = prior_bounds(problem, priors)
    rng = np.random.default_rng(seed)
    p0 = _start_ball(fit, problem, bounds, walkers, rng)
    sampler = emcee.EnsembleSampler(walkers, k, _log_posterior(problem, bounds), vectorize=True)
    sampler.random_state = np.random.RandomState(seed).get_state()
    sampler.run_mcmc(p0, steps, progress=False)
    chain = np.ascontiguousarray(np.swapaxes(sampler.get_chain(discard=burn), 0, 1))
    logp = np.ascontiguousarray(sampler.get_log_prob(discard=burn).T)
    taus = emcee.autocorr.integrated_time(np.swapaxes(chain, 0, 1), tol=0, quiet=True)
    rh = _grouped_rhat(chain, problem.free)
    return Posterior(
        fit=fit,
        problem=problem,
        chain=chain,
        log_prob=logp,
        prior=bounds,
        acceptance_fraction=float(np.mean(sampler.acceptance_fraction)),
        autocorr_time={n: float(taus[j]) for j, n in enumerate(problem.free)},
        rhat={n: float(rh[n]) for n in problem.free},
        steps=int(steps),
        burn=int(burn),
        seed=int(seed),
    )


def parse_priors(items: Sequence[str], model: str) -> dict[str, tuple[float, float]]:
    """``["NAME=lo:hi", ...]`` (SI or with units, e.g. ``beta=1e3:1e5``,
    ``relaxation_time=10us:1ms``) as ``{name: (lo, hi)}`` [SI]."""
    from tapgrowth.units import UnitError, parse_quantity

    units = fit_model(model).units
    out: dict[str, tuple[float, float]] = {}
    for item in items:
        name, sep, rng = item.partition("=")
        name = name.strip()
        lo_s, sep2, hi_s = rng.partition(":")
        if not sep or not sep2 or not lo_s.strip() or not hi_s.strip():
            raise ParameterError(f"--prior {item!r}: expected NAME=lo:hi")
        if name not in units:
            raise ParameterError(
                f"--prior {name!r}: model {model} has parameters {', '.join(units)}"
            )
        u = units[name].replace("^", "**")
        try:
            lo = parse_quantity(lo_s.strip(), u, name=f"--prior {name}")
            hi = parse_quantity(hi_s.strip(), u, name=f"--prior {name}")
        except UnitError as exc:
            raise ParameterError(str(exc)) from None
        if not lo < hi:
            raise ParameterError(f"--prior {item!r}: need lo < hi")
        out[name] = (lo, hi)
    return out
