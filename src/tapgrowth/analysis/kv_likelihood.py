"""χ² of the nonlinear fit models (``kv``: the continuous Kelvin-Voigt model; ``map``: the
cycle map of Eqs. 12-14, elapsed reading; and both for a creep spectrum of fixed shape, the
models of :func:`tapgrowth.analysis.fit_models.spectrum_fit_model` such as ``kv-spectrum``)
for many parameter sets in one compiled call: the log-likelihood a posterior sampler
evaluates for every walker of every step.

The model is the one the registry's function evaluates
(:func:`tapgrowth.analysis.fit_models` ``kv`` / ``map``): for each parameter set
(J0·F_ext, τN, d_c, α) the core's compiled integrator —
:func:`tapgrowth.growth.continuous.run_continuous` (adaptive RK4 of τN dh/dt + h =
J0·F_ext τ_res(A_f − z)/T, z = h − v_p t, exact residence of Eq. 12) or
:func:`tapgrowth.growth.cyclemap.run_map` — with the defaults of
:func:`tapgrowth.growth.simulate` used there (rectangular static force, physical
continuation, ``on_collapse="saturate"``, no Derjaguin factor, contact stiffness), for
``duration = max(t_last, 2T)`` with T the default drive period.  For a creep shape
(:class:`tapgrowth.params.SpectrumPolymer`) the integrator is
:func:`~tapgrowth.growth.continuous.run_continuous_spectrum` or
:func:`~tapgrowth.growth.cyclemap.run_map_spectrum`, with the shape's weights w_i = J_i/J_e
and w_g = J_g/J_e and its times shifted to the set's τN, λ_i = t_i τN/t̄ (t̄ the shape's
mean retardation time; λ = τN for one element), as
:meth:`~tapgrowth.params.SpectrumPolymer.creep_elements` computes them.  Then h interpolated
linearly at the data times (``np.interp``) and z_model = h − α v_p t,
r = (z − z_model)/σ, a non-finite residual counted as 1e6 σ, as in
:meth:`~tapgrowth.analysis.fit_models.FitProblem.residual`.  What the compiled loop saves
is, per parameter set, the Python of :func:`~tapgrowth.growth.simulate` (a validated
:class:`~tapgrowth.params.GrowthParameters`, the result's summary and arrays): about a
third of the cost of a set on the Sec. IV curve.

A parameter set outside the ranges :class:`~tapgrowth.params.GrowthParameters` accepts
(where :func:`~tapgrowth.growth.simulate` would refuse it) has χ² = +∞: a sampler rejects it.
A test checks the χ² against :meth:`~tapgrowth.analysis.fit_models.FitProblem.chi2` (the
registry's own path through :func:`~tapgrowth.growth.simulate`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth._jit import numba
from tapgrowth.errors import ParameterError
from tapgrowth.growth.continuous import run_continuous, run_continuous_spectrum
from tapgrowth.growth.cyclemap import READINGS, run_map, run_map_spectrum
from tapgrowth.growth.source import SP_CUTOFF, SP_GAIN, pack_source
from tapgrowth.materials import CreepSpectrum

__all__ = [
    "NONLINEAR_MODELS",
    "PARAMETERS",
    "CreepSets",
    "nonlinear_chi2",
    "shape_sets",
    "valid_ranges",
]

FloatArray = NDArray[np.float64]

#: model name -> kernel flag of the compiled loop
NONLINEAR_MODELS = {"kv": 0, "map": 1}
#: the columns of a full parameter set, the registry's order
PARAMETERS = ("j0_fext", "relaxation_time", "cutoff_distance", "alpha")


@numba.njit(cache=True)
def _chi2(
    theta: FloatArray,
    bounds: tuple[FloatArray, FloatArray, NDArray[np.bool_]],
    data: tuple[FloatArray, FloatArray, float],
    sp0: FloatArray,
    n_cycles: int,
    period: float,
    vp: float,
    model: int,
    reading: int,
    creep: tuple[FloatArray, FloatArray, FloatArray, NDArray[np.int64]],
) -> FloatArray:  # pragma: no cover - compiled
    """χ² of every row of ``theta``; ``creep`` = (w_i, λ_i [s], w_g, element count) of each
    set, arrays (n, m), (n, m), (n,), (n,); m = 0 for Eq. 9's single Kelvin-Voigt element
    (see the module's docstring)."""
    lo, hi, lo_inclusive = bounds
    t, z, sigma = data
    weights, times, glassy, counts = creep
    spectrum = weights.shape[1] > 0
    n = theta.shape[0]
    out = np.empty(n)
    sp = sp0.copy()
    for i in range(n):
        ok = True
        for k in range(3):
            v = theta[i, k]
            if (
                not math.isfinite(v)
                or v > hi[k]
                or v < lo[k]
                or (v == lo[k] and not lo_inclusive[k])
            ):
                ok = False
        if not ok or not math.isfinite(theta[i, 3]):
            out[i] = math.inf
            continue
        j0, tau, dc, alpha = theta[i, 0], theta[i, 1], theta[i, 2], theta[i, 3]
        sp[SP_GAIN] = j0
        sp[SP_CUTOFF] = dc
        if spectrum:
            m_i = counts[i]
            w = np.ascontiguousarray(weights[i, :m_i])
            lam = np.ascontiguousarray(times[i, :m_i])
        if model == 0:
            if spectrum:
                m, tk, hk, _, _, _, _, _, _ = run_continuous_spectrum(
                    n_cycles, 0, period, w, lam, glassy[i], vp, sp, 0, 0, False, True
                )
            else:
                m, tk, hk, _, _, _, _, _ = run_continuous(
                    n_cycles, 0, period, tau, vp, sp, 0, 0, False, True
                )
            hm = np.interp(t, tk[: m + 1], hk[: m + 1])
        else:
            if spectrum:
                m, hk, _, _, _, _ = run_map_spectrum(
                    n_cycles, period, w, lam, glassy[i], vp, sp, 0, 0, reading, False, True
                )
            else:
                m, hk, _, _, _, _ = run_map(
                    n_cycles, period, tau, vp, sp, 0, 0, reading, False, True
                )
            hm = np.interp(t, np.arange(m + 1) * period, hk[: m + 1])
        slope = alpha * vp
        acc = 0.0
        for j in range(t.size):
            r = (z[j] - (hm[j] - slope * t[j])) / sigma
            if not math.isfinite(r):
                r = 1e6
            acc += r * r
        out[i] = acc
    return out


def valid_ranges() -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """(low, high, low inclusive) of J0·F_ext [m], τN [s] and d_c [m]: the ranges of
    :class:`~tapgrowth.params.Polymer` and :class:`~tapgrowth.params.Tip` (high inclusive)."""
    from tapgrowth.params import Polymer, Tip, flat_fields

    table = flat_fields(Polymer, Tip)
    lo, hi, inc = [], [], []
    for name in PARAMETERS[:3]:
        md = table[name][1].metadata
        a, b = md["range"]
        lo.append(-math.inf if a is None else float(a))
        hi.append(math.inf if b is None else float(b))
        inc.append(bool(md.get("low_inclusive")))
    return np.array(lo), np.array(hi), np.array(inc, dtype=np.bool_)


class _Setup:
    """What the compiled loop needs besides the parameter sets (built once per problem)."""

    def __init__(self, t: FloatArray, free_amplitude: float, piezo_velocity: float) -> None:
        from tapgrowth.growth import MAX_CYCLES
        from tapgrowth.params import GrowthParameters

        base = GrowthParameters().replace(
            free_amplitude=free_amplitude, piezo_velocity=piezo_velocity
        )
        period = base.cantilever.period
        duration = max(float(np.max(t)) if t.size else 0.0, 2.0 * period)
        n = math.ceil(duration / period - 1e-9)
        if n > MAX_CYCLES:
            raise ParameterError(f"duration = {duration!r} s is {n} cycles, more than {MAX_CYCLES}")
        tip = base.tip
        self.period = period
        self.n_cycles = n
        self.sp0 = pack_source(
            free_amplitude,
            tip.cutoff_distance,
            tip.contact_distance,
            tip.hamaker_constant * tip.tip_radius,
            base.polymer.j0_fext,
        )
        self.ranges = valid_ranges()


#: the creep elements of parameter sets, as :func:`_chi2` takes them: weights w_i and
#: retardation times λ_i [s] (n, m), glassy weights w_g (n,) and element counts (n,)
CreepSets = tuple[FloatArray, FloatArray, FloatArray, NDArray[np.int64]]


def nonlinear_chi2(
    model: str,
    theta: FloatArray,
    t: FloatArray,
    z: FloatArray,
    sigma: float,
    free_amplitude: float,
    piezo_velocity: float,
    setup: Any = None,
    spectrum: CreepSpectrum | None = None,
    elements: CreepSets | None = None,
) -> FloatArray:
    """χ² of ``model`` (``kv`` or ``map``) for parameter sets ``theta`` of shape (n, 4)
    (J0·F_ext [m], τN [s], d_c [m], α [1]: :data:`PARAMETERS`) on the points (t [s], z [m],
    σ [m]): shape (n,); +∞ for a set outside :func:`valid_ranges`.  The polymer: Eq. 9 by
    default; ``spectrum``, a creep shape (:class:`tapgrowth.materials.CreepSpectrum`, as a
    model of :func:`~tapgrowth.analysis.fit_models.spectrum_fit_model` takes it) shifted to
    each set's τN (:func:`shape_sets`); or ``elements``, each set's own creep elements
    (:data:`CreepSets`: what an element model's ``FitModel.creep_sets`` gives; τN is then
    only checked against its range).  ``setup``: the object :func:`make_setup` returns for
    these points (built here when None)."""
    if model not in NONLINEAR_MODELS:
        raise ParameterError(f"model = {model!r}: must be one of {', '.join(NONLINEAR_MODELS)}")
    if spectrum is not None and elements is not None:
        raise ParameterError("nonlinear_chi2: give spectrum or elements, not both")
    tt = np.ascontiguousarray(t, dtype=np.float64)
    s = setup if setup is not None else make_setup(tt, free_amplitude, piezo_velocity)
    th = np.ascontiguousarray(np.atleast_2d(theta), dtype=np.float64)
    if th.shape[-1] != len(PARAMETERS):
        raise ParameterError(f"theta: shape {th.shape}, expected (n, 4) for {PARAMETERS}")
    w, lam, wg, counts = elements if elements is not None else shape_sets(spectrum, th[:, 1])
    n = th.shape[0]
    if np.shape(w) != np.shape(lam) or len(w) != n or np.shape(wg) != (n,) or len(counts) != n:
        raise ParameterError(
            f"elements: shapes {np.shape(w)}, {np.shape(lam)}, {np.shape(wg)}, "
            f"{np.shape(counts)} for {n} parameter sets"
        )
    creep = (
        np.ascontiguousarray(w, dtype=np.float64).reshape(n, -1),
        np.ascontiguousarray(lam, dtype=np.float64).reshape(n, -1),
        np.ascontiguousarray(wg, dtype=np.float64),
        np.ascontiguousarray(counts, dtype=np.int64),
    )
    return np.asarray(
        _chi2(
            th,
            s.ranges,
            (tt, np.ascontiguousarray(z, dtype=np.float64), float(sigma)),
            s.sp0,
            s.n_cycles,
            s.period,
            float(piezo_velocity),
            NONLINEAR_MODELS[model],
            READINGS["elapsed"],
            creep,
        )
    )


def shape_sets(shape: CreepSpectrum | None, tau: FloatArray) -> CreepSets:
    """The creep elements of a fixed shape shifted to each mean retardation time τN [s] of
    ``tau``, as :meth:`~tapgrowth.params.SpectrumPolymer.creep_elements` computes them: the
    weights w_i = J_i/J_e and w_g = J_g/J_e, the times λ_i = t_i (τN/t̄), t̄ the shape's mean
    retardation time (λ = τN for one element); no element for None (Eq. 9)."""
    from tapgrowth.params import SpectrumPolymer

    tau = np.asarray(tau, dtype=np.float64).reshape(-1)
    n = tau.size
    if shape is None:
        return np.empty((n, 0)), np.empty((n, 0)), np.zeros(n), np.zeros(n, dtype=np.int64)
    weights, _, glassy = SpectrumPolymer(spectrum=shape).creep_elements()
    m = len(weights)
    w = np.repeat(np.array(weights, dtype=np.float64)[None, :], n, axis=0)
    if m == 1:  # the mean retardation time is the element's own
        lam = tau[:, None].copy()
    else:
        shift = tau / shape.mean_retardation_time
        lam = np.array(shape.times, dtype=np.float64)[None, :] * shift[:, None]
    return w, lam, np.full(n, float(glassy)), np.full(n, m, dtype=np.int64)


def make_setup(t: FloatArray, free_amplitude: float, piezo_velocity: float) -> Any:
    """The fixed part of :func:`nonlinear_chi2` for points at times ``t`` [s]: the default
    parameters' packed source at A_f, the drive period and the number of cycles."""
    return _Setup(np.asarray(t, dtype=np.float64), float(free_amplitude), float(piezo_velocity))
