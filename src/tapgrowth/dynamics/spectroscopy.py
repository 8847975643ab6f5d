"""Approach-retract spectroscopy: stepwise (settle, then demodulate, state carried from point to
point) and continuous (piezo ramp at v_p, one output row per drive cycle).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth.dynamics import integrator as ig
from tapgrowth.dynamics.integrator import N_OUT, run_segments
from tapgrowth.dynamics.lockin import amplitude_phase
from tapgrowth.dynamics.maxwell import COL_INDENT, N_OUT_MAXWELL, run_maxwell
from tapgrowth.dynamics.params import MAXWELL
from tapgrowth.dynamics.result import CurveResult, RampResult
from tapgrowth.dynamics.system import TappingSystem
from tapgrowth.errors import ParameterError

__all__ = ["approach_retract", "distance_points", "ramp", "run_points"]

Progress = Callable[[int], None]


def distance_points(
    zc_start: float, zc_stop: float, zc_step: float, retrace: bool = True
) -> tuple[NDArray[np.float64], NDArray[np.str_]]:
    """The zc values [m] from ``zc_start`` to ``zc_stop`` (included when on the grid) in steps of
    ``|zc_step|``, then back to ``zc_start`` when ``retrace``; and each point's direction
    (``"approach"`` where zc decreases, ``"retract"`` where it increases).  Equal ends give
    the single point ``zc_start`` (an approach: the tip comes from far away)."""
    for name, v in (("zc_start", zc_start), ("zc_stop", zc_stop), ("zc_step", zc_step)):
        if not np.isfinite(v):
            raise ParameterError(f"{name} = {v!r} m: must be finite")
    if zc_step == 0:
        raise ParameterError(f"zc_step = {zc_step!r} m: must be non-zero")
    step = abs(zc_step)
    n = int(np.floor(abs(zc_stop - zc_start) / step * (1 + 1e-12))) + 1
    if n > 1_000_000:
        raise ParameterError(f"zc_step = {zc_step!r} m is out of range: more than 10^6 points")
    sign = 1.0 if zc_stop > zc_start else -1.0
    fwd = zc_start + sign * step * np.arange(n)
    d_fwd = "retract" if sign > 0 else "approach"
    d_back = "approach" if sign > 0 else "retract"
    if retrace:
        back = fwd[-2::-1]
        zc = np.concatenate([fwd, back])
        direction = np.array([d_fwd] * n + [d_back] * back.size)
    else:
        zc, direction = fwd, np.array([d_fwd] * n)
    return zc, direction


def _run_maxwell_points(
    system: TappingSystem,
    zs: NDArray[np.float64],
    state: NDArray[np.float64] | None,
    progress: Progress | None,
    chunk: int,
    from_rest: bool,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """:func:`run_points` over the generalized-Maxwell surface (its own kernel; the arm
    states are carried with the cantilever's, or reset with it when ``from_rest``)."""
    num = system.numerics
    n_per = int(num.periods_per_point)
    n_avg = num.window
    args = system.maxwell_args()
    st = system.free_state() if state is None else np.array(state, dtype=float)
    arms = np.zeros(args["gc"].size)
    out = np.empty((zs.size, N_OUT_MAXWELL))
    step = 1 if from_rest else chunk
    for i0 in range(0, zs.size, step):
        sl = slice(i0, min(i0 + step, zs.size))
        if from_rest:
            st = system.rest_state()
            arms[:] = 0.0
        run_maxwell(
            st, arms, np.ascontiguousarray(zs[sl]), n_per, n_per - n_avg, n_avg,
            int(num.steps_per_period), out=out[sl], **args,
        )  # fmt: skip
        if progress is not None:
            progress(sl.stop - sl.start)
    return out, st


def run_points(
    system: TappingSystem,
    zc: ArrayLike,
    state: NDArray[np.float64] | None = None,
    progress: Progress | None = None,
    chunk: int = 4,
    from_rest: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Run the stepwise protocol over ``zc`` [m]: raw kernel rows (scaled units) and the final
    scaled state.  ``state`` (scaled, :meth:`TappingSystem.free_state`'s layout) defaults to
    the free oscillation.  ``from_rest``: every point starts from rest over an undeformed
    surface (:meth:`TappingSystem.rest_state`) instead of the state the previous point left."""
    system.check_run("from-rest" if from_rest else "stepwise")
    zc_arr = np.asarray(zc, dtype=float).ravel()
    zs = zc_arr / system.free_amplitude
    if system.surface.kind == MAXWELL:
        return _run_maxwell_points(system, zs, state, progress, chunk, from_rest)
    num = system.numerics
    n_per = int(num.periods_per_point)
    n_avg = num.window
    st = system.free_state() if state is None else np.array(state, dtype=float)
    out = np.empty((zc_arr.size, N_OUT))
    args = system.kernel_args()
    if from_rest:
        chunk = 1
    for i0 in range(0, zs.size, chunk):
        if from_rest:
            st = system.rest_state()
        sl = slice(i0, min(i0 + chunk, zs.size))
        run_segments(
            st,
            np.ascontiguousarray(zs[sl]),
            0.0,
            n_per,
            n_per - n_avg,
            n_avg,
            int(num.steps_per_period),
            out=out[sl],
            **args,
        )
        if progress is not None:
            progress(sl.stop - sl.start)
    return out, st


def _channels(system: TappingSystem, raw: NDArray[np.float64]) -> dict[str, Any]:
    L = system.free_amplitude
    F = system.force_scale
    E = system.energy_scale
    amp, ph = amplitude_phase(raw[:, ig.COL_X], raw[:, ig.COL_Y])
    extra = {}
    if system.surface.kind == MAXWELL:  # below the surface where the contact began
        extra["indentation_onset"] = raw[:, COL_INDENT] * L
    return {
        **extra,
        "zc": raw[:, ig.COL_ZC] * L,
        "amplitude": amp * L,
        "phase_deg": ph,
        "mean_deflection": raw[:, ig.COL_MEAN_X] * L,
        "min_gap": raw[:, ig.COL_MIN_GAP] * L,
        "max_force": raw[:, ig.COL_PEAK_FORCE] * F,
        "dissipated_energy": raw[:, ig.COL_E_TS] * E,
        "virial": raw[:, ig.COL_VIRIAL] * F * L,
        "height": raw[:, ig.COL_MEAN_H] * L,
        "drive_energy": raw[:, ig.COL_E_DRIVE] * E,
        "damping_energy": raw[:, ig.COL_E_DAMP] * E,
        "sample_force": raw[:, ig.COL_MEAN_FS] * F,
        "attractive_force": raw[:, ig.COL_MEAN_FS_ATTR] * F,
        "residence_fraction": raw[:, ig.COL_RESIDENCE].copy(),
        "contact_fraction": raw[:, ig.COL_CONTACT].copy(),
        "peak_repulsive_force": raw[:, ig.COL_PEAK_REPULSIVE_FORCE] * F,
    }


def approach_retract(
    system: TappingSystem,
    zc_start: float,
    zc_stop: float,
    zc_step: float,
    retrace: bool = True,
    progress: Progress | None = None,
    from_rest: bool = False,
) -> CurveResult:
    """Stepwise approach-retract curve.

    Each point holds zc fixed for ``system.numerics.periods_per_point`` drive periods and
    demodulates the last ``numerics.window`` of them.  Two protocols: by default the
    cantilever and surface state is carried from each point to the next (starting from the
    free oscillation), so that in a bistable region approach and retract follow different
    branches; ``from_rest``: every point starts from rest over an undeformed surface and is
    computed independently (the protocol of pycroscopy and of the published
    generalized-Maxwell tables).  ``progress(n)`` is called after every few points with the
    number of points done.
    """
    zc, direction = distance_points(zc_start, zc_stop, zc_step, retrace)
    raw, _ = run_points(system, zc, progress=progress, from_rest=from_rest)
    ch = _channels(system, raw)
    ch["zc"] = zc.copy()  # exact grid values (the kernel's mean is the same up to rounding)
    return CurveResult(**ch, direction=direction, system=system)


def ramp(
    system: TappingSystem,
    zc_start: float,
    velocity: float,
    duration: float,
    state: NDArray[np.float64] | None = None,
) -> RampResult:
    """Continuous piezo ramp: zc(t) = zc_start + v t (v > 0 retracts the sample), one output
    row per drive cycle (boxcar lock-in over that cycle).

    ``state`` (scaled) defaults to the free steady oscillation with a flat surface at t = 0 —
    the paper's start of the retraction (Sec. III.C: the growth starts at t = 0).  Every
    surface: over the generalized-Maxwell one the arms start relaxed (an undeformed
    surface) and ``state`` is in :meth:`TappingSystem.free_state`'s layout for it.
    """
    system.check_run("ramp")
    c = system.cantilever
    w = c.angular_drive
    n_cyc = round(duration / c.period) if np.isfinite(duration) else 0
    if not np.isfinite(duration) or n_cyc < 1:
        raise ParameterError(
            f"duration = {duration!r} s is out of range: at least one period ({c.period:.4g} s)"
        )
    if n_cyc > 50_000_000:
        raise ParameterError(f"duration = {duration!r} s is out of range: more than 5e7 cycles")
    st = system.free_state() if state is None else np.array(state, dtype=float)
    rate = velocity / (w * system.free_amplitude)
    zs = np.array([zc_start / system.free_amplitude])
    n_steps = int(system.numerics.steps_per_period)
    if system.surface.kind == MAXWELL:  # its own kernel; the arms start relaxed
        margs = system.maxwell_args()
        out = np.empty((n_cyc, N_OUT_MAXWELL))
        arms = np.zeros(margs["gc"].size)
        run_maxwell(st, arms, zs, n_cyc, 0, 1, n_steps, out=out, zc_rate=rate, **margs)
    else:
        out = np.empty((n_cyc, N_OUT))
        run_segments(st, zs, rate, n_cyc, 0, 1, n_steps, out=out, **system.kernel_args())
    ch = _channels(system, out)
    time = out[:, ig.COL_U_END] / w
    return RampResult(
        **ch,
        time=time,
        piezo=ch["zc"] - zc_start,
        height_end=out[:, ig.COL_H_END] * system.free_amplitude,
        system=system,
        velocity=float(velocity),
    )
