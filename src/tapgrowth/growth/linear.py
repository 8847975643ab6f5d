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

A creep spectrum (:func:`spectrum_height`).  With J(t)F_ext = J0F_ext [w_g + Σ w_i
(1 − e^{−t/λ_i})] the Appendix's route carries over: Eq. A5 with the Carson transform
Q(s) = s Ĵ(s)/J0 = w_g + Σ w_i/(1 + λ_i s) and the linearized source of Eq. 15,
S = P + c z (c = P/(2A_f)), gives ĥ = Q (P/s + c ĥ − c v_p/s²), i.e. (the generalisation of
Eq. A7)

    ĥ(s) = Q(s) (P s − c v_p) / (s² [1 − c Q(s)]).

Its poles are s = 0 (double) and the m roots r_k of Q(s) = 1/c: Q decreases between its
poles −1/λ_i, so there is one root in each gap between them and one in (−1/λ_max, 0) for
c < 1 (in (0, ∞) for c > 1: the linear avalanche).  The inverse transform is

    h(t) = A_0 + A_1 t + Σ_k R_k e^{r_k t},
    A_1 = −c v_p/(1 − c),   A_0 = P/(1 − c) + c v_p M/(1 − c)²,   M = Σ w_i λ_i,
    R_k = −(P r_k − c v_p) / (c² r_k² Q'(r_k)),   Q'(s) = −Σ w_i λ_i/(1 + λ_i s)²,

and h(0+) = A_0 + Σ R_k = w_g P/(1 − c w_g), the glassy jump.  One element (w = 1, w_g = 0)
gives r = −β_e, A_0 = −R = S_e and A_1 = −c(β/β_e) v_p: Eq. A9.  sympy inverts ĥ(s) in
tests/growth/test_spectrum_linear.py; the continuous model with the linearized force checks
it numerically.  With τ_res constant (Eq. 16, c = 0) h = P J(t)/J0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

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
    "spectrum_coefficients",
    "spectrum_eq16_height",
    "spectrum_height",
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
    result: NDArray[np.float64] = P * -np.expm1(-t / relaxation_time)
    return result


def _exp_part(t: NDArray[np.float64], co: LinearCoefficients) -> NDArray[np.float64]:
    return co.s_e * -np.expm1(-co.beta_e * t)


def a9_height(
    t: ArrayLike, p: float, beta: float, free_amplitude: float, piezo_velocity: float
) -> NDArray[np.float64]:
    """Eq. A9: h(t) = S_e[1 − e^{−β_e t}] − c (β/β_e) v_p t [m]."""
    t = np.asarray(t, dtype=float)
    co = coefficients(p, beta, free_amplitude, piezo_velocity)
    result: NDArray[np.float64] = _exp_part(t, co) - co.c * co.beta / co.beta_e * piezo_velocity * t
    return result


def a10_z(
    t: ArrayLike, p: float, beta: float, free_amplitude: float, piezo_velocity: float
) -> NDArray[np.float64]:
    """Eq. A10: z(t) = h(t) − v_p t = S_e[1 − e^{−β_e t}] − (1 + c β/β_e) v_p t [m]."""
    t = np.asarray(t, dtype=float)
    result: NDArray[np.float64] = (
        a9_height(t, p, beta, free_amplitude, piezo_velocity) - piezo_velocity * t
    )
    return result


def a11_z(
    t: ArrayLike, p: float, beta: float, alpha: float, free_amplitude: float, piezo_velocity: float
) -> NDArray[np.float64]:
    """Eq. A11 as printed: z(t) = S_e[1 − e^{−β_e t}] − α(1 + c β/β_e) v_p t [m]."""
    t = np.asarray(t, dtype=float)
    co = coefficients(p, beta, free_amplitude, piezo_velocity)
    result: NDArray[np.float64] = (
        _exp_part(t, co) - alpha * (1.0 + co.c * co.beta / co.beta_e) * piezo_velocity * t
    )
    return result


def a9_variant_z(
    t: ArrayLike, p: float, beta: float, alpha: float, free_amplitude: float, piezo_velocity: float
) -> NDArray[np.float64]:
    """Eq. A9 with z = h − α v_p t: z(t) = S_e[1 − e^{−β_e t}] − (c β/β_e + α) v_p t [m]."""
    t = np.asarray(t, dtype=float)
    co = coefficients(p, beta, free_amplitude, piezo_velocity)
    result: NDArray[np.float64] = (
        _exp_part(t, co) - (co.c * co.beta / co.beta_e + alpha) * piezo_velocity * t
    )
    return result


class SpectrumLinearSolution:
    """The closed form h(t) = A_0 + A_1 t + Σ R_k e^{r_k t} [m] of the linearized equation
    for a creep spectrum (module docstring): ``a0`` [m], ``a1`` [m/s], ``rates`` r_k [1/s],
    ``residues`` R_k [m]."""

    __slots__ = ("a0", "a1", "rates", "residues")

    def __init__(
        self, a0: float, a1: float, rates: NDArray[np.float64], residues: NDArray[np.float64]
    ) -> None:
        self.a0 = a0
        self.a1 = a1
        self.rates = rates
        self.residues = residues

    def height(self, t: ArrayLike) -> NDArray[np.float64]:
        """h(t) [m] at times t [s] ≥ 0 (t = 0 gives h(0+), after the glassy jump)."""
        tt = np.asarray(t, dtype=float)
        with np.errstate(over="ignore", invalid="ignore"):
            expo = np.exp(tt[..., None] * self.rates) @ self.residues
            return np.asarray(self.a0 + self.a1 * tt + expo, dtype=np.float64)

    def rate(self) -> float:
        """dh/dt at 0+ [m/s]: A_1 + Σ R_k r_k."""
        return float(self.a1 + np.sum(self.residues * self.rates))


def spectrum_coefficients(
    P: float,
    free_amplitude: float,
    piezo_velocity: float,
    weights: Sequence[float],
    times: Sequence[float],
    glassy_weight: float = 0.0,
) -> SpectrumLinearSolution:
    """The closed form of the linearized growth for the creep shape
    w_g + Σ w_i (1 − e^{−t/λ_i}) (Σ w + w_g = 1), P [m] the static source at A_f (module
    docstring): the roots of Q(s) = 1/c by bracketed Brent iteration between the poles."""
    from tapgrowth.materials import roots_between_poles

    w = np.asarray(weights, dtype=float)
    lam = np.asarray(times, dtype=float)
    order = np.argsort(lam)
    w, lam = w[order], lam[order]
    wg = float(glassy_weight)
    vp = float(piezo_velocity)
    c = P / (2.0 * free_amplitude)
    if c == 0.0:  # no source: nothing grows
        return SpectrumLinearSolution(0.0, 0.0, np.zeros(0), np.zeros(0))
    inv_c = 1.0 / c

    def q_of_x(x: float) -> float:  # Q(−1/x) − 1/c, x > 0
        return float(wg + np.sum(w * x / (x - lam)) - inv_c)

    if c < 1.0:
        xs = roots_between_poles(q_of_x, lam, last_open=True)
        rates = -1.0 / xs
    else:
        xs = roots_between_poles(q_of_x, lam, last_open=False)
        found = [float(r) for r in -1.0 / xs]
        if c > 1.0:
            if wg >= inv_c:  # pragma: no cover - the glassy part alone folds: h(0+) < 0
                from tapgrowth.errors import DomainError

                raise DomainError(f"linearized growth: c = {c!r} with glassy weight {wg!r} >= 1/c")

            def q_of_s(s: float) -> float:
                return float(wg + np.sum(w / (1.0 + lam * s)) - inv_c)

            from scipy.optimize import brentq

            hi = 1.0 / lam[0]
            while q_of_s(hi) > 0.0:
                hi *= 2.0
            found.append(float(brentq(q_of_s, 0.0, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps)))
        rates = np.asarray(found, dtype=float)
    dq = -np.array([np.sum(w * lam / (1.0 + lam * r) ** 2) for r in rates])
    residues = -(P * rates - c * vp) / (c * c * rates * rates * dq)
    mean = float(np.sum(w * lam))
    with np.errstate(divide="ignore", invalid="ignore"):
        a1 = -c * vp / (1.0 - c)
        a0 = P / (1.0 - c) + c * vp * mean / (1.0 - c) ** 2
    return SpectrumLinearSolution(float(a0), float(a1), rates, residues)


def spectrum_height(
    t: ArrayLike,
    P: float,
    free_amplitude: float,
    piezo_velocity: float,
    weights: Sequence[float],
    times: Sequence[float],
    glassy_weight: float = 0.0,
) -> NDArray[np.float64]:
    """h(t) [m] of the linearized equation for a creep spectrum (the generalised Eq. A9)."""
    sol = spectrum_coefficients(P, free_amplitude, piezo_velocity, weights, times, glassy_weight)
    return sol.height(t)


def spectrum_eq16_height(
    t: ArrayLike,
    P: float,
    weights: Sequence[float],
    times: Sequence[float],
    glassy_weight: float = 0.0,
) -> NDArray[np.float64]:
    """Eq. 16 for a creep spectrum (τ_res constant): h(t) = P [w_g + Σ w_i (1 − e^{−t/λ_i})]
    [m] for t > 0."""
    tt = np.asarray(t, dtype=float)
    lam = np.asarray(times, dtype=float)
    shape = glassy_weight + (-np.expm1(-tt[..., None] / lam)) @ np.asarray(weights, dtype=float)
    return np.asarray(P * shape, dtype=np.float64)
