"""Growth rates from retract curves, as in Fig. 4 of the paper.

"The growth rates are given by the fitted straight line at the beginning of the abrupt
decrease of the oscillating amplitude" (Fig. 4); "slopes can be extracted and multiplied by
the piezoactuator velocity to give the rates at which the amplitude varies" (Sec. II.B).

Procedure (:func:`growth_rate`), on the retract segment in acquisition order, with x the
piezo travel since the start of the retraction and A the amplitude:

1. Noise σ of A: robust, from the median absolute second difference
   (:func:`~tapgrowth.io.curves.estimate_noise`), floored at the quantisation step/√12;
   where 10 points or more precede the onset, the larger of that and the noise found there.
2. Structure on a running median of 5 points: the global minimum of A (``i_min``) and the
   highest level before it (``A_ref``, at ``i_peak``; not the first two points, where
   the running median repeats the first sample, unless they stand 3 σ above the rest).
   The drop is ``A_ref − A_min``.
3. **No growth event** when the drop is below ``min_drop_sigma`` σ (8) or below
   ``min_drop_fraction`` (1 %) of ``A_ref``, or when the amplitude before the drop is not above
   the noise (the tip already at zero amplitude).
4. Rough onset ``i0``: the last point before the amplitude first falls more than
   max(3σ, min(5 % of the drop, 10σ)) below ``A_ref``.
5. Window: from ``i0``, the longest stretch (at least ``min_points`` = 4 points, ending before
   half of the drop) with no significant curvature: the quadratic term of a parabola fitted
   there stays within 3 standard errors (from σ) of zero (the window ends where it has left
   that band for 3 window lengths in a row).  The onset is then refined to where
   the fitted line meets the level before the drop, and the window refitted from there.
6. Slope s = dA/dx of the least-squares line, its standard error from σ (or from the
   residuals, whichever is larger), and the rate −s·v_p [m/s]: positive for a decreasing
   amplitude, the quantity plotted in Fig. 4.  v_p is the argument, else the curve's
   metadata, else |Δpiezo|/Δt from a time channel.  Without any, the rate is NaN and the
   slope alone is reported.

The growth rate of the protuberance follows from Eqs. 2 and 14 (A = A_f − h + v_p t):
dh/dt = rate + v_p, reported as ``height_rate`` (no α correction).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth._jit import numba
from tapgrowth.errors import DataError
from tapgrowth.io.curves import Curve, Segment, estimate_noise

__all__ = [
    "STATUS_FAILED",
    "STATUS_NO_EVENT",
    "STATUS_OK",
    "GrowthRate",
    "growth_rate",
    "rate_row",
    "segment_growth_rate",
]

STATUS_OK = "ok"
STATUS_NO_EVENT = "no growth event"
STATUS_FAILED = "failed"

NAN = float("nan")


@dataclass(frozen=True)
class GrowthRate:
    """The Fig. 4 growth rate of one retract segment.

    Attributes
    ----------
    status : str
        ``"ok"`` or ``"no growth event"``.
    reason : str
        Why there is no event (empty when ok).
    amplitude_unit : str
        ``"m"`` (calibrated) or ``"V"``; the unit of the amplitudes and of the rate's numerator.
    slope : float
        dA/dx at the start of the abrupt decrease [amplitude unit per m]; negative.
    slope_stderr : float
        Its standard error [amplitude unit per m].
    rate : float
        −slope × v_p [amplitude unit per s] (m/s once calibrated); NaN without v_p.
    rate_stderr : float
        Its standard error (from the slope's; v_p taken as exact) [amplitude unit per s].
    height_rate : float
        dh/dt = rate + v_p [m/s] (Eqs. 2, 14); NaN unless calibrated and v_p known.
    initial_rate : float
        −dA/dt at the onset from a parabola over the same window [amplitude unit per s]: the
        straight line averages a curved start (a concave one, as the models give, is
        underestimated); this removes the first-order curvature bias at the price of noise.
    initial_rate_stderr : float
        Its standard error.
    piezo_velocity : float
        v_p used [m/s] (NaN if unknown).
    onset_index : int
        Index of the onset in the retract segment (−1 without an event).
    onset_travel : float
        Piezo travel from the start of the retraction to the onset [m].
    onset_time : float
        Time of the onset from the start of the retraction [s] (NaN without time and v_p).
    window_start : float
        Piezo travel at the first point of the fitted line [m].
    window_end : float
        Piezo travel at its last point [m].
    n_window : int
        Points in the fitted line.
    amplitude_before : float
        Amplitude level before the drop, A_ref [amplitude unit].
    min_amplitude : float
        Minimum of the (5-point median) amplitude [amplitude unit].
    drop : float
        A_ref − minimum [amplitude unit].
    noise : float
        Estimated noise σ of the amplitude [amplitude unit].
    note : str
        A warning on the result (e.g. a decrease resolved by too few points).
    """

    status: str
    reason: str
    amplitude_unit: str
    slope: float = NAN
    slope_stderr: float = NAN
    rate: float = NAN
    rate_stderr: float = NAN
    height_rate: float = NAN
    initial_rate: float = NAN
    initial_rate_stderr: float = NAN
    piezo_velocity: float = NAN
    onset_index: int = -1
    onset_travel: float = NAN
    onset_time: float = NAN
    window_start: float = NAN
    window_end: float = NAN
    n_window: int = 0
    amplitude_before: float = NAN
    min_amplitude: float = NAN
    drop: float = NAN
    noise: float = NAN
    note: str = ""

    @property
    def ok(self) -> bool:
        """Whether a growth event was found."""
        return self.status == STATUS_OK

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON-ready with :func:`tapgrowth.cli.common.jsonable`)."""
        return asdict(self)


def _running_median(y: NDArray[np.float64], w: int = 5) -> NDArray[np.float64]:
    from scipy.ndimage import median_filter

    return np.asarray(median_filter(y, size=w, mode="nearest"), dtype=np.float64)


def _noise(y: NDArray[np.float64]) -> float:
    sigma = estimate_noise(y)
    d = np.abs(np.diff(y))
    d = d[d > 0]
    q = float(d.min()) if d.size else 0.0
    floor = q / math.sqrt(12.0)
    if not math.isfinite(sigma):
        sigma = 0.0
    return max(sigma, floor, 1e-300)


def _line(
    x: NDArray[np.float64], y: NDArray[np.float64], sigma: float
) -> tuple[float, float, float, float]:
    """(slope, intercept, slope stderr, reduced χ² with σ) of the least-squares line."""
    n = x.size
    xm = x.mean()
    sxx = float(np.sum((x - xm) ** 2))
    slope = float(np.sum((x - xm) * (y - y.mean())) / sxx)
    icpt = float(y.mean() - slope * xm)
    res = y - (icpt + slope * x)
    dof = max(n - 2, 1)
    s_res = math.sqrt(float(np.sum(res**2)) / dof)
    stderr = max(sigma, s_res) / math.sqrt(sxx)
    return slope, icpt, stderr, float(np.sum(res**2)) / sigma**2 / dof


def _quadratic_initial_slope(
    x: NDArray[np.float64], y: NDArray[np.float64], sigma: float
) -> tuple[float, float]:
    """dA/dx at the first point of a parabola fitted to (x, y), and its standard error."""
    if x.size < 5:
        return NAN, NAN
    u = x - x[0]
    scale = float(u[-1])
    V = np.vander(u / scale, 3)
    coef, *_ = np.linalg.lstsq(V, y, rcond=None)
    res = y - V @ coef
    s = max(sigma, math.sqrt(float(np.sum(res**2)) / max(x.size - 3, 1)))
    cov = np.linalg.inv(V.T @ V) * s**2
    return float(coef[1] / scale), float(math.sqrt(cov[1, 1]) / scale)


@numba.njit(cache=True)
def _window_end(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    i0: int,
    i_stop: int,
    sigma: float,
    min_points: int,
) -> int:
    """Last index of the longest window from i0 (≤ i_stop) with no significant curvature.

    For each window end e, the parabola A = c₂u² + c₁u + c₀ is fitted by least squares on
    u = (x − x[i0]) / (x[e] − x[i0]).  Its quadratic coefficient and variance follow from
    the component q of u² orthogonal to span{1, u} (Gram–Schmidt; Björck, *Numerical
    Methods for Least Squares Problems*, 1996, Sec. 2.4): c₂ = ⟨y, q⟩/⟨q, q⟩ and
    Var c₂ = σ²/⟨q, q⟩ (the [0, 0] entry of σ²(VᵀV)⁻¹ for the Vandermonde matrix V).  A
    window is curved when |c₂| > 3 √Var c₂; the search stops after 3 curved windows in a
    row (one noisy point must not end it).  O(n) per window end, compiled whole.
    """
    e_best = i0 + min_points - 1
    strikes = 0
    for e in range(i0 + min_points, i_stop + 1):
        m = e - i0 + 1
        length = x[e] - x[i0]
        curved = True  # a window of zero length has no curvature to test: not accepted
        if length > 0.0:
            # means of u, u², y over the window
            su = 0.0
            su2 = 0.0
            for j in range(i0, e + 1):
                u = (x[j] - x[i0]) / length
                su += u
                su2 += u * u
            mu = su / m
            mu2 = su2 / m
            # p1 = u − ū; the u² coefficient on p1 (centred u²: ⟨u², p1⟩ = ⟨u² − mean, p1⟩)
            s11 = 0.0
            s21 = 0.0
            for j in range(i0, e + 1):
                u = (x[j] - x[i0]) / length
                p1 = u - mu
                s11 += p1 * p1
                s21 += (u * u - mu2) * p1
            b = s21 / s11 if s11 > 0.0 else 0.0
            qq = 0.0
            qy = 0.0
            for j in range(i0, e + 1):
                u = (x[j] - x[i0]) / length
                q = (u * u - mu2) - b * (u - mu)
                qq += q * q
                qy += q * y[j]
            if qq > 0.0:
                c2 = qy / qq
                curved = abs(c2) > 3.0 * math.sqrt(sigma * sigma / qq)
        if curved:
            strikes += 1
            if strikes >= 3:
                break
            continue
        strikes = 0
        e_best = e
    return e_best


def _window(
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    i0: int,
    i_stop: int,
    sigma: float,
    min_points: int,
) -> tuple[tuple[float, float, float, float], int]:
    """Longest window from i0 (≤ i_stop) with no significant curvature (:func:`_window_end`);
    its line fit (:func:`_line`)."""
    n = y.size
    i_stop = min(max(i_stop, i0 + min_points - 1), n - 1)
    e_best = int(
        _window_end(
            np.ascontiguousarray(x, dtype=np.float64),
            np.ascontiguousarray(y, dtype=np.float64),
            i0,
            i_stop,
            sigma,
            min_points,
        )
    )
    return _line(x[i0 : e_best + 1], y[i0 : e_best + 1], sigma), e_best


def segment_growth_rate(
    segment: Segment,
    piezo_velocity: float | None = None,
    *,
    min_drop_sigma: float = 8.0,
    min_drop_fraction: float = 0.01,
    min_points: int = 4,
    max_drop_fraction: float = 0.5,
) -> GrowthRate:
    """Fig. 4 growth rate of one retract segment (procedure in the module docstring)."""
    if not segment.is_sweep:
        raise DataError(
            f"a {segment.kind} segment is not a sweep (its x axis is time): growth rates "
            "use approach/retract segments only"
        )
    unit = segment.amplitude_unit
    x = segment.travel()
    y = segment.amplitude
    if y.size < max(min_points + 2, 8):
        raise DataError(f"{segment.kind} segment has {y.size} points: too few points")
    v = piezo_velocity if piezo_velocity is not None else segment.velocity()
    v = float(v) if v is not None and v > 0 else NAN
    sigma = _noise(y)
    ys = _running_median(y)
    i_min = int(np.argmin(ys))
    i_peak = int(np.argmax(ys[: i_min + 1]))
    if i_peak < 2 and i_min > 6:
        # the running median is hardly a median at the edge (mode "nearest" repeats y[0]):
        # a noise spike there must not set the reference level (a false onset follows)
        i_alt = 2 + int(np.argmax(ys[2 : i_min + 1]))
        if ys[i_peak] - ys[i_alt] < 3.0 * sigma:
            i_peak = i_alt
    a_ref = float(ys[i_peak])
    a_min = float(ys[i_min])
    drop = a_ref - a_min
    common: dict[str, Any] = dict(
        amplitude_unit=unit,
        piezo_velocity=v,
        amplitude_before=a_ref,
        min_amplitude=a_min,
        drop=drop,
        noise=sigma,
    )
    scale = float(np.max(np.abs(ys)))
    if a_ref <= max(3.0 * sigma, 0.05 * scale):
        return GrowthRate(
            STATUS_NO_EVENT,
            (
                f"the amplitude does not decrease after the retraction starts: it starts at its "
                f"lowest level ({a_ref:.3g} {unit}, {100 * a_ref / scale:.2g} % of its maximum "
                f"{scale:.3g} {unit}) and only rises"
            ),
            **common,
        )
    if drop < min_drop_sigma * sigma or drop < min_drop_fraction * abs(a_ref):
        return GrowthRate(
            STATUS_NO_EVENT,
            (
                f"largest decrease {drop:.3g} {unit} is below {min_drop_sigma:g} x noise "
                f"({sigma:.2g} {unit}) or {100 * min_drop_fraction:g} % of the amplitude"
            ),
            **common,
        )
    thresh = a_ref - max(3.0 * sigma, min(0.05 * drop, 10.0 * sigma))
    below = np.flatnonzero(ys[i_peak : i_min + 1] < thresh)
    i1 = i_peak + int(below[0]) if below.size else i_min
    i0 = max(i1 - 1, i_peak)
    if i0 >= 10:  # the noise where the line is fitted: the level before the drop, if long
        sigma = max(sigma, _noise(y[: i0 + 1]))
        common["noise"] = sigma
    # window end: at most until half the drop
    half = np.flatnonzero(ys[i0 : i_min + 1] <= a_ref - max_drop_fraction * drop)
    i_stop = i0 + int(half[0]) if half.size else i_min
    best, e_best = _window(x, y, i0, i_stop, sigma, min_points)
    onset_x = float(x[i0])
    if i0 > 0:
        # refine the onset: where the line meets the level before the drop
        j = np.arange(max(0, i0 - 30), i0)
        j = j[ys[j] >= thresh]
        if j.size:
            level = float(np.mean(y[j]))
            x0 = (level - best[1]) / best[0] if best[0] != 0 else onset_x
            if x[j[0]] <= x0 <= x[i0]:
                onset_x = float(x0)
                k = int(np.searchsorted(x, x0, side="left"))
                if k < i0:
                    i0 = k
                    half = np.flatnonzero(ys[i0 : i_min + 1] <= a_ref - max_drop_fraction * drop)
                    i_stop = i0 + int(half[0]) if half.size else i_min
                    best, e_best = _window(x, y, i0, i_stop, sigma, min_points)
    assert best is not None
    slope, _icpt, stderr, _chi = best
    n_win = e_best - i0 + 1
    q_slope, q_se = _quadratic_initial_slope(x[i0 : e_best + 1], y[i0 : e_best + 1], sigma)
    note = (
        ""
        if n_win > min_points
        else (
            f"the decrease is resolved by only {n_win} points: the slope is an average over "
            f"{(x[e_best] - x[i0]) * 1e9:.3g} nm of travel, not the initial slope"
        )
    )
    rate = -slope * v
    rate_se = stderr * v
    t = segment.elapsed(v if math.isfinite(v) else None)
    height_rate = rate + v if unit == "m" else NAN
    return GrowthRate(
        STATUS_OK,
        "",
        slope=slope,
        slope_stderr=stderr,
        rate=rate,
        rate_stderr=rate_se,
        height_rate=height_rate,
        initial_rate=-q_slope * v,
        initial_rate_stderr=q_se * v,
        onset_index=i0,
        onset_travel=onset_x,
        note=note,
        onset_time=float(t[i0]) if t is not None else NAN,
        window_start=float(x[i0]),
        window_end=float(x[e_best]),
        n_window=n_win,
        **common,
    )


def growth_rate(curve: Curve, piezo_velocity: float | None = None, **options: Any) -> GrowthRate:
    """Fig. 4 growth rate of a curve's retract segment.

    ``piezo_velocity`` [m/s] overrides the curve's metadata (and the time channel).
    """
    v = piezo_velocity if piezo_velocity is not None else curve.metadata.piezo_velocity
    return segment_growth_rate(curve.retract, v, **options)


def rate_row(curve: Curve, piezo_velocity: float | None = None, **options: Any) -> dict[str, Any]:
    """One result row for a batch: file, curve, and the rate or the recorded failure.

    Never raises: bad input (a :class:`~tapgrowth.errors.TapgrowthError`) becomes
    ``status = "failed"`` with its reason (the batch goes on); any other exception too, its
    reason marked as a bug with the exception's type (:mod:`tapgrowth.analysis.failures`).
    """
    from tapgrowth.analysis.failures import failure_reason

    base = {"file": curve.metadata.source, "curve": curve.label}
    try:
        r = growth_rate(curve, piezo_velocity, **options)
    except Exception as exc:
        return {**base, "status": STATUS_FAILED, "reason": failure_reason(exc, base["file"])}
    return {**base, **r.to_dict()}
