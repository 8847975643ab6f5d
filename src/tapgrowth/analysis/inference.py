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
residual), with its stretch move, in coordinates u where the posterior is nearly isotropic
(``sampler="whitened"``, the default; :class:`Coordinates`): every parameter whose prior
interval is positive is sampled as its logarithm, and y = centre + L u with L the Cholesky
factor of the least-squares covariance carried to y.  The walkers start from draws of that
Laplace approximation (each parameter's spread capped at 1 % of its prior, as before).  The
change of variables keeps the posterior exactly: the sampler's target is
ln p(θ(u)) + Σ_log y_j (the log of the Jacobian |∂θ/∂u| = |det L| ∏_log θ_j, its constant
dropped), so the θ it returns have the density of θ within the same prior box (tests: a
Gaussian of known covariance, a flat density, and the a11 posterior against the native
sampler).  What cuts the autocorrelation time is the logarithm: the stretch move is affine
invariant, so the linear whitening changes its steps only through the start, but a product
of powers that the curve determines (J0·F_ext √d_c on a Kelvin-Voigt curve with d_c free,
correlation −1 + 1e-9 at the optimum) is a curved ridge in θ and a straight one in ln θ.
Measured on the kv curve of issue 18 (A_f 12 nm, d_c free): τ ≈ 200 steps in θ (the issue's
runs), ≈ 50 in the whitened logarithms (900-step runs); emcee's differential-evolution
moves (0.8 DE + 0.2 snooker) in the same coordinates accepted 3 % of the proposals there
(τ ≥ 60, R-hat 1.2), while on Eq. A11 they gave τ ≈ 11 against the stretch move's 35: they
are not the default, since a posterior that is not Gaussian is the case that needs help.
``sampler="native"`` is the sampler before issue 18 (θ itself, a diagonal ball of one
standard error): a result made with it is reproduced exactly.

Length of the run.  By default (``steps=None``) the sampler runs until converged, the
monitoring of emcee's documentation ("Saving & monitoring progress"): every
:data:`CHECK_EVERY` steps τ is estimated on the kept chain, and the run stops when the kept
chain is longer than :data:`TAU_FACTOR` τ of every parameter, τ changed by less than
:data:`TAU_CHANGE` since the last check and every R-hat is below :data:`RHAT_MAX`, or at
``max_steps`` (:data:`DEFAULT_MAX_STEPS`), when the ``message`` says what to change.  Its
burn-in is :data:`AUTO_BURN_TAUS` τ (of the previous check) unless ``burn`` is given.
``steps=N`` is a fixed-length run of N steps (burn-in :data:`DEFAULT_BURN` unless given).

Noise model.  The posterior is that of independent Gaussian errors of the estimated σ.  When
the best fit's reduced χ² lies outside the central 1 − 2 × :data:`CHI2_TAIL` of χ²_ν/ν (ν =
points − varied parameters, the distribution a fit within that noise has;
:attr:`Posterior.chi2_range`), the noise model does not describe the curve and
:attr:`Posterior.warnings` says so (``"warnings"`` of the JSON, ``WARNING:`` lines of the
text): a noiseless curve, whose σ is estimated from roundoff and interpolation, is the usual
case.  The tail of 1e-6 (4.75 standard deviations of a Gaussian) rather than a conventional
1e-3 leaves room for the error of the estimated σ itself (a few % in σ, twice that in χ²),
which the χ² distribution does not include.

Diagnostics.  The integrated autocorrelation time τ of each parameter is emcee's estimate
over the ensemble (Goodman & Weare; :func:`emcee.autocorr.integrated_time`), on the θ of the
chain, the right one for an ensemble whose walkers are not independent chains; the effective
sample size is n_walkers × n_kept / τ.  The rank-normalised split R-hat of Vehtari et al.
(Bayesian Analysis 16, 667 (2021); :func:`~tapgrowth.analysis.rhat.split_rhat_rank`, the
computation of :func:`arviz.rhat`) over :data:`RHAT_GROUPS` disjoint groups of walkers checks
that the walkers agree.  A run is ``converged`` when the kept chain
is longer than :data:`TAU_FACTOR` τ of every parameter (emcee's advice) and every R-hat is
below :data:`RHAT_MAX`; otherwise the ``message`` says why and the intervals must not be
trusted.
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
    "AUTO_BURN_TAUS",
    "CHECK_EVERY",
    "CHI2_TAIL",
    "DEFAULT_BURN",
    "DEFAULT_MAX_STEPS",
    "DEFAULT_SAMPLER",
    "DEFAULT_STEPS",
    "DEFAULT_WALKERS",
    "QUANTILES",
    "RHAT_MAX",
    "SAMPLERS",
    "TAU_CHANGE",
    "TAU_FACTOR",
    "UNBOUNDED_FACTOR",
    "Coordinates",
    "EnsembleRun",
    "Posterior",
    "box_coordinates",
    "check_adaptive",
    "check_run",
    "laplace_covariance",
    "log_likelihood_pointwise",
    "parse_priors",
    "posterior_problem",
    "prior_bounds",
    "run_ensemble",
    "sample_posterior",
    "whitened_coordinates",
]

FloatArray = NDArray[np.float64]

DEFAULT_WALKERS = 32
#: the steps of a fixed-length run before issue 18 (``steps=DEFAULT_STEPS``; the default now
#: samples until converged)
DEFAULT_STEPS = 3000
#: the burn-in of a fixed-length run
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
        The run: steps per walker run, steps discarded, seed of the sampler.
    max_steps : int or None
        The longest run allowed of an adaptive run (None: a fixed-length run).
    stopped : str
        Why the run stopped: ``"steps"`` (a fixed-length run), ``"converged"`` or
        ``"max_steps"`` (an adaptive run).
    sampler : str
        The sampler's coordinates and moves (:data:`SAMPLERS`).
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
    max_steps: int | None = None
    stopped: str = "steps"
    sampler: str = "native"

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
        """Why the run is not converged (intervals not to be trusted) and what to change, or
        that it is."""
        probs = self._problems()
        if not probs:
            return (
                f"converged: {self.chain.shape[1]} steps after burn-in > {TAU_FACTOR:g} τ, "
                f"R-hat < {RHAT_MAX}"
            )
        if self.stopped == "max_steps":
            hint = (
                f"stopped at --max-steps {self.max_steps}: raise --max-steps, or --fix or "
                "--prior a parameter the curve does not determine (see --profile)"
            )
        else:
            hint = (
                "run more --steps or a longer --burn, or leave out --steps to sample until "
                "converged"
            )
        return f"NOT CONVERGED, the intervals are not reliable ({hint}): " + "; ".join(probs)

    @property
    def chi2_range(self) -> tuple[float, float]:
        """The reduced χ² a fit within the noise model has but for a probability of
        :data:`CHI2_TAIL` in each tail: the quantiles of χ²_ν/ν, ν the fit's degrees of
        freedom (points − varied parameters, the onset among them when it was fitted)."""
        from scipy.stats import chi2

        nu = max(1, self.fit.n_points - self.n_varied)
        return float(chi2.ppf(CHI2_TAIL, nu) / nu), float(chi2.isf(CHI2_TAIL, nu) / nu)

    @property
    def n_varied(self) -> int:
        """Parameters varied by the least-squares fit (the sampled ones and a fitted onset)."""
        return len(self.names) + (self.fit.t0_stderr is not None)

    @property
    def warnings(self) -> list[str]:
        """What makes the posterior misleading beyond convergence: a best fit whose reduced
        χ² lies outside :attr:`chi2_range` (the noise model — independent Gaussian errors of
        the estimated σ — does not describe the curve: the intervals are those of a wrong
        likelihood)."""
        out = []
        rc = self.fit.reduced_chi2
        lo, hi = self.chi2_range
        if math.isfinite(rc) and not lo <= rc <= hi:
            nu = max(1, self.fit.n_points - self.n_varied)
            what = "above" if rc > hi else "below"
            cause = (
                "the model misses the curve or the noise σ is underestimated"
                if rc > hi
                else "the noise σ is overestimated or the points are correlated"
            )
            out.append(
                f"reduced chi2 {rc:.3g} of the best fit is {what} {lo if rc < lo else hi:.3g}, "
                f"the {CHI2_TAIL:g} tail of chi2 with {nu} degrees of freedom: the noise model "
                f"(independent Gaussian errors of sigma {self.problem.sigma:.3g} m) does not "
                f"describe the curve ({cause}): the posterior's intervals are not calibrated"
            )
        return out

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
            "stopped": self.stopped,
            "max_steps": self.max_steps,
            "sampler": self.sampler,
            "reduced_chi2_range": list(self.chi2_range),
        }

    def to_json_dict(self) -> dict[str, Any]:
        """The ``fit --method mcmc --json`` object: the least-squares one plus
        ``method``, ``posterior``, ``prior`` and ``diagnostics``; ``warnings`` are the
        posterior's (:attr:`warnings`), the least-squares fit's (of its standard errors, which
        a posterior does not report) move to ``least_squares_warnings``."""
        d = self.fit.to_json_dict()
        d["method"] = "mcmc"
        d["posterior"] = self.summary()
        d["prior"] = {
            n: {"lo": float(self.prior[k, 0]), "hi": float(self.prior[k, 1])}
            for k, n in enumerate(self.names)
        }
        d["diagnostics"] = self.diagnostics()
        d["least_squares_warnings"] = d.pop("warnings", [])
        d["warnings"] = list(self.warnings)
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


def check_adaptive(walkers: int, max_steps: int, burn: int | None, k: int) -> None:
    """Refuse an adaptive run (:class:`ParameterError` naming the values): ``walkers`` as
    :func:`check_run`, ``max_steps`` at least one check (:data:`CHECK_EVERY`), a given
    ``burn`` below ``max_steps`` − 10."""
    check_run(walkers, max(max_steps, CHECK_EVERY), 0, k)
    if max_steps < CHECK_EVERY:
        raise ParameterError(f"max_steps = {max_steps}: need ≥ {CHECK_EVERY} (one check)")
    if burn is not None and (burn < 0 or max_steps <= burn + 10):
        raise ParameterError(
            f"max_steps = {max_steps}, burn = {burn}: need 0 ≤ burn < max_steps − 10"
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


#: the samplers: ``"whitened"`` (the default: positive parameters as logarithms, whitened by
#: the least-squares covariance, started from that Laplace approximation) and ``"native"``
#: (the parameters as they are, a diagonal ball about the optimum: the sampler before
#: issue 18, kept so that a result made with it can be reproduced); module doc
SAMPLERS = ("whitened", "native")
DEFAULT_SAMPLER = "whitened"
#: an adaptive run (``steps=None``) stops at the latest after this many steps
DEFAULT_MAX_STEPS = 20000
#: an adaptive run checks convergence every this many steps (as emcee's documentation does)
CHECK_EVERY = 100
#: an adaptive run stops when τ changed by less than this fraction since the last check
TAU_CHANGE = 0.01
#: an adaptive run discards this many autocorrelation times (of the previous check) as burn-in
AUTO_BURN_TAUS = 5.0
#: a posterior whose best fit has a reduced χ² beyond the two tails of this probability of the
#: χ² distribution with the fit's degrees of freedom says that the noise model does not
#: describe the curve (module doc)
CHI2_TAIL = 1e-6


@dataclass(frozen=True)
class Coordinates:
    """The coordinates u the sampler moves in: θ_j = exp(y_j) for a parameter whose prior is
    positive (``log``), θ_j = y_j otherwise, and y = centre + L u.

    The density of u is p(θ(u)) |∂θ/∂u| = p(θ(u)) |det L| ∏_log θ_j, so ln p_u(u) =
    ln p(θ(u)) + Σ_log y_j + const (:meth:`log_jacobian`): the sampled θ have exactly the
    posterior of θ (the same prior box, the same density); only the steps differ.  With L the
    Cholesky factor of the least-squares covariance of y, u is nearly isotropic where the
    Laplace approximation holds, and a product of powers of the parameters that the curve
    determines (J0·F_ext √d_c, Eq. A11's p) is a straight line in y: a ridge an
    affine-invariant sampler follows, where in θ it is curved.
    """

    log: NDArray[np.bool_]
    centre: FloatArray
    chol: FloatArray

    def theta(self, u: FloatArray) -> FloatArray:
        """θ of the points u (n, k)."""
        y = self.centre + np.atleast_2d(u) @ self.chol.T
        with np.errstate(over="ignore"):
            return np.asarray(np.where(self.log, np.exp(y), y), dtype=np.float64)

    def u(self, theta: FloatArray) -> FloatArray:
        """u of the parameter sets θ (n, k) (θ_j > 0 where ``log``)."""
        from scipy.linalg import solve_triangular

        th = np.atleast_2d(theta)
        y = np.where(self.log, np.log(np.where(self.log, th, 1.0)), th)
        return np.asarray(solve_triangular(self.chol, (y - self.centre).T, lower=True).T)

    def log_jacobian(self, u: FloatArray) -> FloatArray:
        """ln |∂θ/∂u| − ln |det L| = Σ_log y_j of the points u (..., k)."""
        y = self.centre + np.asarray(u) @ self.chol.T
        return np.asarray(np.sum(np.where(self.log, y, 0.0), axis=-1), dtype=np.float64)


def laplace_covariance(fit: FitResult, names: Sequence[str]) -> FloatArray | None:
    """The least-squares covariance [SI] of ``names`` (their standard errors and correlations),
    or None where a standard error is missing or the matrix is not positive definite."""
    k = len(names)
    se = np.array([fit.stderr(n) for n in names])
    if not np.all(np.isfinite(se) & (se > 0)):
        return None
    corr = np.eye(k)
    for a in range(k):
        for b in range(a + 1, k):
            c = fit.correlations.get(f"{names[a]},{names[b]}")
            if c is None:
                c = fit.correlations.get(f"{names[b]},{names[a]}", 0.0)
            corr[a, b] = corr[b, a] = float(c)
    cov = corr * np.outer(se, se)
    try:
        np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        return None
    return np.asarray(cov)


def whitened_coordinates(
    fit: FitResult, problem: FitProblem, bounds: FloatArray, centre: FloatArray | None = None
) -> Coordinates:
    """The :class:`Coordinates` of a posterior: log for every parameter whose prior interval
    is positive, centred on the least-squares optimum (or ``centre`` [SI]), L the Cholesky
    factor of the least-squares covariance carried to y (∂y/∂θ = 1/θ for a log parameter),
    or of its diagonal (the start ball's widths) where that covariance is not usable."""
    names = problem.free
    log = np.asarray(bounds[:, 0] > 0.0)
    best = np.array([fit.value(n) for n in names]) if centre is None else np.asarray(centre)
    dy = np.where(log, 1.0 / np.where(log, best, 1.0), 1.0)
    cov = laplace_covariance(fit, names)
    chol = None
    if cov is not None and np.all(best[log] > 0):
        try:
            chol = np.linalg.cholesky(cov * np.outer(dy, dy))
        except np.linalg.LinAlgError:
            chol = None
    if chol is None or not np.all(np.isfinite(chol)):
        width = np.array(
            [
                fit.stderr(n)
                if math.isfinite(fit.stderr(n)) and fit.stderr(n) > 0
                else 1e-4 * problem.model.parameter(n).scale(problem.context)
                for n in names
            ]
        )
        width = np.minimum(width, 0.01 * (bounds[:, 1] - bounds[:, 0]))
        chol = np.diag(width * dy)
    yc = np.where(log, np.log(np.where(log & (best > 0), best, 1.0)), best)
    return Coordinates(log=log, centre=np.asarray(yc, dtype=np.float64), chol=chol)


def _into_box(
    p0: FloatArray, best: FloatArray, bounds: FloatArray, rng: Any, walkers: int
) -> FloatArray:
    """Starting points reflected into the prior box and kept off its edges (as
    :func:`_start_ball`); a box that excludes ``best`` is sampled uniformly instead."""
    k = bounds.shape[0]
    lo, hi = bounds[:, 0], bounds[:, 1]
    if not np.all((best > lo) & (best < hi)):
        return np.asarray(lo + (hi - lo) * rng.uniform(0.05, 0.95, (walkers, k)))
    p0 = np.where(p0 < lo, 2.0 * lo - p0, p0)
    p0 = np.where(p0 > hi, 2.0 * hi - p0, p0)
    margin = np.minimum(1e-6 * (hi - lo), 1e-3 * np.minimum(best - lo, hi - best))
    return np.asarray(np.clip(p0, lo + margin, hi - margin))


def _whitened_start(
    coords: Coordinates,
    best: FloatArray,
    bounds: FloatArray,
    walkers: int,
    rng: Any,
    logp: Callable[[FloatArray], FloatArray],
) -> FloatArray | None:
    """The walkers' start [SI]: draws of the Laplace approximation (y = centre + S L z,
    z ~ N(0, 1)), each parameter's spread S capped at 1 % of its prior's width as in
    :func:`_start_ball` (the correlations kept), into the prior box; a draw of zero posterior
    density (outside the ranges the model accepts) is drawn again at half the spread, up to
    30 times.  Walkers that are not linearly independent (emcee refuses them) start from
    :func:`_start_ball`'s diagonal ball instead."""
    from emcee.ensemble import walkers_independent

    k = bounds.shape[0]
    lo, hi = bounds[:, 0], bounds[:, 1]
    sd = np.sqrt(np.sum(coords.chol**2, axis=1))
    theta_c = coords.theta(np.zeros((1, k)))[0]
    cap = 0.01 * (hi - lo) / np.where(coords.log, theta_c, 1.0)
    chol = coords.chol * np.minimum(1.0, cap / np.where(sd > 0, sd, 1.0))[:, None]
    start = Coordinates(log=coords.log, centre=coords.centre, chol=chol)
    p0 = _into_box(start.theta(rng.standard_normal((walkers, k))), best, bounds, rng, walkers)
    scale = 1.0
    for _ in range(30):
        bad = ~np.isfinite(logp(p0))
        if not np.any(bad):
            break
        scale *= 0.5
        redraw = start.theta(scale * rng.standard_normal((int(bad.sum()), k)))
        p0[bad] = _into_box(redraw, best, bounds, rng, int(bad.sum()))
    if not walkers_independent(coords.u(p0)):
        return None
    return p0


def _moves(emcee: Any, sampler: str) -> Any:
    """emcee's moves of a sampler: its default, the stretch move, for both (module doc: the
    differential-evolution moves, measured, mixed worse on kv)."""
    return None


def _tau(chain: FloatArray) -> FloatArray:
    """emcee's integrated autocorrelation time of each parameter of a chain (steps, walkers,
    k)."""
    emcee = _emcee()
    with np.errstate(invalid="ignore", divide="ignore"):  # a walker that has not moved yet
        tau = emcee.autocorr.integrated_time(chain, tol=0, quiet=True)
    return np.asarray(tau, dtype=np.float64)


def sample_posterior(
    curve: Curve,
    model: str = "a11",
    *,
    walkers: int = DEFAULT_WALKERS,
    steps: int | None = None,
    burn: int | None = None,
    max_steps: int = DEFAULT_MAX_STEPS,
    sampler: str = DEFAULT_SAMPLER,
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
    walkers : int
        Ensemble size (even, ≥ 2k).
    steps : int, optional
        Steps per walker of a fixed-length run; default (None) an adaptive run: sample until
        the kept chain is at least :data:`TAU_FACTOR` τ of every parameter long, τ changed by
        less than :data:`TAU_CHANGE` since the last check (every :data:`CHECK_EVERY` steps)
        and every R-hat is below :data:`RHAT_MAX`, or ``max_steps`` are run.
    burn : int, optional
        Steps discarded as burn-in; default :data:`DEFAULT_BURN` for a fixed-length run,
        :data:`AUTO_BURN_TAUS` τ (of the previous check) in an adaptive one.
    max_steps : int
        The longest adaptive run.
    sampler : str
        ``"whitened"`` or ``"native"`` (:data:`SAMPLERS`, module doc).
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
    if sampler not in SAMPLERS:
        raise ParameterError(f"sampler {sampler!r}: one of {', '.join(SAMPLERS)}")
    _emcee()
    fm = fit_model(model)
    fix = dict(fit_options.get("fix") or {})
    fm.check_fixed(fix)
    if fit is None:
        fit = fit_curve(curve, model, **fit_options)
    problem = posterior_problem(fit, fix)
    k = len(problem.free)
    if k == 0:
        raise ParameterError(f"model {model}: every parameter is fixed, nothing to sample")
    if steps is None:
        check_adaptive(walkers, max_steps, burn, k)
    else:
        burn = DEFAULT_BURN if burn is None else burn
        check_run(walkers, steps, burn, k)
    bounds = prior_bounds(problem, priors)
    rng = np.random.default_rng(seed)
    logp = _log_posterior(problem, bounds)
    coords: Coordinates | None = None
    if sampler == "native":
        p0 = _start_ball(fit, problem, bounds, walkers, rng)
    else:
        best = np.array([fit.value(n) for n in problem.free])
        coords = whitened_coordinates(fit, problem, bounds)
        start = _whitened_start(coords, best, bounds, walkers, rng, logp)
        if start is None:
            start = _start_ball(fit, problem, bounds, walkers, rng)
        p0 = start
        if not np.all((best > bounds[:, 0]) & (best < bounds[:, 1])):
            coords = box_coordinates(bounds, np.median(p0, axis=0))
    run = run_ensemble(
        logp,
        p0,
        coords,
        problem.free,
        steps=steps,
        burn=burn,
        max_steps=max_steps,
        sampler=sampler,
        seed=seed,
    )
    return Posterior(
        fit=fit,
        problem=problem,
        chain=run.chain,
        log_prob=run.log_prob,
        prior=bounds,
        acceptance_fraction=run.acceptance_fraction,
        autocorr_time=run.autocorr_time,
        rhat=run.rhat,
        steps=run.steps,
        burn=run.burn,
        seed=int(seed),
        max_steps=int(max_steps) if steps is None else None,
        stopped=run.stopped,
        sampler=sampler,
    )


def box_coordinates(bounds: FloatArray, centre: FloatArray) -> Coordinates:
    """:class:`Coordinates` scaled by the prior box (a quarter of its width, of its log width
    for a positive parameter), centred on ``centre`` [SI]: for a prior that excludes the
    least-squares optimum, whose covariance then says nothing of the posterior."""
    log = np.asarray(bounds[:, 0] > 0.0)
    lo = np.where(log, bounds[:, 0], 1.0)
    width = np.where(log, np.log(bounds[:, 1] / lo), bounds[:, 1] - bounds[:, 0])
    c = np.where(log, np.log(np.where(log, centre, 1.0)), centre)
    return Coordinates(log=log, centre=np.asarray(c, dtype=np.float64), chol=np.diag(width / 4.0))


@dataclass(frozen=True)
class EnsembleRun:
    """What :func:`run_ensemble` returns: the kept chain (walkers, kept, k) and its ln
    density (walkers, kept) in θ, the mean acceptance fraction, τ [steps] and R-hat of each
    parameter, the steps run, the burn-in and why the run stopped (:attr:`Posterior.stopped`)."""

    chain: FloatArray
    log_prob: FloatArray
    acceptance_fraction: float
    autocorr_time: dict[str, float]
    rhat: dict[str, float]
    steps: int
    burn: int
    stopped: str


def run_ensemble(
    logp: Callable[[FloatArray], FloatArray],
    p0: FloatArray,
    coords: Coordinates | None,
    names: Sequence[str],
    *,
    steps: int | None = None,
    burn: int | None = None,
    max_steps: int = DEFAULT_MAX_STEPS,
    sampler: str = DEFAULT_SAMPLER,
    seed: int = 0,
) -> EnsembleRun:
    """Sample the density exp(``logp``) of θ (vectorised: (n, k) → (n,), −∞ outside its
    support) with emcee's ensemble sampler from the walkers ``p0`` (walkers, k) [θ], moving
    in the :class:`Coordinates` ``coords`` (None: in θ itself) with the moves of
    ``sampler``: a fixed-length run of ``steps`` (``burn`` discarded), or with ``steps=None``
    until converged (:func:`_run_adaptive`).  The sampled θ have the density exp(logp)
    whatever the coordinates (the Jacobian is added, :class:`Coordinates`)."""
    emcee = _emcee()
    walkers, k = p0.shape
    if coords is None:
        target = logp
        x0 = p0
    else:
        idx = np.flatnonzero(coords.log)
        lt = np.ascontiguousarray(coords.chol.T)
        centre = coords.centre

        def target(u: FloatArray) -> FloatArray:
            # ln p(θ(u)) + Σ_log y_j: Coordinates.theta and log_jacobian in one pass
            y = np.atleast_2d(u) @ lt + centre
            th = y.copy()
            with np.errstate(over="ignore"):
                th[:, idx] = np.exp(y[:, idx])
            return np.asarray(logp(th) + y[:, idx].sum(axis=1), dtype=np.float64)

        x0 = coords.u(p0)
    ens = emcee.EnsembleSampler(walkers, k, target, vectorize=True, moves=_moves(emcee, sampler))
    ens.random_state = np.random.RandomState(seed).get_state()

    def theta_chain(discard: int) -> FloatArray:
        """The θ chain after ``discard`` steps, (steps, walkers, k)."""
        raw = np.asarray(ens.get_chain(discard=discard))
        if coords is None:
            return raw
        return coords.theta(raw.reshape(-1, k)).reshape(raw.shape)

    if steps is None:
        n_run, burn_used, stopped = _run_adaptive(ens, x0, max_steps, burn, theta_chain, names)
    else:
        ens.run_mcmc(x0, steps, progress=False)
        n_run, burn_used, stopped = int(steps), int(DEFAULT_BURN if burn is None else burn), "steps"
    th = theta_chain(burn_used)
    lp = np.asarray(ens.get_log_prob(discard=burn_used))
    if coords is not None:
        lp = lp - coords.log_jacobian(ens.get_chain(discard=burn_used))
    chain = np.ascontiguousarray(np.swapaxes(th, 0, 1))
    taus = _tau(th)
    rh = _grouped_rhat(chain, names)
    return EnsembleRun(
        chain=chain,
        log_prob=np.ascontiguousarray(lp.T),
        acceptance_fraction=float(np.mean(ens.acceptance_fraction)),
        autocorr_time={n: float(taus[j]) for j, n in enumerate(names)},
        rhat={n: float(rh[n]) for n in names},
        steps=n_run,
        burn=burn_used,
        stopped=stopped,
    )


def _run_adaptive(
    ens: Any,
    x0: FloatArray,
    max_steps: int,
    burn: int | None,
    theta_chain: Callable[[int], FloatArray],
    names: Sequence[str],
) -> tuple[int, int, str]:
    """Run ``ens`` from ``x0`` in blocks of :data:`CHECK_EVERY` steps until converged or
    ``max_steps`` are run: the monitoring of emcee's documentation ("Saving & monitoring
    progress": every few hundred steps τ of the chain so far, stop when the chain is long
    against τ and τ has settled), here on the θ of the kept chain (``theta_chain(discard)``):
    kept steps ≥ :data:`TAU_FACTOR` τ, τ changed by less than :data:`TAU_CHANGE` since the
    last check, and every grouped R-hat below :data:`RHAT_MAX` — the test of
    :attr:`Posterior.converged` plus a settled τ.  The burn-in is ``burn``, else
    :data:`AUTO_BURN_TAUS` × the largest τ of the previous check (half the chain before τ is
    known, and never more).  Returns the steps run, the burn-in and why it stopped
    (``"converged"`` or ``"max_steps"``)."""
    n = 0
    tau_old: FloatArray | None = None
    b = 0
    state: Any = x0
    while n < max_steps:
        block = min(CHECK_EVERY, max_steps - n)
        state = ens.run_mcmc(state, block, progress=False)
        n += block
        if burn is not None:
            b = min(burn, n - 1)
        elif tau_old is not None and np.all(np.isfinite(tau_old)):
            b = min(math.ceil(AUTO_BURN_TAUS * float(np.max(tau_old))), n // 2)
        else:
            b = n // 2
        th = theta_chain(b)
        tau = _tau(th)
        settled = (
            tau_old is not None
            and bool(np.all(np.isfinite(tau)))
            and bool(np.all(np.abs(tau - tau_old) < TAU_CHANGE * tau))
        )
        long_enough = bool(np.all(n - b > TAU_FACTOR * tau))
        tau_old = tau
        if settled and long_enough:
            rh = _grouped_rhat(np.swapaxes(th, 0, 1), names)
            if all(rh[m] < RHAT_MAX for m in names):
                return n, b, "converged"
    return n, b, "max_steps"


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
