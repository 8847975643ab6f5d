"""Profile likelihoods and what a curve can determine: a verdict per fit parameter.

The profile of parameter θ_j is χ²_p(θ_j) = min over the other free parameters of χ², at
the onset and on the points of the least-squares fit; with Gaussian errors of known σ,
Δχ²_p = χ²_p − χ²_min is asymptotically χ² with one degree of freedom (Wilks, Ann. Math.
Stat. 9, 60 (1938)), so {Δχ²_p < 3.84} is a 95 % confidence interval (Raue et al.,
Bioinformatics 25, 1923 (2009), who use the profile to tell identifiable from practically
non-identifiable parameters).

Each side of the optimum is scanned outward (steps of 0.5, 1, 2, 3, 5, 8, … standard errors)
until Δχ²_p exceeds :data:`DELTA_CHI2_95` (that side is *bounded*) or the prior/registry bound
is reached (that side is *not bounded by the curve*, its limit *at bound*: the interval is
open there, the limit reported is the last value scanned, just inside the bound).  The scan
also stops at the range the model itself is defined on (:func:`model_domain`: J0·F_ext ≤
10 µm, τN ≤ 10⁶ s for the growth models, the ranges of :class:`~tapgrowth.params.Polymer`),
and where a fit at a profiled value fails because the model is not defined there (an
other parameter pushed out of its range): that side ends at the last value fitted, at bound.
With a posterior, a side also counts as bounded only if the posterior's 95 % interval stays
clear of the prior bound there (by :data:`PRIOR_EDGE` of the prior's width).
The verdict per parameter:

* ``determined``: bounded on both sides,
* ``bounded below`` / ``bounded above``: on one side only (e.g. a lower limit of τN),
* ``not determined``: on neither, from this curve.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from tapgrowth.analysis.fitting import FitResult, fit_curve
from tapgrowth.errors import ParameterError, TapgrowthError
from tapgrowth.io.curves import Curve

__all__ = [
    "DELTA_CHI2_95",
    "PRIOR_EDGE",
    "Profile",
    "identifiability",
    "model_domain",
    "profile_likelihood",
]

#: the 95 % point of χ² with one degree of freedom
DELTA_CHI2_95 = 3.841458820694124
#: a posterior interval within this fraction of the prior's width of its bound touches it
PRIOR_EDGE = 0.02
_STEPS = (0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 13.0, 21.0, 34.0, 55.0, 89.0, 144.0, 233.0, 377.0)


@dataclass(frozen=True)
class Profile:
    """The profile likelihood of one parameter.

    Attributes
    ----------
    name, unit : str
        The parameter and its SI unit.
    values : ndarray
        The profiled values, increasing [unit].
    delta_chi2 : ndarray
        Δχ²_p at each value (0 at the optimum) [1].
    best : float
        The least-squares value [unit].
    bounded_below, bounded_above : bool
        Whether Δχ²_p exceeds :data:`DELTA_CHI2_95` below / above the optimum within the
        bounds.
    lower, upper : float
        The 95 % profile interval's ends [unit] (interpolated; the scanned bound when not
        bounded on that side).
    lower_at_bound, upper_at_bound : bool
        Whether that end is where the scan met a bound (the parameter's, the prior's or the
        model's domain) rather than a crossing of Δχ² = 3.84: the interval is open there
        (``not bounded_below`` / ``not bounded_above``).
    lower_note, upper_note : str
        Which bound ended the scan there ("" at a crossing): ``the bound`` (the parameter's
        or prior's), ``the model's domain (...)`` (the model undefined beyond, with why),
        or ``not reached within the scan`` (the steps ran out: the bound is reported).
    below_fit : float
        The lowest χ²_p − χ²_min met on the scan [1] (0 when none is below the fit's; Δχ²_p
        is reported clipped at 0): negative means the least-squares fit is not at the
        minimum of χ² (it stopped on a ridge), at ``below_fit_at`` [unit].
    """

    name: str
    unit: str
    values: np.ndarray[Any, np.dtype[np.float64]]
    delta_chi2: np.ndarray[Any, np.dtype[np.float64]]
    best: float
    bounded_below: bool
    bounded_above: bool
    lower: float
    upper: float
    lower_at_bound: bool = False
    upper_at_bound: bool = False
    lower_note: str = ""
    upper_note: str = ""
    below_fit: float = 0.0
    below_fit_at: float = math.nan


def model_domain(model: str, name: str) -> tuple[float, float]:
    """The SI values of parameter ``name`` that the function of ``model`` accepts: for a
    model run through the growth models (``growth_model`` set: kv, map, kv-spectrum), the
    range of the core's field of that name (:class:`~tapgrowth.params.Polymer`,
    :class:`~tapgrowth.params.Tip`), whose check raises outside it; (−inf, inf) otherwise."""
    import dataclasses

    from tapgrowth.analysis.fit_models import fit_model
    from tapgrowth.params import Polymer, Tip

    if fit_model(model).growth_model is None:
        return -math.inf, math.inf
    for cls in (Polymer, Tip):
        for f in dataclasses.fields(cls):
            if f.name == name and "range" in f.metadata:
                low, high = f.metadata["range"]
                return (
                    -math.inf if low is None else float(low),
                    math.inf if high is None else float(high),
                )
    return -math.inf, math.inf


def _chi2(fit: FitResult) -> float:
    return float(np.sum((fit.residuals / fit.noise) ** 2))


def _crossing(x0: float, d0: float, x1: float, d1: float) -> float:
    """Where the profile between (x0, Δχ² d0 < 3.84) and (x1, d1 > 3.84) crosses 3.84,
    interpolated linearly in √Δχ², which is linear in x for a quadratic profile
    (√Δχ² = |x − x̂|/σ): exact there for any step, where interpolating Δχ² itself puts the
    limit too close to the optimum when d1 ≫ 3.84 (a first step that lands at Δχ² = 1000
    put it 0.4 % of the step away instead of 6 %)."""
    r0, r1 = math.sqrt(d0), math.sqrt(d1)
    if r1 == r0:
        return x1
    return x0 + (math.sqrt(DELTA_CHI2_95) - r0) * (x1 - x0) / (r1 - r0)


def profile_likelihood(
    curve: Curve,
    fit: FitResult,
    name: str,
    *,
    bounds: tuple[float, float] | None = None,
    fix: Mapping[str, float] | None = None,
) -> Profile:
    """The profile of ``name`` about the least-squares ``fit`` of ``curve`` (module doc).

    ``bounds``: the interval scanned [SI] (default the registry's bounds of the parameter);
    ``fix``: the parameters held fixed in ``fit``.
    """
    from tapgrowth.analysis.fit_models import FitContext, fit_model

    fm = fit_model(fit.model)
    par = fm.parameter(name)
    fix = dict(fix or {})
    if name in fix or not fit.parameters[name]["vary"]:
        raise ParameterError(f"profile of {name!r}: it is held fixed")
    ctx = FitContext(fit.free_amplitude, fit.piezo_velocity, float(max(fit.time[-1], 1e-300)))
    lo, hi = bounds if bounds is not None else par.bounds(ctx)
    d_lo, d_hi = model_domain(fit.model, name)
    lo, hi = max(lo, d_lo), min(hi, d_hi)
    best = fit.value(name)
    se = fit.stderr(name)
    if not (math.isfinite(se) and se > 0):
        se = 0.05 * abs(best) if best != 0 else par.scale(ctx)
    chi_min = _chi2(fit)
    t_end = float(fit.time[-1]) * (1.0 + 1e-9) + 1e-15
    others = {n: fit.value(n) for n in fm.names if n != name}
    opts: dict[str, Any] = {
        "free_amplitude": fit.free_amplitude,
        "piezo_velocity": fit.piezo_velocity,
        "t0": fit.t0,
        "t_end": t_end,
        "check_curvature": False,
    }
    xs, ds = [best], [0.0]
    below = (0.0, math.nan)
    ends: dict[int, tuple[bool, float, str]] = {}
    for sign in (-1, 1):
        start = dict(others)
        prev_x, prev_d = best, 0.0
        bounded, end = False, (lo if sign < 0 else hi)
        note = "not reached within the scan: the bound reported"
        for k in _STEPS:
            x = best + sign * k * se
            at_bound = (x <= lo) if sign < 0 else (x >= hi)
            if at_bound:
                x = lo + 1e-9 * (hi - lo) if sign < 0 else hi - 1e-9 * (hi - lo)
                if not math.isfinite(x):
                    note = "no finite bound"
                    break
                if (x - prev_x) * sign <= 0:  # the last value scanned was already there
                    end, note = prev_x, "the bound"
                    break
            try:
                f = fit_curve(curve, fit.model, fix={**fix, name: x}, start=start, **opts)
            except TapgrowthError as exc:
                # the model is not defined at x with the others refitted (one of them pushed
                # out of its range): the side ends at the last value fitted
                end, note = prev_x, f"the model's domain ({exc})"
                break
            raw = _chi2(f) - chi_min
            if raw < below[0]:
                below = (raw, x)
            d = max(raw, 0.0)
            xs.append(x)
            ds.append(d)
            start = {n: f.value(n) for n in fm.names if n != name}
            if d > DELTA_CHI2_95:
                bounded, end = True, _crossing(prev_x, prev_d, x, d)
                break
            prev_x, prev_d = x, d
            if at_bound:
                end, note = x, "the bound"
                break
        ends[sign] = (bounded, end, "" if bounded else note)
    order = np.argsort(xs)
    return Profile(
        name=name,
        unit=par.unit,
        values=np.asarray(xs, dtype=np.float64)[order],
        delta_chi2=np.asarray(ds, dtype=np.float64)[order],
        best=best,
        bounded_below=ends[-1][0],
        bounded_above=ends[1][0],
        lower=float(ends[-1][1]),
        upper=float(ends[1][1]),
        lower_at_bound=not ends[-1][0],
        upper_at_bound=not ends[1][0],
        lower_note=ends[-1][2],
        upper_note=ends[1][2],
        below_fit=below[0],
        below_fit_at=below[1],
    )


def _verdict(below: bool, above: bool) -> str:
    if below and above:
        return "determined"
    if below:
        return "bounded below"
    if above:
        return "bounded above"
    return "not determined"


def identifiability(
    curve: Curve,
    fit: FitResult,
    posterior: Any = None,
    *,
    fix: Mapping[str, float] | None = None,
) -> dict[str, dict[str, Any]]:
    """``{name: {"verdict", "profile_lower", "profile_upper", "bounded_below",
    "bounded_above", "lower_at_bound", "upper_at_bound", "unit"}}`` of each free parameter
    of ``fit`` (module doc); with a :class:`~tapgrowth.analysis.inference.Posterior`, its
    prior bounds the scan and its 95 % interval must stay off the prior's bounds.
    ``"profile"`` holds the :class:`Profile`."""
    fix = dict(fix or {})
    out: dict[str, dict[str, Any]] = {}
    names = [n for n, v in fit.parameters.items() if v["vary"] and n not in fix]
    for name in names:
        bounds = None
        if posterior is not None:
            j = list(posterior.names).index(name)
            bounds = (float(posterior.prior[j, 0]), float(posterior.prior[j, 1]))
        prof = profile_likelihood(curve, fit, name, bounds=bounds, fix=fix)
        below, above = prof.bounded_below, prof.bounded_above
        if posterior is not None:
            q = posterior.quantiles()[name]
            plo, phi = bounds if bounds is not None else (-math.inf, math.inf)
            edge = PRIOR_EDGE * (phi - plo)
            below = below and q["q025"] - plo > edge
            above = above and phi - q["q975"] > edge
        out[name] = {
            "verdict": _verdict(below, above),
            "bounded_below": below,
            "bounded_above": above,
            "profile_lower": prof.lower,
            "profile_upper": prof.upper,
            "lower_at_bound": prof.lower_at_bound,
            "upper_at_bound": prof.upper_at_bound,
            "lower_note": prof.lower_note,
            "upper_note": prof.upper_note,
            "chi2_below_fit": prof.below_fit,
            "unit": prof.unit,
            "profile": prof,
        }
    return out
