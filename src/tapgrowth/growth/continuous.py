"""The continuous model: Eq. 10 with the creep function of Eq. 9 is the Kelvin-Voigt equation

    τ_N dh/dt + h = J0 F_ext τ_res(A_f − z)/T,    z = h − v_p t,

integrated with the exact arccos residence time (Eq. 12), no linearization.

Derivation: with J(t) = J0(1 − e^{−t/τ_N}), Eq. 10 h(t) = ∫ J(t − t') dF/dt' dt' gives
τ_N dh/dt + h = J0 F(t) (differentiate under the integral; tests/growth check it against
:func:`tapgrowth.physics.rheology.hereditary_height`).

Numerics.  Classical RK4; a sample is stored at the end of every drive period.

* ``steps_per_cycle = 0`` (default, adaptive): the step is T·2^j, j ∈ [−6, 3], chosen so that
  ρ·dt ≤ 0.1 where ρ = |∂f/∂h| = |1 − dS/dz|/τ_N is estimated for free from the RK stages
  (ρ ≈ 2|k3 − k2|/(dt |k2 − k1|)).  Steps longer than a period (the slow relaxation, ρ ≈ 1/τ_N)
  fill the per-cycle samples they span by cubic Hermite interpolation (error ~(ρ dt)^4/384);
  shorter ones (the avalanche, where dS/dz grows without bound near the collapse) subdivide the
  period.  A step whose a-posteriori ρ·dt exceeds 0.3 is redone with half the step.
* ``steps_per_cycle = n ≥ 1``: fixed step T/n (the reference in the convergence tests).

Both are checked against scipy's Radau at rtol 1e-11 in tests/growth/test_continuous.py.  A
collapse (A ≤ d_c/2, or A ≤ 0 for the exact force) found at a sample is located by linear
interpolation between the last two samples.

A creep spectrum (:func:`run_continuous_spectrum`).  J(t)F_ext = J0F_ext [w_g + Σ w_i
(1 − e^{−t/λ_i})] (Tschoegl's generalized Kelvin-Voigt model): Eq. 10 differentiated element
by element gives λ_i dh_i/dt + h_i = w_i S and h = w_g S + Σ h_i, with S = S(z, h) and
z = h − v_p t.  The glassy part makes h an algebraic unknown: at every evaluation
h = a + b S(h − v_p t, h) is solved (secant iteration, bracketed fallback), a the elements'
part, b the instantaneous weight.  Per step dt, element i is

* *resolved* when dt ≤ 0.1 λ_i: classical RK4 stages as above;
* *stiff* otherwise: updated exactly over the step with the source interpolated linearly
  between its values at the two ends (the exponential trapezoid, ETD2),
  h_i ← h_i e^{−x} + w_i [S_n ((1 − e^{−x})/x − e^{−x}) + S_{n+1} (1 − (1 − e^{−x})/x)],
  x = dt/λ_i, implicit in S_{n+1}: its weight joins b (and at the RK stages, the same update
  over dt/2 and dt).  It is exact for a source linear in time and L-stable: an element with
  λ_i ≪ dt follows w_i (S − λ_i dS/dt) and never limits the step.  Its local error is
  w_i S'' dt² I(x), I(x) the kernel's weight of the parabola left out (``_quadratic_error``,
  ≈ x/12 for small x and 1/(2x) for large x); the step is kept where
  Σ_stiff w_i |S_n − 2S_{n+1/2} + S_{n+1}| 4 I(x_i) ≤ 2e-8 |h| (rejected above three times
  that).

The next step is the largest power of two at which every element is either resolved
(ρ_i dt ≤ 0.1, ρ_i from its own RK stages, 1/λ_i for a stiff one) or stiff, and the stiff
error fits.  Elements with λ_i below 1e-3 of the shortest step (T/64) start at 0+ in
equilibrium with the source, as the glassy part; the adaptive run starts at T/64 (the
start-up transient of the fast elements).  The order is four in the resolved elements and
two in their coupling to stiff ones.  A lone element without glassy part (the Kelvin-Voigt
model) stays resolved up to dt = 2.5 λ (RK4's stability limit is 2.78) and starts at dt = T
as above: every operation is then that of :func:`run_continuous` and the results are the
same to the bit (tests/growth/test_spectrum_continuous.py checks it, and the spectrum
against Radau with the algebraic part solved by brentq).  The sample at t = 0 is the state
before the tip acts (h = 0); the glassy jump at 0+ shows from the first cycle on, as in the
map.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from tapgrowth.growth.source import SP_CUTOFF, SP_FREE_AMPLITUDE, evaluate_source

__all__ = ["run_continuous", "run_continuous_spectrum"]

_RHO_TARGET = 0.1
_RHO_REJECT = 0.3
_J_MIN = -6
_J_MAX = 3


@numba.njit(cache=True, inline="always")
def _rhs(
    h: float,
    t: float,
    tau: float,
    vp: float,
    sp: np.ndarray,
    static_mode: int,
    continuation: int,
) -> float:  # pragma: no cover - compiled
    _, _, src, _ = evaluate_source(h - vp * t, h, sp, static_mode, continuation)
    return (src - h) / tau


@numba.njit(cache=True)
def run_continuous(
    n_cycles: int,
    steps_per_cycle: int,
    period: float,
    relaxation_time: float,
    piezo_velocity: float,
    sp: np.ndarray,
    static_mode: int,
    continuation: int,
    stop_at_recovery: bool,
    saturate: bool,
) -> tuple[
    int,
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    float,
    int,
]:  # pragma: no cover - compiled
    """Integrate for at most ``n_cycles`` periods.

    Returns ``(n, t, h, z, amp, phi, collapse_time, n_steps)``: n + 1 valid samples; the last
    one is the collapse point when collapse_time ≥ 0 and not ``saturate``.
    """
    t = np.zeros(n_cycles + 1)
    h = np.zeros(n_cycles + 1)
    z = np.zeros(n_cycles + 1)
    amp = np.zeros(n_cycles + 1)
    phi = np.zeros(n_cycles + 1)
    a0, p0, _, c0 = evaluate_source(0.0, 0.0, sp, static_mode, continuation)
    amp[0] = a0
    phi[0] = p0
    if c0:
        return 0, t, h, z, amp, phi, 0.0, 0
    free_amplitude = sp[SP_FREE_AMPLITUDE]
    cutoff = sp[SP_CUTOFF]
    tau = relaxation_time
    vp = piezo_velocity
    a_c = 0.0 if static_mode == 1 else 0.5 * cutoff
    tiny = 1e-20 * free_amplitude
    adaptive = steps_per_cycle <= 0
    j = 0
    hh = 0.0
    tt = 0.0
    f0 = _rhs(hh, tt, tau, vp, sp, static_mode, continuation)
    collapse_time = -1.0
    positive = False
    n_steps = 0
    k = 0  # cycles done
    n = n_cycles
    finished = False
    while k < n_cycles and not finished:
        if adaptive:
            if j > 0:
                m = 1 << j
                if m > n_cycles - k:
                    m = n_cycles - k
                dt = m * period
                sub = 1
            else:
                m = 1
                sub = 1 << (-j)
                dt = period / sub
        else:
            m = 1
            sub = steps_per_cycle
            dt = period / sub
        # --- one step of m cycles, or `sub` substeps of one cycle
        h_start = hh
        t_start = tt
        f_start = f0
        rejected = False
        rho_max = 0.0
        for _ in range(sub):
            k1 = f0
            k2 = _rhs(hh + 0.5 * dt * k1, tt + 0.5 * dt, tau, vp, sp, static_mode, continuation)
            k3 = _rhs(hh + 0.5 * dt * k2, tt + 0.5 * dt, tau, vp, sp, static_mode, continuation)
            k4 = _rhs(hh + dt * k3, tt + dt, tau, vp, sp, static_mode, continuation)
            n_steps += 1
            d21 = k2 - k1
            if abs(d21) > 1e-10 * (abs(k1) + abs(k2)) and abs(d21) > 1e-280:
                rho = 2.0 * abs(k3 - k2) / (dt * abs(d21))
            else:
                rho = 1.0 / tau
            if rho > rho_max:
                rho_max = rho
            if adaptive and rho * dt > _RHO_REJECT and j > _J_MIN:
                rejected = True
                break
            hh = hh + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if abs(hh) < tiny:
                hh = 0.0  # a relaxed protuberance: keep out of denormal arithmetic
            tt = tt + dt
            f0 = _rhs(hh, tt, tau, vp, sp, static_mode, continuation)
        if rejected:
            hh = h_start
            tt = t_start
            f0 = f_start
            j -= 1
            continue
        if m == 1:
            tt = t_start + period  # no drift of the cycle grid
        # --- store the m cycle samples
        for i in range(1, m + 1):
            kk = k + i
            if m == 1:
                hk = hh
                tk = tt
            else:
                th = i / m
                h00 = 2 * th**3 - 3 * th**2 + 1
                h10 = th**3 - 2 * th**2 + th
                h01 = -2 * th**3 + 3 * th**2
                h11 = th**3 - th**2
                hk = h00 * h_start + h10 * dt * f_start + h01 * hh + h11 * dt * f0
                tk = t_start + i * period
            zk = hk - vp * tk
            a, p, _, col = evaluate_source(zk, hk, sp, static_mode, continuation)
            t[kk] = tk
            h[kk] = hk
            z[kk] = zk
            amp[kk] = a
            phi[kk] = p
            if col and collapse_time < 0.0:
                a_prev = free_amplitude - z[kk - 1]
                a_now = free_amplitude - zk
                frac = (a_prev - a_c) / (a_prev - a_now) if a_prev != a_now else 1.0
                if frac < 0.0:
                    frac = 0.0
                collapse_time = t[kk - 1] + frac * (tk - t[kk - 1])
                if not saturate:
                    t[kk] = collapse_time
                    h[kk] = h[kk - 1] + frac * (hk - h[kk - 1])
                    z[kk] = h[kk] - vp * collapse_time
                    amp[kk] = a_c
                    phi[kk] = 1.0
                    n = kk
                    finished = True
                    break
            if zk > 0.0:
                positive = True
            elif stop_at_recovery and positive:
                n = kk
                finished = True
                break
        k += m
        if adaptive:
            # next step: largest power of two with rho*dt <= target
            if rho_max <= 0.0:
                j = _J_MAX
            else:
                r = _RHO_TARGET / (rho_max * period)
                jn = math.floor(math.log2(r)) if r > 0 else _J_MIN
                j = min(_J_MAX, max(_J_MIN, jn))
    if not finished:
        n = k
    return n, t, h, z, amp, phi, collapse_time, n_steps


# ---------------------------------------------------------------- a creep spectrum

_X_STIFF = 0.1  # in a spectrum, an element is stiff over a step dt when dt > _X_STIFF λ_i
_X_STIFF_ALONE = 2.5  # a lone element without glassy part: RK4's stability limit (≈ 2.78)
_STIFF_TOL = 2e-8  # the stiff elements' local error per step, relative to h
_SOLVE_RTOL = 1e-12  # the height's fixed point in the steps, relative
_SAMPLE_RTOL = 1e-10  # at the cycle samples (outputs only, the state is not changed)


@numba.njit(cache=True, inline="always")
def _quadratic_error(x: float) -> float:  # pragma: no cover - compiled
    """I(x) = (1/dt²) ∫_0^dt (1/λ) e^{−u/λ} u (dt − u)/2 du, x = dt/λ: the error of the exact
    element update over a step when the source has curvature S'' (its deviation from the
    linear interpolation is −S'' s(dt − s)/2), in units of S'' dt²:
    I = [(1 − e^{−x}(1 + x))/x − (2 − e^{−x}(2 + 2x + x²))/x²]/2, ≈ x/12 for small x and
    1/(2x) for large x (an element much faster than the step follows the source)."""
    ex = math.exp(-x)
    return 0.5 * ((1.0 - ex * (1.0 + x)) / x - (2.0 - ex * (2.0 + 2.0 * x + x * x)) / (x * x))


@numba.njit(cache=True)
def _solve_height(
    a_part: float,
    b: float,
    t: float,
    vp: float,
    sp: np.ndarray,
    static_mode: int,
    continuation: int,
    s_guess: float,
    rtol: float,
) -> tuple[float, float, float, float, bool]:  # pragma: no cover - compiled
    """The total height h of h = a + b S(h − v_p t, h), and ``(amplitude, residence, S,
    collapsed)`` of :func:`evaluate_source` there.

    ``b = 0`` (no glassy part, no stiff element): h = a, one evaluation.  Otherwise a secant
    iteration from the guess a + b·S_guess (the fixed-point step giving the second point),
    to |g| ≤ ``rtol`` |h| (1e-12 in the steps, 1e-10 at the samples: far below the
    integration's error); if it has not converged in 12
    steps (a fold of the instantaneous response, b·dS/dh near 1) a bracketed Illinois
    iteration on [a, hi] (hi found by doubling) takes over.  S ≥ 0, so g(a) = −b S(a) ≤ 0.
    """
    if b == 0.0:
        am, ph, s, col = evaluate_source(a_part - vp * t, a_part, sp, static_mode, continuation)
        return a_part, am, ph, s, col
    x0 = a_part + b * s_guess
    am, ph, s0, col = evaluate_source(x0 - vp * t, x0, sp, static_mode, continuation)
    g0 = x0 - a_part - b * s0
    if abs(g0) <= rtol * abs(x0) + 1e-300:
        return x0, am, ph, s0, col
    x1 = a_part + b * s0
    for _ in range(12):
        am, ph, s1, col = evaluate_source(x1 - vp * t, x1, sp, static_mode, continuation)
        g1 = x1 - a_part - b * s1
        if abs(g1) <= rtol * abs(x1) + 1e-300:
            return x1, am, ph, s1, col
        if g1 == g0:
            break
        x2 = x1 - g1 * (x1 - x0) / (g1 - g0)
        x0, g0 = x1, g1
        x1 = x2
        if not (x1 >= a_part) or not math.isfinite(x1):
            break
    # bracketed fallback
    lo = a_part
    am, ph, slo, col = evaluate_source(lo - vp * t, lo, sp, static_mode, continuation)
    glo = -b * slo
    if glo == 0.0:
        return lo, am, ph, slo, col
    step = -2.0 * glo
    hi = lo + step
    _, _, shi, _ = evaluate_source(hi - vp * t, hi, sp, static_mode, continuation)
    ghi = hi - a_part - b * shi
    while ghi < 0.0:
        lo, glo = hi, ghi
        step *= 2.0
        hi = lo + step
        _, _, shi, _ = evaluate_source(hi - vp * t, hi, sp, static_mode, continuation)
        ghi = hi - a_part - b * shi
    side = 0
    x = hi
    for _ in range(200):
        x = (lo * ghi - hi * glo) / (ghi - glo)
        am, ph, sx, col = evaluate_source(x - vp * t, x, sp, static_mode, continuation)
        gx = x - a_part - b * sx
        if gx == 0.0 or hi - lo <= rtol * abs(x) + 1e-300:
            return x, am, ph, sx, col
        if gx < 0.0:
            lo, glo = x, gx
            if side == -1:
                ghi *= 0.5
            side = -1
        else:
            hi, ghi = x, gx
            if side == 1:
                glo *= 0.5
            side = 1
    am, ph, sx, col = evaluate_source(x - vp * t, x, sp, static_mode, continuation)
    return x, am, ph, sx, col


@numba.njit(cache=True, inline="always")
def _height(
    a_part: float,
    b: float,
    t: float,
    vp: float,
    sp: np.ndarray,
    static_mode: int,
    continuation: int,
    s_guess: float,
    rtol: float,
) -> tuple[float, float, float, float, bool]:  # pragma: no cover - compiled
    """:func:`_solve_height`, with the common case b = 0 (h = a) inlined."""
    if b == 0.0:
        am, ph, s, col = evaluate_source(a_part - vp * t, a_part, sp, static_mode, continuation)
        return a_part, am, ph, s, col
    return _solve_height(a_part, b, t, vp, sp, static_mode, continuation, s_guess, rtol)


@numba.njit(cache=True)
def run_continuous_spectrum(
    n_cycles: int,
    steps_per_cycle: int,
    period: float,
    weights: np.ndarray,
    times: np.ndarray,
    glassy_weight: float,
    piezo_velocity: float,
    sp: np.ndarray,
    static_mode: int,
    continuation: int,
    stop_at_recovery: bool,
    saturate: bool,
) -> tuple[
    int,
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    float,
    int,
    float,
]:  # pragma: no cover - compiled
    """The continuous model for a creep spectrum J(t)F_ext = J0F_ext [w_g + Σ w_i
    (1 − e^{−t/λ_i})] (Σ w + w_g = 1): each retardation element a Kelvin-Voigt element of its
    own (Eq. 10 with that creep function, differentiated as for Eq. 9),

        λ_i dh_i/dt = w_i S(z, h) − h_i,    h = w_g S(z, h) + Σ h_i,    z = h − v_p t,

    the glassy part instantaneous (an algebraic equation for h, solved exactly at every
    evaluation: :func:`_solve_height`).  See the module docstring for the scheme.

    Returns ``(n, t, h, z, amp, phi, collapse_time, n_steps, rate0)``, rate0 = Σ w_i S(0+)/λ_i
    the elements' creep rate at 0+ (the glassy jump excluded).
    """
    m = weights.shape[0]
    t = np.zeros(n_cycles + 1)
    h = np.zeros(n_cycles + 1)
    z = np.zeros(n_cycles + 1)
    amp = np.zeros(n_cycles + 1)
    phi = np.zeros(n_cycles + 1)
    a0, p0, _, c0 = evaluate_source(0.0, 0.0, sp, static_mode, continuation)
    amp[0] = a0
    phi[0] = p0
    if c0:
        return 0, t, h, z, amp, phi, 0.0, 0, 0.0
    free_amplitude = sp[SP_FREE_AMPLITUDE]
    cutoff = sp[SP_CUTOFF]
    vp = piezo_velocity
    w = weights
    lam = times
    wg = glassy_weight
    a_c = 0.0 if static_mode == 1 else 0.5 * cutoff
    tiny = 1e-20 * free_amplitude
    adaptive = steps_per_cycle <= 0
    x_stiff = _X_STIFF_ALONE if (m == 1 and wg == 0.0) else _X_STIFF
    hi = np.zeros(m)  # element heights
    hs = np.zeros(m)  # at the start of the step
    fs = np.zeros(m)  # their slopes there
    f0 = np.zeros(m)  # slopes at the current state
    k1 = np.zeros(m)
    k2 = np.zeros(m)
    k3 = np.zeros(m)
    k4 = np.zeros(m)
    y = np.zeros(m)
    rho_el = np.zeros(m)
    j_el = np.zeros(m, dtype=np.int64)  # the largest step exponent that resolves element i
    q_pow = np.zeros(m)  # e^{-θ x_i} at the cycle samples of a long step
    q_cyc = np.zeros(m)  # e^{-x_i/mc}: one cycle's decay
    stiff = np.zeros(m, dtype=np.bool_)
    e_full = np.zeros(m)  # e^{-x}, x = dt/λ_i
    c_new = np.zeros(m)  # weight of the source at the end of the step (linear interpolation)
    c_old = np.zeros(m)  # weight of the source at its start
    e_half = np.zeros(m)
    c_new_half = np.zeros(m)
    c_old_half = np.zeros(m)
    # the state at 0+: the glassy part answers at once, and so (to O(λ_i/step)) do the
    # elements far faster than the shortest step
    lam_fast = 1e-3 * period * 2.0**_J_MIN
    b0 = wg
    for i in range(m):
        if lam[i] < lam_fast:
            b0 += w[i]
    htot, _, _, s_cur, _ = _height(
        0.0, b0, 0.0, vp, sp, static_mode, continuation, 0.0, _SOLVE_RTOL
    )
    sdot = 0.0  # dS/dt over the last step: the guess of the next step's sources
    rate0 = 0.0
    for i in range(m):
        if lam[i] < lam_fast:
            hi[i] = w[i] * s_cur
        f0[i] = (w[i] * s_cur - hi[i]) / lam[i]
        if lam[i] >= lam_fast:
            rate0 += f0[i]
    # a lone element starts as the kv model; a spectrum with the shortest step (its fast
    # elements' start-up transient)
    j = 0 if x_stiff == _X_STIFF_ALONE else _J_MIN
    tt = 0.0
    collapse_time = -1.0
    positive = False
    n_steps = 0
    k = 0
    n = n_cycles
    finished = False
    while k < n_cycles and not finished:
        if adaptive:
            if j > 0:
                mc = 1 << j
                if mc > n_cycles - k:
                    mc = n_cycles - k
                dt = mc * period
                sub = 1
            else:
                mc = 1
                sub = 1 << (-j)
                dt = period / sub
        else:
            mc = 1
            sub = steps_per_cycle
            dt = period / sub
        # the stiff elements of this step and their exact-update coefficients
        b_end = wg
        b_half = wg
        n_stiff = 0
        err_weight = 0.0  # Σ_stiff w_i 4 I(x_i): the stiff local error per second difference
        for i in range(m):
            x = dt / lam[i]
            stiff[i] = x > x_stiff
            if stiff[i]:
                n_stiff += 1
                err_weight += 4.0 * w[i] * _quadratic_error(x)
                e_full[i] = math.exp(-x)
                e1 = -math.expm1(-x)
                c_new[i] = 1.0 - e1 / x
                c_old[i] = e1 - c_new[i]
                xh = 0.5 * x
                e_half[i] = math.exp(-xh)
                e1h = -math.expm1(-xh)
                c_new_half[i] = 1.0 - e1h / xh
                c_old_half[i] = e1h - c_new_half[i]
                b_end += w[i] * c_new[i]
                b_half += w[i] * c_new_half[i]
            rho_el[i] = 0.0
        h_start_tot = htot
        s_start = s_cur
        sdot_start = sdot
        t_start = tt
        for i in range(m):
            hs[i] = hi[i]
            fs[i] = f0[i]
        rejected = False
        e_stiff = 0.0
        for _ in range(sub):
            s_n = s_cur
            # stage 1: the current state
            for i in range(m):
                k1[i] = f0[i]
            # stage 2
            a_part = 0.0
            for i in range(m):
                if stiff[i]:
                    a_part += hi[i] * e_half[i] + w[i] * s_n * c_old_half[i]
                else:
                    y[i] = hi[i] + 0.5 * dt * k1[i]
                    a_part += y[i]
            _, _, _, s_mid, _ = _height(
                a_part,
                b_half,
                tt + 0.5 * dt,
                vp,
                sp,
                static_mode,
                continuation,
                s_n + 0.5 * dt * sdot,
                _SOLVE_RTOL,
            )
            for i in range(m):
                if not stiff[i]:
                    k2[i] = (w[i] * s_mid - y[i]) / lam[i]
            # stage 3
            a_part = 0.0
            for i in range(m):
                if stiff[i]:
                    a_part += hi[i] * e_half[i] + w[i] * s_n * c_old_half[i]
                else:
                    y[i] = hi[i] + 0.5 * dt * k2[i]
                    a_part += y[i]
            _, _, _, s3, _ = _height(
                a_part, b_half, tt + 0.5 * dt, vp, sp, static_mode, continuation, s_mid, _SOLVE_RTOL
            )
            for i in range(m):
                if not stiff[i]:
                    k3[i] = (w[i] * s3 - y[i]) / lam[i]
            # stage 4
            a_part = 0.0
            for i in range(m):
                if stiff[i]:
                    a_part += hi[i] * e_full[i] + w[i] * s_n * c_old[i]
                else:
                    y[i] = hi[i] + dt * k3[i]
                    a_part += y[i]
            _, _, _, s4, _ = _height(
                a_part,
                b_end,
                tt + dt,
                vp,
                sp,
                static_mode,
                continuation,
                s_n + dt * sdot,
                _SOLVE_RTOL,
            )
            for i in range(m):
                if not stiff[i]:
                    k4[i] = (w[i] * s4 - y[i]) / lam[i]
            n_steps += 1
            reject_now = False
            for i in range(m):
                if stiff[i]:
                    continue
                d21 = k2[i] - k1[i]
                if abs(d21) > 1e-10 * (abs(k1[i]) + abs(k2[i])) and abs(d21) > 1e-280:
                    rho = 2.0 * abs(k3[i] - k2[i]) / (dt * abs(d21))
                else:
                    rho = 1.0 / lam[i]
                if rho > rho_el[i]:
                    rho_el[i] = rho
                if adaptive and rho * dt > _RHO_REJECT and j > _J_MIN:
                    reject_now = True
            if reject_now:
                rejected = True
                break
            # the new state: RK4 for the others, the exact update for the stiff elements with
            # the source interpolated linearly over the step (implicit in its end value)
            a_part = 0.0
            for i in range(m):
                if not stiff[i]:
                    hi[i] = hi[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                    if abs(hi[i]) < tiny:
                        hi[i] = 0.0  # a relaxed protuberance: keep out of denormal arithmetic
                    a_part += hi[i]
                else:
                    a_part += hi[i] * e_full[i] + w[i] * s_n * c_old[i]
            tt = tt + dt
            htot, _, _, s_cur, _ = _height(
                a_part, b_end, tt, vp, sp, static_mode, continuation, s4, _SOLVE_RTOL
            )
            sdot = (s_cur - s_n) / dt
            if n_stiff > 0:
                # the linear interpolation's error: half the second difference of the source
                err = err_weight * abs(s_n - 2.0 * s_mid + s_cur)
                if err > e_stiff:
                    e_stiff = err
                if adaptive and err > 3.0 * _STIFF_TOL * (abs(htot) + tiny) and j > _J_MIN:
                    rejected = True
                    break
                for i in range(m):
                    if stiff[i]:
                        hi[i] = hi[i] * e_full[i] + w[i] * (s_n * c_old[i] + s_cur * c_new[i])
                        if abs(hi[i]) < tiny:
                            hi[i] = 0.0
            for i in range(m):
                f0[i] = (w[i] * s_cur - hi[i]) / lam[i]
        if rejected:
            for i in range(m):
                hi[i] = hs[i]
                f0[i] = fs[i]
            htot = h_start_tot
            s_cur = s_start
            sdot = sdot_start
            tt = t_start
            j -= 1
            continue
        if mc == 1:
            tt = t_start + period  # no drift of the cycle grid
        # --- store the cycle samples
        for ic in range(1, mc + 1):
            kk = k + ic
            if mc == 1:
                hk = htot
                tk = tt
            else:
                th = ic / mc
                h00 = 2 * th**3 - 3 * th**2 + 1
                h10 = th**3 - 2 * th**2 + th
                h01 = -2 * th**3 + 3 * th**2
                h11 = th**3 - th**2
                tk = t_start + ic * period
                a_part = 0.0
                b_th = wg
                for i in range(m):
                    if not stiff[i]:
                        a_part += h00 * hs[i] + h10 * dt * fs[i] + h01 * hi[i] + h11 * dt * f0[i]
                    else:
                        if ic == 1:
                            q_cyc[i] = math.exp(-period / lam[i])
                            q_pow[i] = q_cyc[i]
                        else:
                            q_pow[i] *= q_cyc[i]
                        e1t = 1.0 - q_pow[i]
                        cn = 1.0 - e1t * lam[i] / (ic * period)
                        a_part += hs[i] * q_pow[i] + w[i] * s_start * (e1t - cn)
                        b_th += w[i] * cn
                hk, a, p, _, col = _height(
                    a_part,
                    b_th,
                    tk,
                    vp,
                    sp,
                    static_mode,
                    continuation,
                    s_start + th * (s_cur - s_start),
                    _SAMPLE_RTOL,
                )
            zk = hk - vp * tk
            if mc == 1:
                a, p, _, col = evaluate_source(zk, hk, sp, static_mode, continuation)
            t[kk] = tk
            h[kk] = hk
            z[kk] = zk
            amp[kk] = a
            phi[kk] = p
            if col and collapse_time < 0.0:
                a_prev = free_amplitude - z[kk - 1]
                a_now = free_amplitude - zk
                frac = (a_prev - a_c) / (a_prev - a_now) if a_prev != a_now else 1.0
                if frac < 0.0:
                    frac = 0.0
                collapse_time = t[kk - 1] + frac * (tk - t[kk - 1])
                if not saturate:
                    t[kk] = collapse_time
                    h[kk] = h[kk - 1] + frac * (hk - h[kk - 1])
                    z[kk] = h[kk] - vp * collapse_time
                    amp[kk] = a_c
                    phi[kk] = 1.0
                    n = kk
                    finished = True
                    break
            if zk > 0.0:
                positive = True
            elif stop_at_recovery and positive:
                n = kk
                finished = True
                break
        k += mc
        if adaptive:
            # next step: the largest power of two at which every element is either resolved
            # (ρ_i dt ≤ target) or stiff (dt > X λ_i), and the stiff part's error is small
            j_top = _J_MAX
            if e_stiff > 0.0:
                r = _STIFF_TOL * (abs(htot) + tiny) / e_stiff
                j_s = j + math.floor(0.5 * math.log2(r))
                if j_s < j_top:
                    j_top = j_s
            for i in range(m):
                rho = rho_el[i] if not stiff[i] else 1.0 / lam[i]
                if rho <= 0.0:
                    j_el[i] = _J_MAX
                else:
                    r = _RHO_TARGET / (rho * period)
                    j_el[i] = math.floor(math.log2(r)) if r > 0 else _J_MIN
            jn = _J_MIN
            for jc in range(j_top, _J_MIN - 1, -1):
                dtc = period * 2.0**jc
                ok = True
                for i in range(m):
                    if jc > j_el[i] and dtc <= x_stiff * lam[i]:
                        ok = False  # neither resolved nor stiff at that step
                        break
                if ok:
                    jn = jc
                    break
            j = min(_J_MAX, max(_J_MIN, jn))
    if not finished:
        n = k
    return n, t, h, z, amp, phi, collapse_time, n_steps, rate0
