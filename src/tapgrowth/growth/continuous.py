"""The continuous model: Eq. 10 with the creep function of Eq. 9 is the Kelvin-Voigt equation

    τ_N dh/dt + h = J0 F_ext τ_res(A_f − z)/T,    z = h − v_p t,

integrated with the exact arccos residence time (Eq. 12), no linearization.

Derivation: with J(t) = J0(1 − e^{−t/τ_N}), Eq. 10 h(t) = ∫ J(t − t') dF/dt' dt' gives
τ_N dh/dt + h = J0 F(t) (differentiate under the integral; tests/growth check it against
:func:`tapgrowth.physics.rheology.hereditary_height`).

Numerics: classical RK4 in scaled time u = t/T with ``steps_per_cycle`` steps per drive period
(default 1: the source has its time scale τ_N ≈ 42 T and the error is ~1e-7 relative, checked
against scipy's Radau at rtol 1e-11 in the tests), a sample stored per cycle, the whole loop
compiled.  A collapse (A ≤ d_c/2) found at the end of a step is located by linear
interpolation inside that step.
"""

from __future__ import annotations

import numba
import numpy as np

from tapgrowth.growth.source import evaluate_source

__all__ = ["run_continuous"]


@numba.njit(cache=True)
def _rhs(h: float, t: float, tau: float, vp: float, free_amplitude: float, cutoff: float,
         contact: float, hamaker_radius: float, gain: float, static_mode: int,
         continuation: int) -> float:  # pragma: no cover - compiled
    _, _, src, _ = evaluate_source(h - vp * t, free_amplitude, cutoff, contact, hamaker_radius,
                                   gain, static_mode, continuation)
    return (src - h) / tau


@numba.njit(cache=True)
def run_continuous(n_cycles: int, steps_per_cycle: int, period: float, relaxation_time: float,
                   piezo_velocity: float, free_amplitude: float, cutoff: float, contact: float,
                   hamaker_radius: float, gain: float, static_mode: int, continuation: int,
                   stop_at_recovery: bool, saturate: bool):  # pragma: no cover - compiled
    """Integrate for at most ``n_cycles`` periods.

    Returns ``(n, t, h, z, amp, phi, collapse_time)``: n + 1 valid samples; the last one is
    the collapse point when collapse_time ≥ 0 and not ``saturate``.
    """
    t = np.zeros(n_cycles + 1)
    h = np.zeros(n_cycles + 1)
    z = np.zeros(n_cycles + 1)
    amp = np.zeros(n_cycles + 1)
    phi = np.zeros(n_cycles + 1)
    a0, p0, _, c0 = evaluate_source(0.0, free_amplitude, cutoff, contact, hamaker_radius, gain,
                                    static_mode, continuation)
    amp[0] = a0
    phi[0] = p0
    if c0:
        return 0, t, h, z, amp, phi, 0.0
    dt = period / steps_per_cycle
    tau = relaxation_time
    vp = piezo_velocity
    hh = 0.0
    tt = 0.0
    collapse_time = -1.0
    positive = False
    n = n_cycles
    for k in range(1, n_cycles + 1):
        done = False
        for _ in range(steps_per_cycle):
            h_old = hh
            t_old = tt
            k1 = _rhs(hh, tt, tau, vp, free_amplitude, cutoff, contact, hamaker_radius, gain,
                      static_mode, continuation)
            k2 = _rhs(hh + 0.5 * dt * k1, tt + 0.5 * dt, tau, vp, free_amplitude, cutoff,
                      contact, hamaker_radius, gain, static_mode, continuation)
            k3 = _rhs(hh + 0.5 * dt * k2, tt + 0.5 * dt, tau, vp, free_amplitude, cutoff,
                      contact, hamaker_radius, gain, static_mode, continuation)
            k4 = _rhs(hh + dt * k3, tt + dt, tau, vp, free_amplitude, cutoff, contact,
                      hamaker_radius, gain, static_mode, continuation)
            hh = hh + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            tt = t_old + dt
            if collapse_time < 0.0:
                a_new, _, _, col = evaluate_source(hh - vp * tt, free_amplitude, cutoff,
                                                   contact, hamaker_radius, gain, static_mode,
                                                   continuation)
                if col:
                    # locate A = A_c inside the step, A linear in t over the step
                    a_c = 0.0 if static_mode == 1 else 0.5 * cutoff
                    a_old = free_amplitude - (h_old - vp * t_old)
                    a_lin = free_amplitude - (hh - vp * tt)
                    frac = (a_old - a_c) / (a_old - a_lin) if a_old != a_lin else 1.0
                    collapse_time = t_old + frac * dt
                    if not saturate:
                        hh = h_old + frac * (hh - h_old)
                        tt = collapse_time
                        done = True
                        break
        t[k] = tt
        h[k] = hh
        z[k] = hh - vp * tt
        a, p, _, _ = evaluate_source(z[k], free_amplitude, cutoff, contact, hamaker_radius,
                                     gain, static_mode, continuation)
        amp[k] = a
        phi[k] = p
        if done:
            n = k
            break
        if z[k] > 0.0:
            positive = True
        elif stop_at_recovery and positive:
            n = k
            break
    return n, t, h, z, amp, phi, collapse_time
