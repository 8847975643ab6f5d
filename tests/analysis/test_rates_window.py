"""The compiled window search of the growth-rate finder against a direct least-squares
evaluation: numpy's ``lstsq`` on the Vandermonde matrix and ``inv(VᵀV)`` for the variance,
window by window (the textbook form, O(n) Python work per window end)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tapgrowth.analysis.rates import _window, _window_end


def _reference_end(
    x: np.ndarray, y: np.ndarray, i0: int, i_stop: int, sigma: float, min_points: int
) -> tuple[int, list[float]]:
    """The window end by lstsq, and the curvature statistics |c₂|/(3 sd) of each window."""
    e_best = i0 + min_points - 1
    strikes = 0
    stats = []
    for e in range(i0 + min_points, i_stop + 1):
        u = x[i0 : e + 1] - x[i0]
        u = u / u[-1]
        v = np.vander(u, 3)
        coef, *_ = np.linalg.lstsq(v, y[i0 : e + 1], rcond=None)
        cov = np.linalg.inv(v.T @ v) * sigma**2
        stat = abs(coef[0]) / (3.0 * math.sqrt(cov[0, 0]))
        stats.append(stat)
        if stat > 1.0:
            strikes += 1
            if strikes >= 3:
                break
            continue
        strikes = 0
        e_best = e
    return e_best, stats


@settings(deadline=None, max_examples=60)
@given(
    n=st.integers(12, 160),
    curvature=st.floats(0.0, 50.0),
    noise=st.floats(1e-3, 0.2),
    seed=st.integers(0, 2**31 - 1),
    i0_frac=st.floats(0.0, 0.5),
    jitter=st.booleans(),
)
def test_window_end_equals_lstsq(
    n: int, curvature: float, noise: float, seed: int, i0_frac: float, jitter: bool
) -> None:
    rng = np.random.default_rng(seed)
    x = np.linspace(0.0, 2e-6, n)
    if jitter:  # an uneven but increasing travel
        x = np.cumsum(rng.uniform(0.2, 1.8, n)) * 1e-8
    t = (x - x[0]) / (x[-1] - x[0])
    y = 1.0 - 0.8 * t - curvature * noise * t**2 + noise * rng.standard_normal(n)
    i0 = int(i0_frac * (n - 8))
    i_stop = n - 1
    sigma = noise
    ref, stats = _reference_end(x, y, i0, i_stop, sigma, 4)
    # a window whose statistic sits on the threshold (1e-9 relative) may go either way
    if any(abs(s - 1.0) < 1e-9 for s in stats):
        return
    assert _window_end(x, y, i0, i_stop, sigma, 4) == ref
    (slope, _icpt, _se, _chi), e = _window(x, y, i0, i_stop, sigma, 4)
    assert e == ref
    expect = np.polyfit(x[i0 : ref + 1], y[i0 : ref + 1], 1)[0]
    assert math.isclose(slope, expect, rel_tol=1e-9)


def test_window_end_detects_a_kink() -> None:
    """A straight line that bends at a known index: the window ends near it."""
    n = 200
    x = np.linspace(0.0, 1e-6, n)
    line = 1.0 - 0.5 * x / 1e-6
    y = np.where(np.arange(n) < 100, line, line[100] - 3.0 * (x - x[100]) / 1e-6)
    y = y + 1e-4 * np.random.default_rng(1).standard_normal(n)
    e = _window_end(x, y, 0, n - 1, 1e-4, 4)
    assert 95 <= e <= 105
