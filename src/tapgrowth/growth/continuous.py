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
h = a + b S(h − v_p t, h) is solved (see the end of this note), a the elements' part, b the
instantaneous weight.  Per step dt, element i is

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
as above; when no step can make it stiff (8T ≤ 2λ) it is run by :func:`run_continuous`
itself, so that the results are the same to the bit (tests/growth/test_spectrum_continuous.py
checks it, and the spectrum against Radau with the algebraic part solved by brentq).  The
sample at t = 0 is the state before the tip acts (h = 0); the glassy jump at 0+ shows from
the first cycle on, as in the map.

The height equation, h = a + b S, costs one evaluation of the source when its guess
x0 = a + b S_guess is already a root (|g| ≤ 1e-12 |h| in the steps, 1e-10 at the samples,
which only report): that first evaluation is inlined, the rest (:func:`_solve_height`) is a
chord step with the slope σ = ∂S/∂h carried from the previous solves, then secant steps
(and a bracketed fallback at a fold, b σ near 1).  The guesses: stage 2 and stage 4 from
the offsets S_stage − S_n of the two steps before, extrapolated linearly over the steps
(exact for offsets that change linearly from step to step; scaled by the step ratio when
the step changed); stage 3 and the end of the step linearised from the root at the same
time and the same b (S_prev + σ Δa/(1 − b σ)); the samples inside a long step from the
quadratic through the two samples before and the step's end.  When every element is stiff
the stages' equations repeat (stage 3 is stage 2, the end is stage 4) and are solved once.
The tolerances are those of the solves, so the guesses change the cost, not the result
beyond the solves' tolerance.  The exact-update coefficients depend only on the step and
the element: they are tabulated once per step size T·2^j (and for the samples inside a
step, per number of cycles).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from tapgrowth._jit import numba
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
_CHORD_MIN = 0.05  # the chord 1 − b σ of the height equation is taken as at least this
_N_LEVELS = _J_MAX - _J_MIN + 1  # the adaptive steps T·2^j
_SCRATCH = _N_LEVELS  # the coefficient row of a step that is not one of them
_MAX_SPAN = 1 << _J_MAX  # the most cycles one step spans
# a step's per-element coefficients of the exact update (`coef[row, kind, i]`)
_E_FULL, _WC_NEW, _WC_OLD, _E_HALF, _WC_NEW_HALF, _WC_OLD_HALF = range(6)
# a step's totals over its stiff elements (`totals[row, kind]`)
_B_END, _B_HALF, _ERR_WEIGHT, _W_OLD, _W_OLD_HALF = range(5)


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
def _step_coefficients(
    dt: float,
    row: int,
    spectrum: tuple[np.ndarray, np.ndarray, float, float],
    cycle: tuple[np.ndarray, np.ndarray, np.ndarray],
    tables: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
) -> None:  # pragma: no cover - compiled
    """Fill row ``row`` of the step tables for a step dt; ``spectrum`` = (w, λ, w_g,
    x_stiff), ``cycle`` = (q_c, wn_c, wo_c) the per-cycle tables of
    :func:`run_continuous_spectrum`, ``tables`` = (order, n_stiff, coef, totals, wo_s, wn_s)
    the step tables filled here.  ``order[row]``: the stiff
    elements (dt > ``x_stiff`` λ_i), ``n_stiff[row]`` of them, then the resolved ones; for a
    stiff one the exact-update coefficients over dt and dt/2: e^{−x}, w_i c_new =
    w_i (1 − (1 − e^{−x})/x) (the weight of the source at the end), w_i c_old =
    w_i ((1 − e^{−x}) − c_new) (at the start), x = dt/λ_i.  The totals over the stiff
    elements: the instantaneous weights b = w_g + Σ w_i c_new over dt and dt/2, the error
    weight Σ 4 w_i I(x_i) (:func:`_quadratic_error`), Σ w_i c_old over dt and dt/2; and
    for the cycle samples c = 1 … dt/T inside the step, Σ w_i (e1 − cn) and Σ w_i cn over
    c periods (``wo_c``, ``wn_c``, from :func:`run_continuous_spectrum`'s tables)."""
    w, lam, wg, x_stiff = spectrum
    q_c, wn_c, wo_c = cycle
    order, n_stiff, coef, totals, wo_s, wn_s = tables
    m = w.shape[0]
    b_end = wg
    b_half = wg
    err_weight = 0.0
    w_old = 0.0
    w_old_half = 0.0
    ns = 0
    for i in range(m):
        x = dt / lam[i]
        if x > x_stiff:
            order[row, ns] = i
            ns += 1
    nr = ns
    for i in range(m):
        if not dt / lam[i] > x_stiff:
            order[row, nr] = i
            nr += 1
    n_stiff[row] = ns
    for q in range(ns):
        i = order[row, q]
        x = dt / lam[i]
        err_weight += 4.0 * w[i] * _quadratic_error(x)
        e1 = -math.expm1(-x)
        c_new = 1.0 - e1 / x
        xh = 0.5 * x
        e1h = -math.expm1(-xh)
        c_new_half = 1.0 - e1h / xh
        coef[row, _E_FULL, i] = math.exp(-x)
        coef[row, _WC_NEW, i] = w[i] * c_new
        coef[row, _WC_OLD, i] = w[i] * (e1 - c_new)
        coef[row, _E_HALF, i] = math.exp(-xh)
        coef[row, _WC_NEW_HALF, i] = w[i] * c_new_half
        coef[row, _WC_OLD_HALF, i] = w[i] * (e1h - c_new_half)
        b_end += w[i] * c_new
        b_half += w[i] * c_new_half
        w_old += coef[row, _WC_OLD, i]
        w_old_half += coef[row, _WC_OLD_HALF, i]
    totals[row, _B_END] = b_end
    totals[row, _B_HALF] = b_half
    totals[row, _ERR_WEIGHT] = err_weight
    totals[row, _W_OLD] = w_old
    totals[row, _W_OLD_HALF] = w_old_half
    for ic in range(q_c.shape[0]):
        so = 0.0
        sn = 0.0
        for q in range(ns):
            i = order[row, q]
            so += wo_c[ic, i]
            sn += wn_c[ic, i]
        wo_s[row, ic] = so
        wn_s[row, ic] = sn


@numba.njit(cache=True, inline="always")
def _chord_guess(s_prev: float, da: float, b: float, sigma: float) -> float:
    """The source at the root of h = a + b S after the elements' part a moved by ``da``
    from a root with source ``s_prev`` at the same time and the same b: linearised,
    S ≈ S_prev + σ da/(1 − b σ) (σ = ∂S/∂h), at least 0."""
    chord = 1.0 - b * sigma
    if not chord >= _CHORD_MIN:
        chord = _CHORD_MIN
    g = s_prev + sigma * da / chord
    return g if g > 0.0 else 0.0


@numba.njit(cache=True)
def _solve_height(
    a_part: float,
    b: float,
    t: float,
    vp: float,
    sp: np.ndarray,
    static_mode: int,
    continuation: int,
    x0: float,
    s0: float,
    g0: float,
    rtol: float,
    sigma: float,
) -> tuple[float, float, float, float, bool, float]:  # pragma: no cover - compiled
    """The total height h of h = a + b S(h − v_p t, h), ``(amplitude, residence, S,
    collapsed)`` of :func:`evaluate_source` there, and the slope σ = ∂S/∂h at fixed t.

    Called by :func:`_height` when its guess x0 = a + b·S_guess (evaluated: s0 = S there,
    g0 = g(x0)) is not a root: a chord step x1 = x0 − g0/(1 − b σ) with the slope σ of the
    previous solves (the caller carries it: the source's slope changes little from one
    solve to the next, so that one step usually converges), then secant steps, to
    |g| ≤ ``rtol`` |h|, g(x) = x − a − b S(x − v_p t, x); σ is updated from the last secant
    pair.  If that has not converged in 12 steps (a fold of the instantaneous response,
    b σ near 1) a bracketed Illinois iteration on [a, hi] (hi found by doubling) takes over.
    S ≥ 0, so g(a) = −b S(a) ≤ 0 and the root is ≥ a.
    """
    chord = 1.0 - b * sigma
    if not chord >= _CHORD_MIN:
        chord = _CHORD_MIN
    x1 = x0 - g0 / chord
    if not (x1 >= a_part) or not math.isfinite(x1):
        x1 = a_part + b * s0  # the fixed-point step: on the root's side
    for _ in range(12):
        am, ph, s1, col = evaluate_source(x1 - vp * t, x1, sp, static_mode, continuation)
        g1 = x1 - a_part - b * s1
        dx = x1 - x0
        if abs(dx) > 1e-12 * abs(x1):
            sigma = (s1 - s0) / dx
        if abs(g1) <= rtol * abs(x1) + 1e-300:
            return x1, am, ph, s1, col, sigma
        if g1 == g0:
            break
        x2 = x1 - g1 * dx / (g1 - g0)
        x0, g0, s0 = x1, g1, s1
        x1 = x2
        if not (x1 >= a_part) or not math.isfinite(x1):
            break
    # bracketed fallback
    lo = a_part
    am, ph, slo, col = evaluate_source(lo - vp * t, lo, sp, static_mode, continuation)
    glo = -b * slo
    if glo == 0.0:
        return lo, am, ph, slo, col, sigma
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
            return x, am, ph, sx, col, sigma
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
    return x, am, ph, sx, col, sigma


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
    sigma: float,
) -> tuple[float, float, float, float, bool, float]:  # pragma: no cover - compiled
    """:func:`_solve_height` with its first evaluation inlined: b = 0 (h = a), or the guess
    x0 = a + b·S_guess already a root to ``rtol`` (the common cases)."""
    x0 = a_part + b * s_guess if b != 0.0 else a_part
    am, ph, s0, col = evaluate_source(x0 - vp * t, x0, sp, static_mode, continuation)
    if b == 0.0:
        return x0, am, ph, s0, col, sigma
    g0 = x0 - a_part - b * s0
    if abs(g0) <= rtol * abs(x0) + 1e-300:
        return x0, am, ph, s0, col, sigma
    return _solve_height(a_part, b, t, vp, sp, static_mode, continuation, x0, s0, g0, rtol, sigma)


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
    vp = piezo_velocity
    w = weights
    lam = times
    wg = glassy_weight
    # the state at 0+: the glassy part answers at once, and so (to O(λ_i/step)) do the
    # elements far faster than the shortest step
    lam_fast = 1e-3 * period * 2.0**_J_MIN
    if (
        m == 1
        and wg == 0.0
        and w[0] == 1.0
        and lam[0] >= lam_fast
        and (1 << _J_MAX) * period <= 2.0 * lam[0]
    ):
        # Eq. 9 itself, an element that no step makes stiff: the Kelvin-Voigt model's own
        # kernel, every operation the same
        _, _, s00, c00 = evaluate_source(0.0, 0.0, sp, static_mode, continuation)
        out = run_continuous(
            n_cycles,
            steps_per_cycle,
            period,
            lam[0],
            vp,
            sp,
            static_mode,
            continuation,
            stop_at_recovery,
            saturate,
        )
        rate_kv = 0.0 if c00 else (1.0 * s00 - 0.0) / lam[0]
        return out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], rate_kv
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
    y = np.zeros(m)
    rho_el = np.zeros(m)
    j_el = np.zeros(m, dtype=np.int64)  # the largest step exponent that resolves element i
    # the cycle samples inside a step of several cycles: e^{−c T/λ_i} (c = 1 … the span) and
    # the weights of the source at the step's two ends in the exact update over c periods
    q_c = np.zeros((_MAX_SPAN + 1, m))
    wn_c = np.zeros((_MAX_SPAN + 1, m))
    wo_c = np.zeros((_MAX_SPAN + 1, m))
    for i in range(m):
        q_cyc = math.exp(-period / lam[i])
        q = 1.0
        for ic in range(1, _MAX_SPAN + 1):
            q *= q_cyc
            e1t = 1.0 - q
            cn = 1.0 - e1t * lam[i] / (ic * period)
            q_c[ic, i] = q
            wn_c[ic, i] = w[i] * cn
            wo_c[ic, i] = w[i] * (e1t - cn)
    # the step tables: one row per adaptive step T·2^j (and a scratch row), computed once
    order = np.zeros((_N_LEVELS + 1, m), dtype=np.int64)
    n_stiff = np.zeros(_N_LEVELS + 1, dtype=np.int64)
    coef = np.zeros((_N_LEVELS + 1, 6, m))
    totals = np.zeros((_N_LEVELS + 1, 5))
    wo_s = np.zeros((_N_LEVELS + 1, _MAX_SPAN + 1))
    wn_s = np.zeros((_N_LEVELS + 1, _MAX_SPAN + 1))
    spectrum = (w, lam, wg, x_stiff)
    cycle = (q_c, wn_c, wo_c)
    tables = (order, n_stiff, coef, totals, wo_s, wn_s)
    if adaptive:
        for jc in range(_J_MIN, _J_MAX + 1):
            dtl = (1 << jc) * period if jc > 0 else period / (1 << (-jc))
            _step_coefficients(dtl, jc - _J_MIN, spectrum, cycle, tables)
    else:
        _step_coefficients(period / steps_per_cycle, _SCRATCH, spectrum, cycle, tables)
    # the smallest exponent at which element i is stiff (_J_MAX + 1: never), and the one
    # that would resolve it as a stiff element's ρ = 1/λ_i
    j_stiff = np.full(m, _J_MAX + 1, dtype=np.int64)
    j_slow = np.zeros(m, dtype=np.int64)
    for i in range(m):
        r = _RHO_TARGET / (1.0 / lam[i] * period)
        j_slow[i] = math.floor(math.log2(r)) if r > 0 else _J_MIN
        for jc in range(_J_MAX, _J_MIN - 1, -1):
            if period * 2.0**jc > x_stiff * lam[i]:
                j_stiff[i] = jc
    b0 = wg
    for i in range(m):
        if lam[i] < lam_fast:
            b0 += w[i]
    sigma = 0.0  # ∂S/∂h at fixed t, carried from solve to solve (the chord's slope)
    htot, _, _, s_cur, _, sigma = _height(
        0.0, b0, 0.0, vp, sp, static_mode, continuation, 0.0, _SOLVE_RTOL, sigma
    )
    sdot = 0.0  # dS/dt over the last step: the guess of the next step's sources
    # the offsets of the stage-2 and stage-4 roots from the step's initial source in the two
    # steps before (their step dt_1, dt_2; 0: none): the guesses of the next ones
    d2_1 = d2_2 = d4_1 = d4_2 = 0.0
    dt_1 = dt_2 = 0.0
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
        row = _SCRATCH
        if adaptive:
            row = j - _J_MIN
            if j > 0:
                mc = 1 << j
                if mc > n_cycles - k:
                    mc = n_cycles - k
                    row = _SCRATCH
                dt = mc * period
                sub = 1
                if row == _SCRATCH:
                    _step_coefficients(dt, row, spectrum, cycle, tables)
            else:
                mc = 1
                sub = 1 << (-j)
                dt = period / sub
        else:
            mc = 1
            sub = steps_per_cycle
            dt = period / sub
        ns = n_stiff[row]
        ix = order[row]
        cf = coef[row]
        b_end = totals[row, _B_END]
        b_half = totals[row, _B_HALF]
        err_weight = totals[row, _ERR_WEIGHT]
        w_old = totals[row, _W_OLD]
        w_old_half = totals[row, _W_OLD_HALF]
        for i in range(m):
            rho_el[i] = 0.0
        h_start_tot = htot
        s_start = s_cur
        sdot_start = sdot
        t_start = tt
        sigma_start = sigma
        d2_1_start, d2_2_start, d4_1_start, d4_2_start = d2_1, d2_2, d4_1, d4_2
        dt_1_start, dt_2_start = dt_1, dt_2
        for i in range(m):
            hs[i] = hi[i]
            fs[i] = f0[i]
        rejected = False
        e_stiff = 0.0
        for _ in range(sub):
            s_n = s_cur
            # the stiff elements' part over dt/2 and dt (the same at every stage)
            a_sh = s_n * w_old_half
            a_sf = s_n * w_old
            for q in range(ns):
                i = ix[q]
                a_sh += hi[i] * cf[_E_HALF, i]
                a_sf += hi[i] * cf[_E_FULL, i]
            # stage 2 (stage 1 is the current state, f0)
            a2 = a_sh
            for q in range(ns, m):
                i = ix[q]
                k1[i] = f0[i]
                y[i] = hi[i] + 0.5 * dt * k1[i]
                a2 += y[i]
            if dt == dt_1 and dt == dt_2:
                g2 = s_n + (2.0 * d2_1 - d2_2)  # the offsets extrapolated over the steps
                g4 = s_n + (2.0 * d4_1 - d4_2)
            elif dt_1 > 0.0:
                g2 = s_n + d2_1 * (dt / dt_1)
                g4 = s_n + d4_1 * (dt / dt_1)
            else:
                g2 = s_n + 0.5 * dt * sdot
                g4 = s_n + dt * sdot
            _, _, _, s_mid, _, sigma = _height(
                a2, b_half, tt + 0.5 * dt, vp, sp, static_mode, continuation,
                g2 if g2 > 0.0 else 0.0, _SOLVE_RTOL, sigma,
            )  # fmt: skip
            if ns < m:
                # stage 3, from stage 2's root at the same time
                a3 = a_sh
                for q in range(ns, m):
                    i = ix[q]
                    k2[i] = (w[i] * s_mid - y[i]) / lam[i]
                    y[i] = hi[i] + 0.5 * dt * k2[i]
                    a3 += y[i]
                _, _, _, s3, _, sigma = _height(
                    a3, b_half, tt + 0.5 * dt, vp, sp, static_mode, continuation,
                    _chord_guess(s_mid, a3 - a2, b_half, sigma), _SOLVE_RTOL, sigma,
                )  # fmt: skip
                a4 = a_sf
                for q in range(ns, m):
                    i = ix[q]
                    k3[i] = (w[i] * s3 - y[i]) / lam[i]
                    y[i] = hi[i] + dt * k3[i]
                    a4 += y[i]
            else:
                a4 = a_sf  # every element stiff: stage 3 is stage 2
            # stage 4
            x4, _, _, s4, _, sigma = _height(
                a4, b_end, tt + dt, vp, sp, static_mode, continuation,
                g4 if g4 > 0.0 else 0.0, _SOLVE_RTOL, sigma,
            )  # fmt: skip
            n_steps += 1
            # the resolved elements: stiffness estimate and RK4 update
            reject_now = False
            a_end = a_sf
            for q in range(ns, m):
                i = ix[q]
                d21 = k2[i] - k1[i]
                if abs(d21) > 1e-10 * (abs(k1[i]) + abs(k2[i])) and abs(d21) > 1e-280:
                    rho = 2.0 * abs(k3[i] - k2[i]) / (dt * abs(d21))
                else:
                    rho = 1.0 / lam[i]
                if rho > rho_el[i]:
                    rho_el[i] = rho
                if adaptive and rho * dt > _RHO_REJECT and j > _J_MIN:
                    reject_now = True
                k4 = (w[i] * s4 - y[i]) / lam[i]
                hn = hi[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4)
                if abs(hn) < tiny:
                    hn = 0.0  # a relaxed protuberance: keep out of denormal arithmetic
                y[i] = hn
                a_end += hn
            if reject_now:
                rejected = True
                break
            # the new state: the exact update for the stiff elements with the source
            # interpolated linearly over the step (implicit in its end value)
            tt = tt + dt
            if ns < m:
                htot, _, _, s_cur, _, sigma = _height(
                    a_end, b_end, tt, vp, sp, static_mode, continuation,
                    _chord_guess(s4, a_end - a4, b_end, sigma), _SOLVE_RTOL, sigma,
                )  # fmt: skip
            else:
                htot = x4  # every element stiff: the end is stage 4
                s_cur = s4
            sdot = (s_cur - s_n) / dt
            d2_2, d2_1 = d2_1, s_mid - s_n
            d4_2, d4_1 = d4_1, s4 - s_n
            dt_2, dt_1 = dt_1, dt
            if ns > 0:
                # the linear interpolation's error: half the second difference of the source
                err = err_weight * abs(s_n - 2.0 * s_mid + s_cur)
                if err > e_stiff:
                    e_stiff = err
                if adaptive and err > 3.0 * _STIFF_TOL * (abs(htot) + tiny) and j > _J_MIN:
                    rejected = True
                    break
            for q in range(ns):
                i = ix[q]
                hn = hi[i] * cf[_E_FULL, i] + (s_n * cf[_WC_OLD, i] + s_cur * cf[_WC_NEW, i])
                if abs(hn) < tiny:
                    hn = 0.0
                hi[i] = hn
            for q in range(ns, m):
                i = ix[q]
                hi[i] = y[i]
            for i in range(m):
                f0[i] = (w[i] * s_cur - hi[i]) / lam[i]
        if rejected:
            for i in range(m):
                hi[i] = hs[i]
                f0[i] = fs[i]
            htot = h_start_tot
            s_cur = s_start
            sdot = sdot_start
            sigma = sigma_start
            d2_1, d2_2, d4_1, d4_2 = d2_1_start, d2_2_start, d4_1_start, d4_2_start
            dt_1, dt_2 = dt_1_start, dt_2_start
            tt = t_start
            j -= 1
            continue
        if mc == 1:
            tt = t_start + period  # no drift of the cycle grid
        # --- store the cycle samples
        s_m2 = s_start  # the source at the two samples before (the guesses' nodes)
        s_m1 = s_start
        for ic in range(1, mc + 1):
            kk = k + ic
            if ic == mc:
                hk = htot  # the step's end: its state
                tk = tt
                zk = hk - vp * tk
                a, p, _, col = evaluate_source(zk, hk, sp, static_mode, continuation)
            else:
                th = ic / mc
                h00 = 2 * th**3 - 3 * th**2 + 1
                h10 = th**3 - 2 * th**2 + th
                h01 = -2 * th**3 + 3 * th**2
                h11 = th**3 - th**2
                tk = t_start + ic * period
                a_part = s_start * wo_s[row, ic]
                for q in range(ns):
                    i = ix[q]
                    a_part += hs[i] * q_c[ic, i]
                for q in range(ns, m):
                    i = ix[q]
                    a_part += h00 * hs[i] + h10 * dt * fs[i] + h01 * hi[i] + h11 * dt * f0[i]
                if ic == 1:
                    s_g = s_start + th * (s_cur - s_start)
                else:
                    # the quadratic through the two samples before and the step's end
                    d = mc - ic
                    s_g = (
                        -d / (d + 2.0) * s_m2
                        + 2.0 * d / (d + 1.0) * s_m1
                        + 2.0 / ((d + 1.0) * (d + 2.0)) * s_cur
                    )
                    if s_g < 0.0:
                        s_g = 0.0
                hk, a, p, s_k, col, sigma = _height(
                    a_part, wg + wn_s[row, ic], tk, vp, sp, static_mode, continuation, s_g,
                    _SAMPLE_RTOL, sigma,
                )  # fmt: skip
                s_m2 = s_m1
                s_m1 = s_k
                zk = hk - vp * tk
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
            for q in range(m):
                i = ix[q]
                if q < ns:
                    j_el[i] = j_slow[i]
                elif rho_el[i] <= 0.0:
                    j_el[i] = _J_MAX
                else:
                    r = _RHO_TARGET / (rho_el[i] * period)
                    j_el[i] = math.floor(math.log2(r)) if r > 0 else _J_MIN
            jn = _J_MIN
            for jc in range(j_top, _J_MIN - 1, -1):
                ok = True
                for i in range(m):
                    if jc > j_el[i] and jc < j_stiff[i]:
                        ok = False  # neither resolved nor stiff at that step
                        break
                if ok:
                    jn = jc
                    break
            j = min(_J_MAX, max(_J_MIN, jn))
    if not finished:
        n = k
    return n, t, h, z, amp, phi, collapse_time, n_steps, rate0
