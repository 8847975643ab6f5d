"""Synthetic "experiments": model trajectories sampled like an instrument, with noise.

Used to validate the rate finder and the fits against known truth, by the Figs. 10-11
reproduction, and in the docs.  Deterministic for a given ``seed``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from tapgrowth.analysis.curves import Curve, CurveMetadata, Segment

__all__ = ["curve_from_function", "curve_from_result"]


def _curve(
    t: NDArray[np.float64],
    amplitude: NDArray[np.float64],
    free_amplitude: float,
    piezo_velocity: float,
    noise: float,
    seed: int,
    start_piezo: float,
    label: str,
    lead: int,
    source: str,
) -> Curve:
    rng = np.random.default_rng(seed)
    if lead > 0:
        dt = t[1] - t[0]
        t = np.concatenate([t[0] - dt * np.arange(lead, 0, -1), t])
        amplitude = np.concatenate([np.full(lead, amplitude[0]), amplitude])
    t = t - t[0]
    amp = amplitude + noise * rng.standard_normal(t.size)
    piezo = start_piezo - piezo_velocity * t  # retract: the sample moves away from the tip
    seg = Segment(kind="retract", piezo=piezo, amplitude=amp, amplitude_unit="m", time=t)
    md = CurveMetadata(
        source=source,
        format="synthetic",
        free_amplitude=free_amplitude,
        piezo_velocity=piezo_velocity,
        calibration=("synthetic, in m",),
    )
    return Curve(index=0, segments=(seg,), metadata=md, label=label)


def curve_from_result(
    result: object,
    *,
    n_points: int = 512,
    duration: float | None = None,
    noise: float = 0.0,
    seed: int = 0,
    lead: int = 0,
    label: str = "synthetic",
) -> Curve:
    """Sample a :class:`~tapgrowth.growth.GrowthResult` like an instrument.

    Parameters
    ----------
    result : GrowthResult
        A growth trajectory (its ``time`` and ``amplitude``, A_f and v_p of its parameters).
    n_points : int
        Samples of the retract segment from t = 0 (the start of the growth).
    duration : float, optional
        Time span sampled [s]; default the trajectory's.  Past its end the amplitude is A_f.
    noise : float
        Standard deviation of white Gaussian noise added to the amplitude [m].
    seed : int
        Seed of the noise.
    lead : int
        Points at the starting amplitude prepended before the growth starts (onset at
        travel = lead × v_p × Δt).
    """
    time = np.asarray(result.time)  # type: ignore[attr-defined]
    amp = np.asarray(result.amplitude)  # type: ignore[attr-defined]
    exp = result.parameters.experiment  # type: ignore[attr-defined]
    span = float(duration if duration is not None else time[-1])
    t = np.linspace(0.0, span, n_points)
    a = np.interp(t, time, amp, right=exp.free_amplitude)
    return _curve(
        t,
        a,
        exp.free_amplitude,
        exp.piezo_velocity,
        noise,
        seed,
        0.0,
        label,
        lead,
        f"synthetic:{getattr(result, 'model', '?')}",
    )


def curve_from_function(
    z_of_t: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    free_amplitude: float,
    piezo_velocity: float,
    duration: float,
    *,
    n_points: int = 512,
    noise: float = 0.0,
    seed: int = 0,
    lead: int = 0,
    clip: bool = True,
    label: str = "synthetic",
) -> Curve:
    """A retract curve A = A_f − z(t) from a function z(t) [m] of t [s] (e.g. Eq. A11).

    ``clip``: A = A_f where z < 0 (the amplitude cannot exceed the free one).
    """
    t = np.linspace(0.0, duration, n_points)
    z = np.asarray(z_of_t(t), dtype=np.float64)
    if clip:
        z = np.maximum(z, 0.0)
    return _curve(
        t,
        free_amplitude - z,
        free_amplitude,
        piezo_velocity,
        noise,
        seed,
        0.0,
        label,
        lead,
        "synthetic:function",
    )
