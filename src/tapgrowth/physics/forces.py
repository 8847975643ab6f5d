"""Tip-sample forces: van der Waals (Eqs. 4-5), its exact cycle average, DMT and JKR contacts,
and the Derjaguin sphere-sphere correction of Sec. IV.

Sign convention: the functions of the paper return the *magnitude* of the attractive force
(Eq. 4 is written positive); :func:`dmt_contact_force` returns the repulsive contact force.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth._jit import numba

__all__ = [
    "cycle_average_force",
    "cycle_average_force_scalar",
    "derjaguin_factor",
    "derjaguin_factor_linear",
    "derjaguin_factor_linear_scalar",
    "derjaguin_factor_scalar",
    "dmt_contact_force",
    "dmt_contact_force_scalar",
    "hertz_force_prescaled_scalar",
    "jkr_adhesion_derivative_prescaled_scalar",
    "jkr_adhesion_prescaled_scalar",
    "jkr_indentation",
    "jkr_indentation_derivative_prescaled_scalar",
    "jkr_indentation_prescaled_scalar",
    "jkr_indentation_scalar",
    "jkr_load",
    "jkr_load_derivative_prescaled_scalar",
    "jkr_load_prescaled_scalar",
    "jkr_load_scalar",
    "vdw_force",
    "vdw_force_derivative_prescaled_scalar",
    "vdw_force_prescaled_scalar",
    "vdw_force_scalar",
    "vdw_force_time",
    "vdw_force_time_scalar",
]


@numba.njit(cache=True, error_model="numpy")
def vdw_force_prescaled_scalar(distance: float, coefficient: float, divisor: float) -> float:
    """Sphere-plane van der Waals attraction, Eq. 4, with its coefficient given:
    F = c / (n d²) (a magnitude; the attraction points toward the sample).

    In SI, c = H R [J m] and n = 6 (:func:`vdw_force_scalar`); a caller that packs the whole
    prefactor c = HR/(6 F0 L²) in its own units passes n = 1, and n·d² = d² exactly; c may
    carry a sign (the time-domain force law, :func:`tapgrowth.dynamics.forces.tip_force`,
    passes −c for the force on the tip, upward positive).  The one place Eq. 4 is written:
    both spellings keep the operation order (and so the bits) of H R/(6 d²) and of c/d².
    """
    return coefficient / (divisor * (distance * distance))


@numba.njit(cache=True, error_model="numpy")
def vdw_force_derivative_prescaled_scalar(
    distance: float, coefficient: float, divisor: float
) -> float:
    """d/dd of Eq. 4 in the form of :func:`vdw_force_prescaled_scalar`: −2c/(n d³)
    (the magnitude of the attraction decreases with the gap)."""
    return -2.0 * coefficient / (divisor * (distance * distance * distance))


@numba.njit(cache=True, error_model="numpy")
def vdw_force_scalar(distance: float, hamaker_constant: float, tip_radius: float) -> float:
    """Sphere-plane van der Waals attraction [N], Eq. 4: F = H R / (6 d²) for one gap d [m]
    (:func:`vdw_force_prescaled_scalar` with c = HR, n = 6; array form :func:`vdw_force`)."""
    return vdw_force_prescaled_scalar(distance, hamaker_constant * tip_radius, 6.0)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _vdw_force_u(
    distance: float, hamaker_constant: float, tip_radius: float
) -> float:  # pragma: no cover - compiled
    return vdw_force_scalar(distance, hamaker_constant, tip_radius)


def vdw_force(
    distance: ArrayLike, hamaker_constant: float, tip_radius: float
) -> NDArray[np.float64]:
    """Sphere-plane van der Waals attraction [N], Eq. 4: F = H R / (6 d²).

    With H = 5e-20 J and R = 10 nm: 3.06 nN at d = 0.165 nm and 0.083 nN at 1 nm (the paper:
    'between 0.1 and 3 nN').  The array form of :func:`vdw_force_scalar`.
    """
    d = np.asarray(distance, dtype=float)
    if np.any(d <= 0):
        from tapgrowth.errors import DomainError

        raise DomainError("vdw_force: distance must be > 0 (the tip would be in the sample)")
    return _vdw_force_u(d, float(hamaker_constant), float(tip_radius))  # type: ignore[no-any-return]


@numba.njit(cache=True, error_model="numpy")
def vdw_force_time_scalar(
    t: float,
    amplitude: float,
    angular_frequency: float,
    hamaker_constant: float,
    tip_radius: float,
    contact_distance: float,
    offset: float,
) -> float:
    """Eq. 5 at one time t [s]: Eq. 4 at the gap d(t) = A + a_0 + s − A cos(ωt) [N]
    (array form :func:`vdw_force_time`)."""
    d = amplitude + contact_distance + offset - amplitude * math.cos(angular_frequency * t)
    return vdw_force_scalar(d, hamaker_constant, tip_radius)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _vdw_force_time_u(
    t: float,
    amplitude: float,
    angular_frequency: float,
    hamaker_constant: float,
    tip_radius: float,
    contact_distance: float,
    offset: float,
) -> float:  # pragma: no cover - compiled
    return vdw_force_time_scalar(
        t, amplitude, angular_frequency, hamaker_constant, tip_radius, contact_distance, offset
    )


def vdw_force_time(
    t: ArrayLike,
    amplitude: float,
    angular_frequency: float,
    hamaker_constant: float,
    tip_radius: float,
    contact_distance: float = 0.165e-9,
    offset: float = 0.0,
) -> NDArray[np.float64]:
    """Time dependence of the force on the sample [N], Eq. 5.

    F(t) = H R / (6 [A + a_0 + s − A cos(ωt)]²)

    with the closest approach at t = 0 (mod T), a_0 the contact distance and s ≥ 0 an extra gap
    (zero in the paper; used once the sample has retracted below its start).  The array form
    of :func:`vdw_force_time_scalar`.
    """
    return _vdw_force_time_u(  # type: ignore[no-any-return]
        np.asarray(t, dtype=float),
        float(amplitude),
        float(angular_frequency),
        float(hamaker_constant),
        float(tip_radius),
        float(contact_distance),
        np.asarray(offset, dtype=float),
    )


@numba.njit(cache=True)
def cycle_average_force_scalar(
    amplitude: float,
    hamaker_constant: float,
    tip_radius: float,
    contact_distance: float,
    offset: float,
) -> float:
    """Exact cycle average of Eq. 5 [N], (H R / 6) c / (c² − A²)^{3/2} with c = A + a_0 + s
    (derivation in :func:`cycle_average_force`, its array form)."""
    c = amplitude + contact_distance + offset
    g = contact_distance + offset
    # c^2 - A^2 = g (g + 2A), written so that it never cancels.
    return float(hamaker_constant * tip_radius / 6.0 * c / (g * (g + 2.0 * amplitude)) ** 1.5)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _cycle_average_force_u(
    amplitude: float,
    hamaker_constant: float,
    tip_radius: float,
    contact_distance: float,
    offset: float,
) -> float:  # pragma: no cover - compiled
    return cycle_average_force_scalar(
        amplitude, hamaker_constant, tip_radius, contact_distance, offset
    )


def cycle_average_force(
    amplitude: ArrayLike,
    hamaker_constant: float,
    tip_radius: float,
    contact_distance: float = 0.165e-9,
    offset: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    """Exact time average over one period of the force of Eq. 5 [N].

    <F> = (1/T) ∫_0^T H R / (6 [c − A cos ωt]²) dt = (H R / 6) · c / (c² − A²)^{3/2},
    c = A + a_0 + s,

    from ∫_0^{2π} dθ/(c − A cos θ)² = 2π c/(c² − A²)^{3/2} (c > A).  This is what the paper's
    rectangular pulse F_ext τ_res/T (Eq. 7) approximates; the test compares it with quadrature.
    The array form of :func:`cycle_average_force_scalar`.
    """
    a = np.asarray(amplitude, dtype=float)
    s = np.asarray(offset, dtype=float)
    return _cycle_average_force_u(  # type: ignore[no-any-return]
        a, float(hamaker_constant), float(tip_radius), float(contact_distance), s
    )


@numba.njit(cache=True, error_model="numpy")
def hertz_force_prescaled_scalar(indentation: float, coefficient: float) -> float:
    """Hertz repulsion of a sphere, c δ^{3/2} with c = (4/3) E* √R (Hertz; Johnson, *Contact
    Mechanics*, Eq. 4.23), evaluated as (c δ) √δ for δ ≥ 0: the repulsive part of the DMT
    contact in the time-domain force law (:func:`tapgrowth.dynamics.forces.tip_force`, c in
    its units).

    A second spelling of the Hertz term of :func:`dmt_contact_force_scalar`, which evaluates
    c·δ**1.5 (libm's pow) as the array form :func:`dmt_contact_force` always has: the two
    orders round differently (a few ulp), and each keeps the bits of its callers (the
    time-domain trajectories of ``tapgrowth reproduce`` and the SI function);
    tests/physics/test_scalar_forms.py checks that they agree to 1e-15.
    """
    return coefficient * indentation * math.sqrt(indentation)


@numba.njit(cache=True, error_model="numpy")
def dmt_contact_force_scalar(
    indentation: float,
    effective_modulus: float,
    tip_radius: float,
    hamaker_constant: float,
    contact_distance: float,
) -> float:
    """DMT contact force [N] at one indentation δ [m] (negative δ counts as 0): the Hertz
    repulsion (4/3) E* √R δ^{3/2} minus the adhesion held at its contact value, Eq. 4 at a_0
    (array form :func:`dmt_contact_force`; the kernel's spelling of the Hertz term is
    :func:`hertz_force_prescaled_scalar`, see there why there are two).  The adhesion is
    :func:`vdw_force_scalar` at a_0, so it equals Eq. 4 there to the bit (H R/(6 a_0·a_0);
    the array form computed a_0² with libm's pow before, which differs from a_0·a_0 in the
    last bit for about 0.1 % of contact distances)."""
    delta = 0.0 if indentation < 0.0 else indentation
    d15: float = delta**1.5
    return 4.0 / 3.0 * effective_modulus * math.sqrt(tip_radius) * d15 - vdw_force_scalar(
        contact_distance, hamaker_constant, tip_radius
    )


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _dmt_contact_force_u(
    indentation: float,
    effective_modulus: float,
    tip_radius: float,
    hamaker_constant: float,
    contact_distance: float,
) -> float:  # pragma: no cover - compiled
    return dmt_contact_force_scalar(
        indentation, effective_modulus, tip_radius, hamaker_constant, contact_distance
    )


def dmt_contact_force(
    indentation: ArrayLike,
    effective_modulus: float,
    tip_radius: float,
    hamaker_constant: float,
    contact_distance: float,
) -> NDArray[np.float64]:
    """DMT contact force [N], positive = repulsive, for indentation δ = a_0 − d ≥ 0.

    F = (4/3) E* sqrt(R) δ^{3/2} − H R / (6 a_0²): Hertz repulsion plus the adhesion force held
    at its contact value (Derjaguin, Muller, Toporov, J. Colloid Interface Sci. 53, 314
    (1975)).  Continuous with −Eq. 4 at δ = 0.  The array form of
    :func:`dmt_contact_force_scalar`.
    """
    return _dmt_contact_force_u(  # type: ignore[no-any-return]
        np.asarray(indentation, dtype=float),
        float(effective_modulus),
        float(tip_radius),
        float(hamaker_constant),
        float(contact_distance),
    )


@numba.njit(cache=True, error_model="numpy", inline="always")
def jkr_adhesion_prescaled_scalar(contact_radius: float, adhesion: float) -> float:
    """The adhesive term of the JKR load, −c a^{3/2} with c = sqrt(6π W K) (K = (4/3)E*),
    evaluated as −c (a √a): the attractive part of :func:`jkr_load_prescaled_scalar` (Johnson,
    Kendall, Roberts, Proc. R. Soc. Lond. A 324, 301 (1971); Maugis, *Contact, Adhesion and
    Rupture of Elastic Solids*, Springer 2000, Eq. 4.147), c in the caller's units."""
    return -adhesion * (contact_radius * math.sqrt(contact_radius))


@numba.njit(cache=True, error_model="numpy", inline="always")
def jkr_load_prescaled_scalar(contact_radius: float, stiffness: float, adhesion: float) -> float:
    """The JKR load at contact radius a: F = k a³ − c a^{3/2} with k = K/R, c = sqrt(6π W K),
    K = (4/3)E* (JKR 1971; Maugis 2000, Eq. 4.147), k and c in the caller's units: the
    time-domain law :func:`tapgrowth.dynamics.forces.tip_force` passes its scaled
    coefficients, the SI :func:`jkr_load_scalar` K/R and sqrt(6πWK).  The one place the JKR
    load is written; F is minimal, −(3/2)πWR (the pull-off force), at a³ = (3/2)πWR²/K."""
    return stiffness * (contact_radius * contact_radius * contact_radius) + (
        jkr_adhesion_prescaled_scalar(contact_radius, adhesion)
    )


@numba.njit(cache=True, error_model="numpy")
def jkr_indentation_prescaled_scalar(
    contact_radius: float, tip_radius: float, adhesion_length: float
) -> float:
    """The JKR indentation at contact radius a: δ = a²/R − c₃ √a, given c₃R as
    ``adhesion_length`` [length^1.5] with c₃ = (2/3) sqrt(6πW/K) = sqrt(2πW/E*) (JKR 1971;
    Maugis 2000, Eq. 4.148), in the caller's units, evaluated as a·a/R − (c₃R)/R·√a.  The
    time-domain law inverts it (Newton on s = √a of s⁴ − c₃R s − Rδ = 0, in
    :func:`tapgrowth.dynamics.forces.tip_force`) and locates the end of its stable branch
    with it (:func:`tapgrowth.dynamics.forces.force_coefficients`)."""
    return contact_radius * contact_radius / tip_radius - adhesion_length / tip_radius * math.sqrt(
        contact_radius
    )


@numba.njit(cache=True, error_model="numpy", inline="always")
def jkr_adhesion_derivative_prescaled_scalar(contact_radius: float, adhesion: float) -> float:
    """d/da of :func:`jkr_adhesion_prescaled_scalar`: −(3/2) c √a."""
    return -1.5 * adhesion * math.sqrt(contact_radius)


@numba.njit(cache=True, error_model="numpy", inline="always")
def jkr_load_derivative_prescaled_scalar(
    contact_radius: float, stiffness: float, adhesion: float
) -> float:
    """d/da of :func:`jkr_load_prescaled_scalar`: dF/da = 3k a² − (3/2) c √a (the time-domain
    law's dF/dd = −(dF/da)/(dδ/da), for the Newton solve of the glassy surface)."""
    return 3.0 * stiffness * (contact_radius * contact_radius) + (
        jkr_adhesion_derivative_prescaled_scalar(contact_radius, adhesion)
    )


@numba.njit(cache=True, error_model="numpy", inline="always")
def jkr_indentation_derivative_prescaled_scalar(
    contact_radius: float, tip_radius: float, adhesion_length: float
) -> float:
    """d/da of :func:`jkr_indentation_prescaled_scalar`: dδ/da = 2a/R − (c₃R)/(2R√a), zero at
    the end of the stable branch, a³ = πWR²/(6K) (positive on the branch)."""
    return 2.0 * contact_radius / tip_radius - 0.5 * adhesion_length / (
        tip_radius * math.sqrt(contact_radius)
    )


@numba.njit(cache=True, error_model="numpy")
def jkr_load_scalar(
    contact_radius: float, effective_modulus: float, tip_radius: float, work_of_adhesion: float
) -> float:
    """The JKR load [N] at contact radius a [m] (E* [Pa], R [m], W [J/m²]):
    F = K a³/R − sqrt(6πWKa³), K = (4/3)E* (:func:`jkr_load_prescaled_scalar` with k = K/R,
    c = sqrt(6πWK); array form :func:`jkr_load`)."""
    k = 4.0 / 3.0 * effective_modulus
    return jkr_load_prescaled_scalar(
        contact_radius, k / tip_radius, math.sqrt(6.0 * math.pi * work_of_adhesion * k)
    )


@numba.njit(cache=True, error_model="numpy")
def jkr_indentation_scalar(
    contact_radius: float, effective_modulus: float, tip_radius: float, work_of_adhesion: float
) -> float:
    """The JKR indentation [m] at contact radius a [m]: δ = a²/R − (2/3) sqrt(6πWa/K),
    K = (4/3)E* (= a²/R − sqrt(2πWa/E*); :func:`jkr_indentation_prescaled_scalar` with
    c₃R = (2/3) sqrt(6πW/K) R; array form :func:`jkr_indentation`)."""
    k = 4.0 / 3.0 * effective_modulus
    cr = 2.0 / 3.0 * math.sqrt(6.0 * math.pi * work_of_adhesion / k) * tip_radius
    return jkr_indentation_prescaled_scalar(contact_radius, tip_radius, cr)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _jkr_load_u(
    contact_radius: float, effective_modulus: float, tip_radius: float, work_of_adhesion: float
) -> float:  # pragma: no cover - compiled
    return jkr_load_scalar(contact_radius, effective_modulus, tip_radius, work_of_adhesion)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _jkr_indentation_u(
    contact_radius: float, effective_modulus: float, tip_radius: float, work_of_adhesion: float
) -> float:  # pragma: no cover - compiled
    return jkr_indentation_scalar(contact_radius, effective_modulus, tip_radius, work_of_adhesion)


def _jkr_checked(contact_radius: ArrayLike, effective_modulus: float, tip_radius: float) -> Any:
    a = np.asarray(contact_radius, dtype=float)
    if np.any(a < 0.0) or not effective_modulus > 0.0 or not tip_radius > 0.0:
        from tapgrowth.errors import DomainError

        raise DomainError(
            "jkr: the contact radius must be >= 0 and E*, R > 0 "
            f"(got E* = {effective_modulus!r} Pa, R = {tip_radius!r} m)"
        )
    return a


def jkr_load(
    contact_radius: ArrayLike, effective_modulus: float, tip_radius: float, work_of_adhesion: float
) -> NDArray[np.float64]:
    """The JKR load [N] at contact radius a ≥ 0 [m]: F = K a³/R − sqrt(6πWKa³), K = (4/3)E*
    (Johnson, Kendall, Roberts 1971; Maugis 2000, Eq. 4.147); W = 0 gives Hertz, K a³/R.
    The array form of :func:`jkr_load_scalar`."""
    a = _jkr_checked(contact_radius, effective_modulus, tip_radius)
    return _jkr_load_u(  # type: ignore[no-any-return]
        a, float(effective_modulus), float(tip_radius), float(work_of_adhesion)
    )


def jkr_indentation(
    contact_radius: ArrayLike, effective_modulus: float, tip_radius: float, work_of_adhesion: float
) -> NDArray[np.float64]:
    """The JKR indentation [m] at contact radius a ≥ 0 [m]: δ = a²/R − (2/3) sqrt(6πWa/K),
    K = (4/3)E* (Maugis 2000, Eq. 4.148); W = 0 gives Hertz, a²/R.  The array form of
    :func:`jkr_indentation_scalar`."""
    a = _jkr_checked(contact_radius, effective_modulus, tip_radius)
    return _jkr_indentation_u(  # type: ignore[no-any-return]
        a, float(effective_modulus), float(tip_radius), float(work_of_adhesion)
    )


@numba.njit(cache=True)
def derjaguin_factor_scalar(height: float, tip_radius: float, diameter: float) -> float:
    """Sphere-sphere over sphere-plane force ratio R_p/(R + R_p) for a protuberance of height h
    whose spherical cap of base diameter Φ has R_p = (Φ²/4 + h²)/(2h), under a tip of radius
    R (Sec. IV, Derjaguin); 1 for h ≤ 0 (a flat surface) or R ≤ 0.

    Also 1, the flat-surface limit, where R_p > 1e300 m: R + R_p rounds to R_p there (for any
    R below 1e284 m), so the ratio is 1 exactly, and R_p itself would overflow for the
    smallest subnormal heights (h ~ 1e-323 m with Φ ≳ 85 nm gave inf/inf = NaN, and the
    array form an overflow warning)."""
    if tip_radius <= 0.0 or height <= 0.0:
        return 1.0
    num = diameter * diameter / 4.0 + height * height
    two_h = 2.0 * height
    if num > two_h * 1e300:
        return 1.0
    rp = num / two_h
    return rp / (tip_radius + rp)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _derjaguin_factor_u(
    height: float, tip_radius: float, diameter: float
) -> float:  # pragma: no cover - compiled
    return derjaguin_factor_scalar(height, tip_radius, diameter)


def derjaguin_factor(
    height: ArrayLike, tip_radius: float, diameter: float | None = None
) -> NDArray[np.float64]:
    """Sphere-sphere over sphere-plane force ratio for a protuberance of height h (Sec. IV).

    Derjaguin: F = H R_eff/(6d²), R_eff = R R_p/(R + R_p) with R_p the radius of curvature of
    the protuberance's cap.  A spherical cap of base diameter Φ (default 2R, Sec. IV) and
    height h has R_p = (Φ²/4 + h²)/(2h), so the ratio R_p/(R + R_p) is 1 for a flat surface
    (h → 0) and 1/2 for a hemisphere of radius R (h = Φ/2 = R): 'half that given by Eq. 4'.
    The array form of :func:`derjaguin_factor_scalar`.
    """
    h = np.asarray(height, dtype=float)
    phi = 2.0 * tip_radius if diameter is None else diameter
    return _derjaguin_factor_u(h, float(tip_radius), float(phi))  # type: ignore[no-any-return]


@numba.njit(cache=True)
def derjaguin_factor_linear_scalar(height: float, tip_radius: float, diameter: float) -> float:
    """First-order expansion of :func:`derjaguin_factor_scalar` in h/R: 1 − 8 R h / Φ²
    (1 − 2h/R for Φ = 2R), the 'expansion in terms of h/R' of Sec. IV."""
    return 1.0 - 8.0 * tip_radius * height / (diameter * diameter)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _derjaguin_factor_linear_u(
    height: float, tip_radius: float, diameter: float
) -> float:  # pragma: no cover - compiled
    return derjaguin_factor_linear_scalar(height, tip_radius, diameter)


def derjaguin_factor_linear(
    height: ArrayLike, tip_radius: float, diameter: float | None = None
) -> NDArray[np.float64]:
    """First-order expansion of :func:`derjaguin_factor` in h/R: 1 − 8 R h / Φ² (1 − 2h/R
    for Φ = 2R), the 'expansion in terms of h/R' of Sec. IV (array form of
    :func:`derjaguin_factor_linear_scalar`)."""
    h = np.asarray(height, dtype=float)
    phi = 2.0 * tip_radius if diameter is None else diameter
    return _derjaguin_factor_linear_u(  # type: ignore[no-any-return]
        h, float(tip_radius), float(phi)
    )
