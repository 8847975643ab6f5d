"""The cycle-by-cycle map of Eqs. 12-14, in three readings of Eq. 13.

At cycle k = 1, 2, ... (Eqs. 12-14):

    z_{k−1} = h_{k−1} − (k−1) v_p T                           (Eq. 14 at k−1)
    τ_res^k/T = (1/π) arccos(1 − d_c/(A_f − z_{k−1}))          (Eq. 12)
    S_k = J0 F_ext τ_res^k/T                                   (static part of Eq. 7)
    h_k = h_{k−1} + dh_k,   z_k = h_k − k v_p T                (Eq. 14)

with dh_k by ``reading``:

* ``literal``: Eq. 13 as printed, dh_k = (T/τ_N) S_k exp(−τ_res^k/τ_N).  Since τ_res ≪ τ_N the
  exponential is ≈ 1 and h grows by ≈ S_k T/τ_N every cycle without bound.
* ``elapsed``: the exponent read as exp(−kT/τ_N): dh_k = T dh/dt of Eq. 11 at t = kT, with
  the source updated every cycle.  Σ_k dh_k → S for a constant source, as Eq. 11 requires.
* ``kelvin-voigt``: the exact solution over one cycle of τ_N dh/dt + h = S_k with S_k held
  constant: dh_k = (S_k − h_{k−1})(1 − exp(−T/τ_N)).

The line under Eq. 12 prints z_{k−1} = h_{k−1} − k v_p T, which contradicts Eq. 14 and its own
'equivalently z_{k−1} = z_{k−2} + dh_{k−1} − v_p T'; the map uses Eq. 14 (the difference is one
v_p T = 1.4 pm per cycle at 400 nm/s).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from tapgrowth._jit import numba
from tapgrowth.growth.source import SP_FREE_AMPLITUDE, evaluate_source
from tapgrowth.physics.rheology import creep_compliance_scalar

__all__ = ["READINGS", "run_map", "run_map_spectrum"]

READINGS = {"literal": 0, "elapsed": 1, "kelvin-voigt": 2}


@numba.njit(cache=True, inline="always")
def _start(
    n_cycles: int, sp: np.ndarray, static_mode: int, continuation: int
) -> tuple[
    tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
    float,
    float,
    bool,
]:  # pragma: no cover - compiled
    """The sample arrays (h, z, amp, phi) of a map run with sample 0 stored (h = z = 0, the
    source at the start), and ``(residence, source, collapsed)`` there."""
    h = np.empty(n_cycles + 1)
    z = np.empty(n_cycles + 1)
    amp = np.empty(n_cycles + 1)
    phi = np.empty(n_cycles + 1)
    a0, p0, src, c0 = evaluate_source(0.0, 0.0, sp, static_mode, continuation)
    h[0] = 0.0
    z[0] = 0.0
    amp[0] = a0
    phi[0] = p0
    return (h, z, amp, phi), p0, src, c0


@numba.njit(cache=True, inline="always")
def _stops(
    k: int,
    zk: float,
    collapsed: bool,
    collapse_cycle: int,
    positive: bool,
    stop_at_recovery: bool,
    saturate: bool,
) -> tuple[int, bool, bool]:  # pragma: no cover - compiled
    """After sample k of a map run (sample top z_k, ``collapsed`` there): whether the run stops,
    at the first collapse unless ``saturate``, or once the sample top, having been above its
    start, is back at or below it if ``stop_at_recovery``.  Returns
    ``(collapse_cycle, positive, stop)`` (the first collapsed cycle or −1, whether z has been
    above 0).

    The stop logic of :func:`run_map` and :func:`run_map_spectrum`; the six lines that store a
    sample stay in each loop: with the sample arrays passed to an inlined helper the map ran
    8-30 % slower (medians of 1 s map runs, the Kelvin-Voigt reading the most)."""
    if collapsed and collapse_cycle < 0:
        collapse_cycle = k
        if not saturate:
            return collapse_cycle, positive, True
    if zk > 0.0:
        positive = True
    elif stop_at_recovery and positive:
        return collapse_cycle, positive, True
    return collapse_cycle, positive, False


@numba.njit(cache=True)
def run_map(
    n_cycles: int,
    period: float,
    relaxation_time: float,
    piezo_velocity: float,
    sp: np.ndarray,
    static_mode: int,
    continuation: int,
    reading: int,
    stop_at_recovery: bool,
    saturate: bool,
) -> tuple[
    int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], int
]:  # pragma: no cover - compiled
    """Iterate the map for at most ``n_cycles`` cycles; the whole loop is compiled.

    Returns ``(n, h, z, amp, phi, collapse_cycle)``: the arrays hold n + 1 valid samples
    (index k = state after cycle k), collapse_cycle = −1 if no collapse.
    """
    samples, ph, src, c0 = _start(n_cycles, sp, static_mode, continuation)
    h, z, amp, phi = samples
    ratio = period / relaxation_time
    decay = creep_compliance_scalar(period, 1.0, relaxation_time)  # 1 − exp(−T/τN), Eq. 9
    step = piezo_velocity * period
    tiny = 1e-20 * sp[SP_FREE_AMPLITUDE]
    collapse_cycle = -1
    if c0:
        return 0, h, z, amp, phi, 0
    positive = False
    n = n_cycles
    hk = 0.0
    for k in range(1, n_cycles + 1):
        # src, ph: the source and residence of cycle k, from z_{k-1} (Eq. 12)
        if reading == 0:
            hk += ratio * src * math.exp(-ph * ratio)
        elif reading == 1:
            hk += ratio * src * math.exp(-k * ratio)
        else:
            hk += (src - hk) * decay
        if abs(hk) < tiny:
            hk = 0.0  # keep out of denormal arithmetic
        zk = hk - k * step
        h[k] = hk
        z[k] = zk
        a, ph, src, col = evaluate_source(zk, hk, sp, static_mode, continuation)
        amp[k] = a
        phi[k] = ph
        collapse_cycle, positive, stop = _stops(
            k, zk, col, collapse_cycle, positive, stop_at_recovery, saturate
        )
        if stop:
            n = k
            break
    return n, h, z, amp, phi, collapse_cycle


@numba.njit(cache=True)
def run_map_spectrum(
    n_cycles: int,
    period: float,
    weights: np.ndarray,
    times: np.ndarray,
    glassy_weight: float,
    piezo_velocity: float,
    sp: np.ndarray,
    static_mode: int,
    continuation: int,
    reading: int,
    stop_at_recovery: bool,
    saturate: bool,
) -> tuple[
    int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], int
]:  # pragma: no cover - compiled
    """The map for a creep spectrum J(t) = J_e [w_g + Σ w_i (1 − exp(−t/λ_i))] (Σ w = 1):
    each retardation element is a Kelvin-Voigt element of its own, driven by w_i S_k, and the
    glassy part follows the source at once, h_k = w_g S_k + Σ h_i,k.

    Per element, by ``reading`` (as :func:`run_map` with τ_N → λ_i, S_k → w_i S_k):
    ``literal`` dh_i = (T/λ_i) w_i S_k exp(−τ_res/λ_i); ``elapsed`` dh_i = (T/λ_i) w_i S_k
    exp(−kT/λ_i); ``kelvin-voigt`` the exact cycle, h_i ← h_i + (w_i S_k − h_i)(1 − e^{−T/λ_i}).
    With one element (w = 1, w_g = 0) every operation is that of :func:`run_map`: the results
    are the same to the bit (a test checks it).
    """
    m = weights.shape[0]
    hi = np.zeros(m)
    ratio = np.empty(m)
    decay = np.empty(m)
    for i in range(m):
        ratio[i] = period / times[i]
        decay[i] = creep_compliance_scalar(period, 1.0, times[i])  # Eq. 9's shape
    # the glassy jump at t = 0+ is carried by cycle 1 (the map samples after each cycle)
    samples, ph, src, c0 = _start(n_cycles, sp, static_mode, continuation)
    h, z, amp, phi = samples
    step = piezo_velocity * period
    tiny = 1e-20 * sp[SP_FREE_AMPLITUDE]
    collapse_cycle = -1
    if c0:
        return 0, h, z, amp, phi, 0
    positive = False
    n = n_cycles
    for k in range(1, n_cycles + 1):
        hk = glassy_weight * src
        for i in range(m):
            s_i = weights[i] * src
            if reading == 0:
                hi[i] += ratio[i] * s_i * math.exp(-ph * ratio[i])
            elif reading == 1:
                hi[i] += ratio[i] * s_i * math.exp(-k * ratio[i])
            else:
                hi[i] += (s_i - hi[i]) * decay[i]
            if abs(hi[i]) < tiny:
                hi[i] = 0.0  # keep out of denormal arithmetic
            hk += hi[i]
        if abs(hk) < tiny:
            hk = 0.0
        zk = hk - k * step
        h[k] = hk
        z[k] = zk
        a, ph, src, col = evaluate_source(zk, hk, sp, static_mode, continuation)
        amp[k] = a
        phi[k] = ph
        collapse_cycle, positive, stop = _stops(
            k, zk, col, collapse_cycle, positive, stop_at_recovery, saturate
        )
        if stop:
            n = k
            break
    return n, h, z, amp, phi, collapse_cycle
