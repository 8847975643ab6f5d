"""Fits of retract curves to the analytical (Eqs. A11, A9) and nonlinear (kv, map) models.

The recorded amplitude is A = A_f − z (Eq. 2); the fit is to z(t) = A_f − A(t) on the retract
segment from the start t0 of the growth (t = travel / v_p without a time channel) until the
amplitude is back at its level at t0 (z ≤ 0 after the minimum), where the linear models stop
describing the data (they go on below z = 0, the amplitude cannot exceed A_f).

Models (the registry :data:`~tapgrowth.analysis.fit_models.FIT_MODELS`, with each model's
parameters, units, bounds, scales and starting values), notation of
:mod:`tapgrowth.growth.linear`:

* ``a11``: Eq. A11 as printed, z = S_e[1 − e^{−β_e t}] − α(1 + cβ/β_e) v_p t;
  parameters ``p`` = (J0 F_ext/π)√(2d_c) [m^1.5], ``beta`` = 1/τN [1/s], ``alpha`` [1].
* ``a9``: Eq. A9 with z = h − α v_p t, z = S_e[1 − e^{−β_e t}] − (cβ/β_e + α) v_p t; same
  parameters.
* ``kv``, ``map``: the core's nonlinear models (:func:`tapgrowth.growth.simulate`), observed
  as z = h − α v_p t; parameters ``j0_fext`` [m], ``relaxation_time`` [s],
  ``cutoff_distance`` [m], ``alpha`` [1].

Starting values for a11/a9 are exact, not guessed: for each β_e on a log grid the model is
linear in S_e and the slope m, so a least-squares solve gives (S_e, β_e, m) and these invert in
closed form to (p, β, α).  The nonlinear models start from the a9 fit.

lmfit does the minimisation (bounds, standard errors from the covariance scaled by the reduced
χ², correlations).  The residuals are weighted by 1/σ with σ the noise estimated from the data
(:func:`~tapgrowth.io.curves.estimate_noise`), so a reduced χ² near 1 means a fit within
the noise.  Internally the parameters are scaled to order 1; everything reported is SI.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.analysis.fit_models import (
    FIT_MODELS,
    FitContext,
    FitProblem,
    fit_model,
    fit_model_names,
    invert_linear_observables,
)
from tapgrowth.errors import DataError, ParameterError
from tapgrowth.io.curves import Curve, estimate_noise

__all__ = [
    "CONDITION_LIMIT",
    "MODELS",
    "PARAMETERS",
    "RIDGE_FACTOR",
    "FitResult",
    "curvature_check",
    "fit_batch",
    "fit_curve",
    "fit_problem",
    "fit_row",
    "invert_linear_observables",
    "model_z",
    "result_row",
]


class _ParameterUnits(Mapping[str, dict[str, str]]):
    """``{model: {parameter: SI unit}}``, read from the registry at each access."""

    def __getitem__(self, model: str) -> dict[str, str]:
        return fit_model(model).units

    def __iter__(self) -> Iterator[str]:
        return iter(FIT_MODELS)

    def __len__(self) -> int:
        return len(FIT_MODELS)


#: the registered model names when this module was imported (see :func:`fit_model_names`)
MODELS = fit_model_names()
#: parameters of each model: name -> SI unit (a view of the registry)
PARAMETERS: Mapping[str, dict[str, str]] = _ParameterUnits()

FloatArray = NDArray[np.float64]
MIN_FIT_POINTS = 8


@dataclass(frozen=True)
class FitResult:
    """One fitted curve (SI units).

    Attributes
    ----------
    model : str
        ``a11``, ``a9``, ``kv`` or ``map``.
    parameters : dict
        ``{name: {"value": v, "stderr": s, "vary": bool}}`` [SI, see :data:`PARAMETERS`];
        stderr None when fixed or not estimable.
    reduced_chi2 : float
        χ²/ν with residuals weighted by 1/σ (≈ 1 for a fit within the noise).
    n_points : int
        Points fitted.
    free_amplitude : float
        A_f used [m].
    piezo_velocity : float
        v_p used [m/s].
    t0 : float
        Start of the growth on the retract segment [s]; with ``t0="auto"`` it is fitted
        (within ± ONSET_SLACK samples of the onset found by the rate finder).
    t0_stderr : float or None
        Its standard error [s] when fitted.
    noise : float
        σ of the amplitude used as weight [m].
    correlations : dict
        ``{"a,b": correlation}`` between varied parameters.
    time : ndarray
        t − t0 of the fitted points [s] (negative before the onset).
    z : ndarray
        z = A_f − A of the fitted points [m].
    z_fit : ndarray
        The model at the best parameters [m].
    success : bool
        Whether the minimiser converged.
    message : str
        The minimiser's message.
    report : str
        lmfit's fit report (scaled parameters).
    curve : str
        ``file#curve`` of the data.
    calibration : dict
        The calibration of the curve (spring constant, deflection and amplitude
        sensitivities, their sources, the header's warnings:
        :meth:`~tapgrowth.io.curves.CurveMetadata.calibration_record`); not used by the fit,
        recorded with it.
    curvature : dict
        The check of the curvature matrix (:func:`curvature_check`): ``condition_number``
        and ``max_correlation`` [1] of the correlation matrix of the free parameters,
        ``delta_chi2_95`` ``{name: [below, above]}`` [1] (Δχ² at the ends of the quadratic
        95 % interval, 3.84 for an exact quadratic), ``ridge`` (the parameters whose
        standard errors it finds unreliable); empty when not computed.
    warnings : tuple of str
        What the reader of the values must know (a ridge, an ill-conditioned or singular
        curvature matrix), each naming the parameters and pointing to ``--profile``.
    """

    model: str
    parameters: dict[str, dict[str, Any]]
    reduced_chi2: float
    n_points: int
    free_amplitude: float
    piezo_velocity: float
    t0: float
    noise: float
    t0_stderr: float | None = None
    correlations: dict[str, float] = field(default_factory=dict)
    time: FloatArray = field(default_factory=lambda: np.zeros(0))
    z: FloatArray = field(default_factory=lambda: np.zeros(0))
    z_fit: FloatArray = field(default_factory=lambda: np.zeros(0))
    success: bool = True
    message: str = ""
    report: str = ""
    curve: str = ""
    calibration: dict[str, Any] = field(default_factory=dict)
    curvature: dict[str, Any] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    @property
    def residuals(self) -> FloatArray:
        """z − z_fit [m]."""
        return self.z - self.z_fit

    @property
    def amplitude(self) -> FloatArray:
        """The fitted data as amplitudes A = A_f − z [m]."""
        return self.free_amplitude - self.z

    @property
    def amplitude_fit(self) -> FloatArray:
        """The model as amplitudes [m]."""
        return self.free_amplitude - self.z_fit

    def value(self, name: str) -> float:
        """Best value of parameter ``name`` [SI]."""
        return float(self.parameters[name]["value"])

    def stderr(self, name: str) -> float:
        """Standard error of ``name`` [SI] (NaN when fixed or not estimable)."""
        s = self.parameters[name]["stderr"]
        return float("nan") if s is None else float(s)

    def plot(self, ax: Any = None, **kwargs: Any) -> Any:
        """Data and model against t − t0; delegates to
        :func:`tapgrowth.plotting.curves.plot_fit` (returns the Axes)."""
        from tapgrowth.plotting.curves import plot_fit

        return plot_fit(self, ax, **kwargs)

    def to_json_dict(self) -> dict[str, Any]:
        """The ``tapgrowth fit --json`` object (SI; extra keys after the contract's)."""
        return {
            "model": self.model,
            "parameters": {
                k: {"value": v["value"], "stderr": v["stderr"]} for k, v in self.parameters.items()
            },
            "reduced_chi2": self.reduced_chi2,
            "n_points": self.n_points,
            "free_amplitude_m": self.free_amplitude,
            "piezo_velocity_m_per_s": self.piezo_velocity,
            "t0_s": self.t0,
            "t0_stderr_s": self.t0_stderr,
            "noise_m": self.noise,
            "fixed": [k for k, v in self.parameters.items() if not v["vary"]],
            "correlations": self.correlations,
            "success": self.success,
            "message": self.message,
            "calibration": self.calibration,
            "curvature": self.curvature,
            "warnings": list(self.warnings),
        }


# ---------------------------------------------------------------- model functions


def model_z(
    model: str,
    t: FloatArray,
    values: Mapping[str, float],
    free_amplitude: float,
    piezo_velocity: float,
) -> FloatArray:
    """z(t) [m] of the registered ``model`` at parameter ``values`` (SI; its parameter names)."""
    m = fit_model(model)
    return m.z(t, values, FitContext(free_amplitude=free_amplitude, piezo_velocity=piezo_velocity))


# ---------------------------------------------------------------- data preparation


@dataclass(frozen=True)
class _Prepared:
    t: FloatArray
    z: FloatArray
    t0: float
    sigma: float
    free_amplitude: float
    piezo_velocity: float
    shift_free: bool = False
    dt: float = 0.0


#: with ``t0="auto"``, points before the rough onset included, and the onset left free within
#: ± this many samples of it
ONSET_SLACK = 6


def _prepare(
    curve: Curve,
    free_amplitude: float | None,
    piezo_velocity: float | None,
    t0: float | str,
    t_end: float | None,
) -> _Prepared:
    src = f"{curve.metadata.source} curve {curve.label}"
    seg = curve.retract
    if seg.amplitude_unit != "m":
        raise DataError(
            f"{src}: amplitude in {seg.amplitude_unit}, not calibrated; give a "
            "sensitivity (m/V) to convert it"
        )
    af = free_amplitude if free_amplitude is not None else curve.metadata.free_amplitude
    if af is None or not af > 0:
        raise DataError(f"{src}: free amplitude unknown; give it (--free-amplitude)")
    vp = piezo_velocity if piezo_velocity is not None else curve.metadata.piezo_velocity
    if vp is None:
        vp = seg.velocity()
    if vp is None or not vp > 0:
        raise DataError(f"{src}: piezo velocity unknown; give it (--piezo-velocity)")
    t_all = seg.elapsed(vp)
    assert t_all is not None
    a = seg.amplitude
    if isinstance(t0, str):
        if t0 != "auto":
            raise ParameterError(f"t0 = {t0!r}: must be 'auto' or a time in s")
        from tapgrowth.analysis.rates import segment_growth_rate

        g = segment_growth_rate(seg, vp)
        if not g.ok:
            raise DataError(f"{src}: no growth event to fit ({g.reason})")
        t_start = float(g.onset_time) if math.isfinite(g.onset_time) else 0.0
        shift_free = True
    else:
        t_start = float(t0)
        shift_free = False
    dt = float(np.median(np.diff(t_all)))
    i0 = int(np.searchsorted(t_all, t_start - 1e-15))
    if shift_free:
        i0 = max(0, i0 - ONSET_SLACK)
    if i0 >= t_all.size - MIN_FIT_POINTS:
        raise DataError(f"{src}: t0 = {t_start:g} s leaves fewer than {MIN_FIT_POINTS} points")
    t = t_all[i0:] - t_start
    zz = af - a[i0:]
    if t_end is not None:
        keep = t <= t_end
    else:
        # up to the return of the amplitude to its level at t0 (z back at its start)
        from scipy.ndimage import median_filter

        zs = median_filter(zz, size=5, mode="nearest")
        i_max = int(np.argmax(zs))
        pre = t < 0
        level = float(np.median(zs[pre])) if np.count_nonzero(pre) >= 3 else float(zs[0])
        back = np.flatnonzero(zs[i_max:] <= level + estimate_noise(a))
        n = i_max + int(back[0]) + 1 if back.size else zz.size
        keep = np.arange(zz.size) < n
    t, zz = t[keep], zz[keep]
    if t.size < MIN_FIT_POINTS:
        raise DataError(
            f"{src}: only {t.size} points in the fit window, at least "
            f"{MIN_FIT_POINTS} are needed (too few points)"
        )
    sigma = estimate_noise(a)
    if not (math.isfinite(sigma) and sigma > 0):
        sigma = float(np.std(np.diff(zz))) / math.sqrt(2.0) or 1e-12
    return _Prepared(
        t=t,
        z=zz,
        t0=t_start,
        sigma=sigma,
        free_amplitude=float(af),
        piezo_velocity=float(vp),
        shift_free=shift_free,
        dt=dt,
    )


# ---------------------------------------------------------------- the fit


def _context(prep: _Prepared) -> FitContext:
    span = float(prep.t[-1]) if prep.t[-1] > 0 else 1.0
    return FitContext(
        free_amplitude=prep.free_amplitude, piezo_velocity=prep.piezo_velocity, span=span
    )


def _start(
    model: str, prep: _Prepared, ctx: FitContext, fix: Mapping[str, float]
) -> dict[str, float]:
    keep = prep.t >= 0
    return fit_model(model).guess(prep.t[keep], prep.z[keep], ctx, fix)


def fit_problem(
    curve: Curve,
    model: str = "a11",
    *,
    free_amplitude: float | None = None,
    piezo_velocity: float | None = None,
    t0: float | str = "auto",
    fix: Mapping[str, float] | None = None,
    t_end: float | None = None,
) -> FitProblem:
    """The :class:`~tapgrowth.analysis.fit_models.FitProblem` of a curve: the points, σ, the
    context and the fixed parameters a fit of ``model`` uses (options as :func:`fit_curve`;
    with ``t0="auto"`` the onset of the rate finder, not refined).  For samplers and scans."""
    m = fit_model(model)
    fixed = dict(fix or {})
    m.check_fixed(fixed)
    prep = _prepare(curve, free_amplitude, piezo_velocity, t0, t_end)
    return FitProblem(m, prep.t, prep.z, prep.sigma, _context(prep), fixed)


#: Δχ² at the 95 % point of χ² with one degree of freedom (as
#: :data:`tapgrowth.analysis.identifiability.DELTA_CHI2_95`)
_DELTA_CHI2_95 = 3.841458820694124
#: the quadratic interval is trusted when the actual Δχ² at its ends, θ̂ ± 1.96 σ, is within
#: a factor RIDGE_FACTOR² of the 3.84 a quadratic χ² gives there: χ² grows as the square of
#: the distance, so a factor RIDGE_FACTOR² in Δχ² is a factor RIDGE_FACTOR in where Δχ²
#: reaches 3.84 — below 3.84/4 = 0.96 the quadratic 95 % limit still lies inside the actual
#: 68 % region (the error understated more than twice: a flat ridge).  Above 4·3.84 the straight
#: path may have left a curved valley (a banana): the profile itself is then evaluated there;
#: a profile still above 4·3.84 means an error overstated (conservative) — recorded in
#: ``delta_chi2_95``, not warned (the discrete onset shift does it on clean a11 curves)
RIDGE_FACTOR = 2.0
#: the correlation matrix is numerically singular above this condition number: lmfit's
#: leastsq differentiates by forward differences of step √ε (ε the double precision), so the
#: Jacobian's columns carry a relative error of ~√ε ≈ 1.5e-8 and its smallest singular value is
#: noise below √ε of its largest: cond(JᵀJ) = cond(J)² above 1/ε ≈ 4.5e15 is then not
#: resolved.  The threshold keeps a factor 10⁴ of margin for a model evaluated to ~1e-6
#: relative (an ODE, an interpolation) instead of the round-off of an analytic formula:
#: (1e-6 / 1.5e-8)² ≈ 10⁴ below 4.5e15, i.e. 1e11 (rounded to the decade)
CONDITION_LIMIT = 1e11


def _parameter_label(name: str) -> str:
    return "t0" if name == "onset_shift" else name


def curvature_check(
    residual: Any, params: Any, covar: Any, redchi: float, names: list[str]
) -> tuple[dict[str, Any], tuple[str, ...]]:
    """The check of a least-squares fit's curvature matrix: ``(curvature, warnings)``.

    ``residual(params)`` is the fit's weighted residual (r/σ), ``params`` its best lmfit
    Parameters, ``covar`` lmfit's covariance of the varied ``names`` (in the fit's scaled
    coordinates, scaled by the reduced χ² ``redchi``) or None.

    For a χ² that is quadratic in the parameters, the covariance C = (JᵀJ)⁻¹ gives the
    profile path exactly: holding θ_j at θ̂_j + kσ_j, the others that minimise χ² are
    θ̂ + k C e_j/σ_j, where Δχ² = k² (Bates & Watts, *Nonlinear Regression Analysis and Its
    Applications*, Wiley 1988, §6.1; Press et al., *Numerical Recipes*, 3rd ed., §15.6).  The
    check evaluates χ² at the two ends of that path at k = ±1.96 (the quadratic 95 %
    interval, Δχ² = 3.84) and flags parameter j when the actual Δχ² is below 3.84 by more
    than a factor :data:`RIDGE_FACTOR`² (its error understated more than twice: a ridge),
    or an end lies beyond a parameter's bound or where the model is undefined (the interval
    crosses the bound); above 3.84·RIDGE_FACTOR² on the straight path the profile itself is
    evaluated there (the others refitted) and decides.  It also flags a
    correlation matrix whose condition number exceeds :data:`CONDITION_LIMIT`, and a
    covariance that could not be estimated.  Two residual evaluations per free parameter.
    """
    from tapgrowth.errors import TapgrowthError

    if not names:
        return {}, ()
    labels = [_parameter_label(n) for n in names]
    if covar is None or not np.all(np.isfinite(covar)):
        return (
            {
                "condition_number": None,
                "max_correlation": None,
                "delta_chi2_95": {},
                "ridge": labels,
            },
            (
                "the curvature matrix is singular (no standard errors): "
                f"{', '.join(labels)} are not determined separately by this curve; fix one "
                "(--fix) or see --profile",
            ),
        )
    if not (math.isfinite(redchi) and redchi > 0):
        # a fit through every point (χ² = 0): lmfit's covariance, scaled by χ²/ν, is zero
        return {"condition_number": None, "max_correlation": None, "ridge": []}, ()
    cov = np.asarray(covar, dtype=np.float64) / redchi
    sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = cov / np.outer(sd, sd)
    n = len(names)
    if n > 1 and np.all(np.isfinite(corr)):
        ev = np.linalg.eigvalsh(corr)
        cond = float(ev[-1] / ev[0]) if ev[0] > 0 else math.inf
        off = np.abs(corr - np.eye(n))
        i, j = np.unravel_index(int(np.argmax(off)), off.shape)
        max_corr = float(corr[i, j])
        pair = (labels[int(i)], labels[int(j)])
    else:
        cond, max_corr, pair = 1.0, 0.0, ("", "")
    chi2_min = float(np.sum(residual(params) ** 2))
    z95 = math.sqrt(_DELTA_CHI2_95)
    lo_ok, hi_ok = _DELTA_CHI2_95 / RIDGE_FACTOR**2, _DELTA_CHI2_95 * RIDGE_FACTOR**2

    def chi2_at(trial: Any) -> float | None:
        try:
            r = np.asarray(residual(trial), dtype=np.float64)
        except TapgrowthError:  # the model is not defined there (a range of the core)
            return None
        d = float(np.sum(r**2)) - chi2_min
        return d if math.isfinite(d) and float(np.max(np.abs(r))) < 1e6 else None

    delta: dict[str, list[float | None]] = {}
    bounds_crossed: dict[str, list[str]] = {}
    ridge: list[str] = []
    for k, name in enumerate(names):
        ends: list[float | None] = []
        crossed: list[str] = []
        for sign in (-1.0, 1.0):
            step = sign * z95 * cov[:, k] / sd[k] if sd[k] > 0 else np.zeros(n)
            trial = params.copy()
            out_of = [
                labels[m]
                for m, other in enumerate(names)
                if not trial[other].min <= trial[other].value + float(step[m]) <= trial[other].max
            ]
            if out_of:
                crossed += out_of
                ends.append(None)
                continue
            for m, other in enumerate(names):
                trial[other].set(value=trial[other].value + float(step[m]))
            d = chi2_at(trial)
            if d is not None and d > hi_ok:
                # the straight path may have left a curved valley: the profile itself at
                # θ_j = θ̂_j ± 1.96 σ_j (the others refitted from the path's point) decides
                trial[name].set(vary=False)
                import lmfit

                try:
                    refit = lmfit.Minimizer(residual, trial, nan_policy="omit").minimize(
                        method="leastsq"
                    )
                    d = chi2_at(refit.params)
                except TapgrowthError:
                    d = None
            if d is None:
                crossed.append("the model's domain")
            ends.append(d)
        delta[labels[k]] = ends
        if crossed:
            bounds_crossed[labels[k]] = sorted(set(crossed))
        if crossed or any(d is not None and d < lo_ok for d in ends):
            ridge.append(labels[k])
    warnings: list[str] = []
    corr_text = f"largest correlation {pair[0]}–{pair[1]} {max_corr:.6g}, " if n > 1 else ""
    if ridge:
        crossing = [lab for lab in ridge if lab in bounds_crossed]
        limits = sorted({b for lab in crossing for b in bounds_crossed[lab]})
        what = []
        if crossing:
            what.append(
                f"those of {', '.join(crossing)} reach beyond the bound of {', '.join(limits)}"
            )
        what += [
            f"{lab}'s ends are at Δχ² "
            + "/".join("-" if d is None else f"{d:.3g}" for d in delta[lab])
            for lab in ridge
            if lab not in bounds_crossed
        ]
        fix_hint = f" ({' or '.join(pair)})" if n > 1 else ""
        warnings.append(
            f"the standard errors of {', '.join(ridge)} are not reliable, a ridge of χ² "
            f"({corr_text}condition number {cond:.3g}): of the ±1.96σ intervals, where a "
            f"quadratic χ² has Δχ² = {_DELTA_CHI2_95:.2f}, {'; '.join(what)}. Use --profile "
            f"for intervals, or --fix one of the parameters the curve cannot separate{fix_hint}"
        )
    elif cond > CONDITION_LIMIT:
        warnings.append(
            f"the curvature matrix is ill-conditioned ({corr_text}condition number {cond:.3g} "
            "of the correlation matrix): the standard errors may be wrong. Use --profile, or "
            f"--fix one of {' or '.join(pair)}"
        )
    curvature = {
        "condition_number": cond,
        "max_correlation": max_corr,
        "max_correlation_pair": list(pair),
        "delta_chi2_95": delta,
        "bounds_crossed": bounds_crossed,
        "ridge": ridge,
    }
    return curvature, tuple(warnings)


def fit_curve(
    curve: Curve,
    model: str = "a11",
    *,
    free_amplitude: float | None = None,
    piezo_velocity: float | None = None,
    t0: float | str = "auto",
    fix: Mapping[str, float] | None = None,
    t_end: float | None = None,
    start: Mapping[str, float] | None = None,
    check_curvature: bool = True,
) -> FitResult:
    """Fit ``model`` to the retract segment of ``curve`` (calibrated, in m).

    Parameters
    ----------
    curve : Curve
        The data; its retract segment is used.
    model : str
        A registered fit model (:func:`~tapgrowth.analysis.fit_models.fit_model_names`:
        ``a11``, ``a9``, ``kv``, ``map``).
    free_amplitude, piezo_velocity : float, optional
        A_f [m] and v_p [m/s]; default the curve's metadata (v_p also from a time channel).
    t0 : "auto" or float
        Start of the growth [s from the start of the retract]; ``"auto"``: the onset found
        by :func:`~tapgrowth.analysis.rates.growth_rate`.
    fix : mapping, optional
        ``{name: value}`` parameters held fixed [SI].
    t_end : float, optional
        Last time fitted [s after t0]; default: the return of the amplitude (module doc).
    start : mapping, optional
        Starting values [SI] overriding the automatic ones.
    check_curvature : bool
        Check the curvature matrix (:func:`curvature_check`: ``curvature`` and
        ``warnings`` of the result; a few more model evaluations); off for the fits of a
        profile scan.

    Raises
    ------
    DataError
        Uncalibrated amplitude, unknown A_f or v_p, no growth event, too few points.
    ParameterError
        Unknown model or parameter name (a ``ValueError``).
    """
    import lmfit

    fm = fit_model(model)
    fix = dict(fix or {})
    fm.check_fixed(fix)
    names = list(fm.names)
    prep = _prepare(curve, free_amplitude, piezo_velocity, t0, t_end)
    ctx = _context(prep)
    scales = {p.name: p.scale(ctx) for p in fm.parameters}
    init = _start(model, prep, ctx, fix)
    init.update(start or {})
    init.update(fix)
    af, vp = prep.free_amplitude, prep.piezo_velocity

    params = lmfit.Parameters()
    for par in fm.parameters:
        lo, hi = par.scaled_bounds(ctx)
        v0 = par.scaled_start(init[par.name], ctx)
        params.add(par.name, value=v0, min=lo, max=hi, vary=par.name not in fix)

    if prep.shift_free:
        params.add("onset_shift", value=0.0, min=-ONSET_SLACK, max=ONSET_SLACK)

    def times(pars: Any) -> FloatArray:
        if prep.shift_free:
            return np.asarray(
                np.maximum(prep.t - pars["onset_shift"].value * prep.dt, 0.0), dtype=np.float64
            )
        return prep.t

    def residual(pars: Any) -> FloatArray:
        values = {n: pars[n].value * scales[n] for n in names}
        zm = fm.z(times(pars), values, ctx)
        r = (prep.z - zm) / prep.sigma
        return np.where(np.isfinite(r), r, 1e6)

    mini = lmfit.Minimizer(residual, params, nan_policy="omit")
    res = mini.minimize(method="leastsq")
    out: dict[str, dict[str, Any]] = {}
    for n in names:
        p = res.params[n]
        se = (
            p.stderr * scales[n]
            if (p.vary and p.stderr is not None and math.isfinite(p.stderr))
            else None
        )
        out[n] = {
            "value": float(p.value * scales[n]),
            "stderr": se,
            "vary": bool(p.vary),
            "unit": fm.units[n],
        }
    corr: dict[str, float] = {}
    for n in names:
        p = res.params[n]
        if p.vary and p.correl:
            for m, v in p.correl.items():
                if m in names and names.index(m) > names.index(n):
                    corr[f"{n},{m}"] = float(v)
    values = {n: out[n]["value"] for n in names}
    t_model = times(res.params)
    z_fit = fm.z(t_model, values, ctx)
    if fm.growth_model is not None and not np.all(np.isfinite(z_fit)):
        raise DataError(
            f"{curve.metadata.source} curve {curve.label}: the {model} fit ended outside the "
            f"model's parameter ranges ({', '.join(f'{n} = {v:.4g}' for n, v in values.items())})"
            "; give --fix or other starting values"
        )
    t0_fit, t0_se = prep.t0, None
    if prep.shift_free:
        sh = res.params["onset_shift"]
        t0_fit = prep.t0 + sh.value * prep.dt
        t0_se = sh.stderr * prep.dt if sh.stderr is not None else None
    varied = list(res.var_names) if res.var_names else []
    curvature: dict[str, Any] = {}
    warnings: tuple[str, ...] = ()
    if check_curvature:
        curvature, warnings = curvature_check(residual, res.params, res.covar, res.redchi, varied)
    return FitResult(
        model=model,
        parameters=out,
        reduced_chi2=float(res.redchi),
        n_points=int(prep.t.size),
        free_amplitude=af,
        piezo_velocity=vp,
        t0=t0_fit,
        t0_stderr=t0_se,
        noise=prep.sigma,
        correlations=corr,
        time=prep.t + prep.t0 - t0_fit,
        z=prep.z,
        z_fit=z_fit,
        success=bool(res.success),
        message=str(res.message),
        report=lmfit.fit_report(res),
        curve=f"{curve.metadata.source}#{curve.label}",
        calibration=curve.metadata.calibration_record(),
        curvature=curvature,
        warnings=warnings,
    )


def fit_row(curve: Curve, model: str = "a11", **options: Any) -> dict[str, Any]:
    """One batch row: file, curve, A_f, and each parameter with its stderr, or the failure.

    Never raises: bad input (a :class:`~tapgrowth.errors.TapgrowthError`) becomes
    ``status = "failed"`` with its reason; any other exception too, its reason marked as a
    bug with the exception's type (:mod:`tapgrowth.analysis.failures`).
    """
    from tapgrowth.analysis.failures import failure_reason

    base: dict[str, Any] = {"file": curve.metadata.source, "curve": curve.label, "model": model}
    try:
        r = fit_curve(curve, model, **options)
    except Exception as exc:
        return {**base, "status": "failed", "reason": failure_reason(exc, base["file"])}
    return result_row(base, r)


def result_row(base: Mapping[str, Any], r: FitResult) -> dict[str, Any]:
    """The row of a successful fit: ``base`` (file, curve, model), ``status = "ok"``, A_f,
    v_p, t0, the point count, the reduced χ², the minimiser's ``success``, the fit's
    warnings (``fit_warning``, joined by " | "; empty when none) and each parameter's value
    and stderr
    (``NAME``, ``NAME_stderr``) — what :func:`fit_row` returns and a batch's rows extend."""
    row = {
        **base,
        "status": "ok",
        "reason": "",
        "free_amplitude": r.free_amplitude,
        "piezo_velocity": r.piezo_velocity,
        "t0": r.t0,
        "n_points": r.n_points,
        "reduced_chi2": r.reduced_chi2,
        "success": bool(r.success),
        "fit_warning": " | ".join(r.warnings),
    }
    for n, d in r.parameters.items():
        row[n] = d["value"]
        row[f"{n}_stderr"] = d["stderr"]
    return row


def fit_batch(
    curves: Iterable[Curve],
    model: str = "a11",
    per_curve: Mapping[str, Mapping[str, Any]] | None = None,
    **options: Any,
) -> Any:
    """Fit every curve; one row per curve (failures recorded) as a pandas DataFrame.

    ``per_curve`` maps ``curve.label`` to options for that curve only (e.g. its
    ``free_amplitude``).
    """
    import pandas as pd

    rows = []
    for c in curves:
        opts = {**options, **dict((per_curve or {}).get(c.label, {}))}
        rows.append(fit_row(c, model, **opts))
    return pd.DataFrame(rows)
