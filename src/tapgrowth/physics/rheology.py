"""The polymer's local response (Sec. III.C, Eqs. 8-11) and the modulus estimates of Sec. IV."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth._jit import numba

__all__ = [
    "compliance_from_modulus",
    "creep_compliance",
    "creep_compliance_scalar",
    "cylinder_compliance_factor",
    "cylinder_compliance_factor_scalar",
    "cylinder_stiffness",
    "hereditary_height",
    "modulus_from_product",
    "sls_creep_compliance",
    "sls_creep_compliance_scalar",
    "step_response_height",
    "step_response_height_scalar",
]


def compliance_from_modulus(modulus: float, diameter: float) -> float:
    """Mechanical susceptibility J_0 = 1/(G_0 Φ) [m/N], Eq. 8.

    With G_0 = 1e8 Pa and Φ = 10 nm: k_0 = G_0 Φ = 1 N/m, J_0 = 1 m/N (Sec. III.C).
    """
    return 1.0 / (modulus * diameter)


def modulus_from_product(j0_fext: float, force: float, diameter: float) -> float:
    """Modulus G [Pa] from the fitted product J0·F_ext [m], the force F_ext [N] and the
    contact diameter Φ [m] (Sec. IV): J0 = (J0·F_ext)/F_ext, G = 1/(J0 Φ) = F_ext/((J0·F_ext) Φ).

    The paper's example (J0·F_ext = 5-10 nm, F_ext = 2 nN, Φ = 2R = 20 nm) gives 2e7-1e7 Pa
    with this formula, not the printed 1e8-5e7 Pa (see paper_checks).
    """
    return force / (j0_fext * diameter)


def cylinder_stiffness(
    modulus: float, diameter: float, height: ArrayLike
) -> dict[str, NDArray[np.float64]]:
    """The two stiffness scalings of a cylindrical protuberance (Sec. IV, Fig. 5) [N/m].

    ``"short"``: G Φ (height ≪ Φ, the local-contact estimate of Eq. 8);
    ``"tall"``: G Φ²/h (a column of height h).  They cross at h = Φ: 'with Φ = 20 nm, a change of
    the local stiffness becomes significant for heights larger than 20 nm'.
    """
    h = np.asarray(height, dtype=float)
    with np.errstate(divide="ignore"):
        tall = modulus * diameter**2 / h
    return {"short": np.full(h.shape, modulus * diameter), "tall": tall}


@numba.njit(cache=True, error_model="numpy")
def cylinder_compliance_factor_scalar(height: float, diameter: float) -> float:
    """The compliance of a cylindrical protuberance of height h and diameter Φ relative to the
    local contact's 1/(GΦ) (Eq. 8), Sec. IV: the contact and the column in series,
    1/(GΦ) + h/(GΦ²) = (1 + h/Φ)/(GΦ), so the factor is 1 + h/Φ [1] (array form
    :func:`cylinder_compliance_factor`).  It goes from 1 (h ≪ Φ, the contact's 1/(GΦ)) to h/Φ
    (h ≫ Φ, the column h/(GΦ²) of :func:`cylinder_stiffness`'s ``"tall"``), the two terms
    equal at h = Φ.  The growth models' source multiplies J0 by it
    (``stiffness="cylinder"``)."""
    return 1.0 + height / diameter


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _cylinder_compliance_factor_u(
    height: float, diameter: float
) -> float:  # pragma: no cover - compiled
    return cylinder_compliance_factor_scalar(height, diameter)


def cylinder_compliance_factor(height: ArrayLike, diameter: float) -> NDArray[np.float64]:
    """The cylinder's compliance factor 1 + h/Φ [1] of Sec. IV at heights h [m] for a column
    of diameter Φ [m] (> 0): the array form of :func:`cylinder_compliance_factor_scalar`."""
    if not diameter > 0.0:
        from tapgrowth.errors import DomainError

        raise DomainError(f"cylinder_compliance_factor: diameter = {diameter!r} m must be > 0")
    return _cylinder_compliance_factor_u(  # type: ignore[no-any-return]
        np.asarray(height, dtype=float), float(diameter)
    )


@numba.njit(cache=True, error_model="numpy")
def creep_compliance_scalar(t: float, compliance: float, relaxation_time: float) -> float:
    """Kelvin-Voigt creep function [m/N], Eq. 9, at one time t [s]:
    J(t) = J_0 [1 − exp(−t/τ_N)] for t ≥ 0, 0 before (and for a NaN t); 1 − exp(−x) as
    −expm1(−x), exact to round-off for t ≪ τ_N (array form :func:`creep_compliance`)."""
    if not t >= 0.0:
        return 0.0
    return compliance * -math.expm1(-t / relaxation_time)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _creep_compliance_u(
    t: float, compliance: float, relaxation_time: float
) -> float:  # pragma: no cover - compiled
    return creep_compliance_scalar(t, compliance, relaxation_time)


def creep_compliance(
    t: ArrayLike, compliance: float, relaxation_time: float
) -> NDArray[np.float64]:
    """Creep function J(t) = J_0 [1 − exp(−t/τ_N)] for t ≥ 0, 0 before [m/N], Eq. 9
    (a Kelvin-Voigt solid).  The array form of :func:`creep_compliance_scalar`."""
    return _creep_compliance_u(  # type: ignore[no-any-return]
        np.asarray(t, dtype=float), float(compliance), float(relaxation_time)
    )


@numba.njit(cache=True, error_model="numpy")
def sls_creep_compliance_scalar(
    t: float, glassy_compliance: float, equilibrium_compliance: float, relaxation_time: float
) -> float:
    """Standard linear solid creep [m/N] at one time t [s]:
    J(t) = J_g + (J_e − J_g)(1 − exp(−t/τ)) for t ≥ 0, 0 before (and for a NaN t)
    (array form :func:`sls_creep_compliance`, see there)."""
    if not t >= 0.0:
        return 0.0
    return glassy_compliance + (equilibrium_compliance - glassy_compliance) * -math.expm1(
        -t / relaxation_time
    )


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _sls_creep_compliance_u(
    t: float, glassy_compliance: float, equilibrium_compliance: float, relaxation_time: float
) -> float:  # pragma: no cover - compiled
    return sls_creep_compliance_scalar(
        t, glassy_compliance, equilibrium_compliance, relaxation_time
    )


def sls_creep_compliance(
    t: ArrayLike, glassy_compliance: float, equilibrium_compliance: float, relaxation_time: float
) -> NDArray[np.float64]:
    """Standard linear solid creep: J(t) = J_g + (J_e − J_g)(1 − exp(−t/τ)) for t ≥ 0 [m/N]
    (the standard linear solid of Zener, *Elasticity and Anelasticity of Metals*, 1948).

    J_g = 0 recovers Eq. 9 with J_0 = J_e.  The array form of
    :func:`sls_creep_compliance_scalar`.
    """
    return _sls_creep_compliance_u(  # type: ignore[no-any-return]
        np.asarray(t, dtype=float),
        float(glassy_compliance),
        float(equilibrium_compliance),
        float(relaxation_time),
    )


@numba.njit(cache=True, error_model="numpy")
def step_response_height_scalar(
    t: float, j0_fext: float, residence_fraction: float, relaxation_time: float
) -> float:
    """Eq. 11 at one time t [s]: the creep of Eq. 9 under the static force F_ext τ_res/T,
    h(t) = J_0 F_ext (τ_res/T) [1 − exp(−t/τ_N)] [m] (array form
    :func:`step_response_height`)."""
    return creep_compliance_scalar(t, j0_fext * residence_fraction, relaxation_time)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _step_response_height_u(
    t: float, j0_fext: float, residence_fraction: float, relaxation_time: float
) -> float:  # pragma: no cover - compiled
    return step_response_height_scalar(t, j0_fext, residence_fraction, relaxation_time)


def step_response_height(
    t: ArrayLike, j0_fext: float, residence_fraction: float, relaxation_time: float
) -> NDArray[np.float64]:
    """Height under a constant static force F_ext τ_res/T switched on at t = 0 [m], Eq. 11:

    h(t) = J_0 F_ext (τ_res/T) [1 − exp(−t/τ_N)].

    The array form of :func:`step_response_height_scalar`.
    """
    return _step_response_height_u(  # type: ignore[no-any-return]
        np.asarray(t, dtype=float),
        float(j0_fext),
        float(residence_fraction),
        float(relaxation_time),
    )


def hereditary_height(
    t: ArrayLike,
    force: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    creep: Callable[[NDArray[np.float64]], NDArray[np.float64]],
) -> NDArray[np.float64]:
    """Boltzmann superposition, Eq. 10: h(t) = ∫_{-∞}^t J(t − t') dF/dt'(t') dt' [m].

    Evaluated on the grid ``t`` (uniform, starting where F is still 0) as a discrete sum over the
    force increments, h(t_i) = Σ_{j≤i} J(t_i − t_j) ΔF_j; exact for a piecewise-constant force
    switched at the grid points.  A reference for the compiled models, not a fast path.
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(force(t), dtype=float)
    df = np.diff(f, prepend=0.0)
    lag = t[:, None] - t[None, :]
    kernel = np.where(lag >= 0, creep(np.clip(lag, 0, None)), 0.0)
    return kernel @ df
