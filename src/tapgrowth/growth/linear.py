"""The linearized analytical solution: Eqs. 15-17 and A6-A11 of the Appendix.

Notation (SI).  β = 1/τ_N (the polymer's rate; the paper reuses the cantilever's symbol β),
P = (J0 F_ext/π) sqrt(2 d_c/A_f) [m] (the static source at A = A_f in the small-d_c limit),
c = P/(2A_f), β_e = β(1 − c), S_e = P (β/β_e)(1 + v_p/(2 A_f β_e)).

With the first-order residence of Eq. 15, τ_res/T ≈ (1/π)sqrt(2d_c/A_f)(1 + z/(2A_f)),
z = h − v_p t, the Kelvin-Voigt equation τ_N h' + h = J0 F_ext τ_res/T is linear:

    h' + β_e h = β P − β c v_p t,     h(0) = 0,

whose solution is Eq. A9:  h(t) = S_e [1 − e^{−β_e t}] − c (β/β_e) v_p t,
and z = h − v_p t is Eq. A10.  (tests/growth/test_appendix.py derives both with sympy.)

The fit parameters of Sec. IV are p = (J0 F_ext/π) sqrt(2 d_c) [m^1.5] (so P = p/sqrt(A_f)),
β [1/s] and α: Eq. A11 as printed multiplies the whole linear term of A10 by α,

    z(t) = S_e [1 − e^{−β_e t}] − α (1 + c β/β_e) v_p t,

while substituting A9 into z = h − α v_p t gives instead

    z(t) = S_e [1 − e^{−β_e t}] − (c β/β_e + α) v_p t        ('a9' variant).

The two agree only for α = 1.  Neither replaces v_p by α v_p inside S_e and the residence, which
a consistent 'observed velocity α v_p' would require (docs/paper-notes.md).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth.physics.residence import linear_static_height_scalar

__all__ = [
    "LinearCoefficients",
    "a9_height",
    "a9_variant_z",
    "a10_z",
    "a11_z",
    "coefficients",
    "eq16_height",
    "p_from_j0fext",
]


class LinearCoefficients:
    """P [m], c [1], β_e [1/s], S_e [m] of the Appendix for (p, β, A_f, v_p).

    P = p/sqrt(A_f): the fit parameter p is P at A_f = 1 m
    (:func:`tapgrowth.physics.linear_static_height_scalar`, see :func:`p_from_j0fext`).
    """

    __slots__ = ("P", "beta", "beta_e", "c", "s_e")

    def __init__(self, p: float, beta: float, free_amplitude: float, piezo_velocity: float) -> None:
        self.beta = float(beta)
        self.P = float(p) / math.sqrt(free_amplitude)
        self.c = self.P / (2.0 * free_amplitude)
        self.beta_e = self.beta * (1.0 - self.c)
        if self.beta_e == 0.0:
            self.s_e = math.inf
        else:
            self.s_e = (
                self.P
                * self.beta
                / self.beta_e
                * (1.0 + piezo_velocity / (2.0 * free_amplitude * self.beta_e))
            )


def coefficients(
    p: float, beta: float, free_amplitude: float, piezo_velocity: float
) -> LinearCoefficients:
    """The Appendix's β_e and S_e (below Eq. A9) for fit parameters p [m^1.5], β [1/s]."""
    return LinearCoefficients(p, beta, free_amplitude, piezo_velocity)


def p_from_j0fext(j0_fext: float, cutoff_distance: float) -> float:
    """p = (J0 F_ext/π) sqrt(2 d_c) [m^1.5], the first fit parameter of Fig. 11(a): the
    Appendix's P (:func:`tapgrowth.physics.linear_static_height_scalar`) at A_f = 1 m."""
    return float(linear_static_height_scalar(1.0, j0_fext, cutoff_distance))


def eq16_height(
    t: ArrayLike,
    j0_fext: float,
    cutoff_distance: float,
    free_amplitude: float,
    relaxation_time: float,
) -> NDArray[np.float64]:
    """Eq. 16: h(t) = J0 F_ext (1/π) sqrt(2d_c/A_f) [1 − exp(−t/τ_N)] [m] (τ_res constant):
    P (:func:`tapgrowth.physics.linear_static_height_scalar`) times 1 − exp(−t/τ_N)."""
    t = np.asarray(t, dtype=float)
    P = linear_static_height_scalar(free_amplitude, j0_fext, cutoff_distance)
    return P * -np.expm1(-t / relaxation_time)


def _exp_part(t: NDArray[np.float64], co: LinearCoefficients) -> NDArray[np.float64]:
    return co.s_e * -np.expm1(-co.beta_e * t)


def a9_height(
    t: ArrayLike, p: float, beta: float, free_amplitude: float, piezo_velocity: float
) -> NDArray[np.float64]:
    """Eq. A9: h(t) = S_e[1 − e^{−β_e t}] − c (β/β_e) v_p t [m]."""
    t = np.asarray(t, dtype=float)
    co = coefficients(p, beta, free_amplitude, piezo_velocity)
    return _exp_part(t, co) - co.c * co.beta / co.beta_e * piezo_velocity * t


def a10_z(
    t: ArrayLike, p: float, beta: float, free_amplitude: float, piezo_velocity: float
) -> NDArray[np.float64]:
    """Eq. A10: z(t) = h(t) − v_p t = S_e[1 − e^{−β_e t}] − (1 + c β/β_e) v_p t [m]."""
    t = np.asarray(t, dtype=float)
    return a9_height(t, p, beta, free_amplitude, piezo_velocity) - piezo_velocity * t


def a11_z(
    t: ArrayLike, p: float, beta: float, alpha: float, free_amplitude: float, piezo_velocity: float
) -> NDArray[np.float64]:
    """Eq. A11 as printed: z(t) = S_e[1 − e^{−β_e t}] − α(1 + c β/β_e) v_p t [m]."""
    t = np.asarray(t, dtype=float)
    co = coefficients(p, beta, free_amplitude, piezo_velocity)
    return _exp_part(t, co) - alpha * (1.0 + co.c * co.beta / co.beta_e) * piezo_velocity * t


def a9_variant_z(
    t: ArrayLike, p: float, beta: float, alpha: float, free_amplitude: float, piezo_velocity: float
) -> NDArray[np.float64]:
    """Eq. A9 with z = h − α v_p t: z(t) = S_e[1 − e^{−β_e t}] − (c β/β_e + α) v_p t [m]."""
    t = np.asarray(t, dtype=float)
    co = coefficients(p, beta, free_amplitude, piezo_velocity)
    return _exp_part(t, co) - (co.c * co.beta / co.beta_e + alpha) * piezo_velocity * t
