"""Residence of the tip near the surface (Eqs. 6, 12, 15) and the rectangular force (Eq. 7).

The tip moves as A cos(ωt) about its rest position, its lowest point at t = 0 (mod T).  It is
'near the surface' while its distance above its lowest point, plus any extra gap s between
that point and the sample, is at most d_c:  A [1 − cos ωt] + s ≤ d_c.  The residence time is
the full width of that window, centred on the closest approach:

    τ_res / T = (1/π) arccos(1 − (d_c − s)/A)              (Eq. 6, s = 0;  Eq. 12, A = A_f − z)

It is 0 for s ≥ d_c and has no value for (d_c − s)/A > 2: then the tip never leaves the
d_c-layer (the 'collapse' of the growth models).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth._jit import numba
from tapgrowth.errors import DomainError

__all__ = [
    "fourier_coefficients",
    "fourier_coefficients_printed",
    "fourier_series",
    "linear_static_height",
    "linear_static_height_scalar",
    "rectangular_pulse",
    "residence_fraction",
    "residence_fraction_linear",
    "residence_fraction_linear_scalar",
    "residence_fraction_scalar",
]


_TWO_OVER_PI = 2.0 / math.pi


@numba.njit(cache=True)
def residence_fraction_scalar(amplitude: float, cutoff: float, offset: float) -> float:
    """Compiled Eq. 6/12 for one point; returns 1.0 past the collapse, 0.0 beyond the cutoff.

    Callers detect the collapse themselves with ``cutoff - offset >= 2 * amplitude``.
    """
    reach = cutoff - offset
    if reach <= 0.0:
        return 0.0
    u = reach / (2.0 * amplitude)
    if u >= 1.0:
        return 1.0
    # arccos(1 - 2u) = 2 arcsin(sqrt(u)): no cancellation in 1 - d_c/A for A >> d_c, and faster
    return _TWO_OVER_PI * math.asin(math.sqrt(u))


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _residence_fraction_u(
    amplitude: float, cutoff: float, offset: float
) -> float:  # pragma: no cover - compiled
    return residence_fraction_scalar(amplitude, cutoff, offset)


def residence_fraction(
    amplitude: ArrayLike, cutoff_distance: float, offset: ArrayLike = 0.0, *, clip: bool = False
) -> NDArray[np.float64]:
    """τ_res/T (Eqs. 6 and 12): (1/π) arccos(1 − (d_c − s)/A), in [0, 1].

    ``amplitude`` A [m] (A_f in Eq. 6, A_f − z_{k−1} in Eq. 12), ``cutoff_distance`` d_c [m],
    ``offset`` s ≥ 0 [m] an extra gap below the lowest point of the tip (0 in the paper).
    Raises :class:`DomainError` where A ≤ (d_c − s)/2 (the arccos has no value: the tip stays
    within d_c for the whole cycle) unless ``clip``, which returns 1 there.  The array form of
    :func:`residence_fraction_scalar`.
    """
    a = np.asarray(amplitude, dtype=float)
    s = np.asarray(offset, dtype=float)
    if np.any(a <= 0):
        raise DomainError("residence_fraction: amplitude must be > 0")
    reach = cutoff_distance - s
    u = reach / (2.0 * a)
    if not clip and np.any(u > 1.0):
        bad = float(np.atleast_1d(a * np.ones_like(u))[np.argmax(np.atleast_1d(u))])
        raise DomainError(
            f"residence_fraction: amplitude {bad:.4g} m < (d_c − s)/2: arccos(1 − d_c/A) has no "
            "value, the tip stays within d_c for the whole cycle (collapse)"
        )
    return _residence_fraction_u(a, float(cutoff_distance), s)  # type: ignore[no-any-return]


@numba.njit(cache=True)
def residence_fraction_linear_scalar(z: float, free_amplitude: float, cutoff: float) -> float:
    """First-order expansion of Eq. 12 in z/A_f, Eq. 15 (and A2):

    τ_res/T ≈ (1/π) sqrt(2 d_c/A_f) (1 + z/(2A_f)),

    valid for d_c ≪ A_f and |z| ≪ A_f; the next terms are O((d_c/A_f)^{3/2}) (the x/12 of
    arccos(1 − x) = sqrt(2x)(1 + x/12 + ...)) and O(z²/A_f²).  Eq. 15 prints '2d' for 2d_c.

    J_0 F_ext times this at z = 0 is the P of :func:`linear_static_height_scalar`, which rounds
    in another order (see there why both are kept).
    """
    return math.sqrt(2.0 * cutoff / free_amplitude) / math.pi * (1.0 + z / (2.0 * free_amplitude))


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _residence_fraction_linear_u(
    z: float, free_amplitude: float, cutoff: float
) -> float:  # pragma: no cover - compiled
    return residence_fraction_linear_scalar(z, free_amplitude, cutoff)


def residence_fraction_linear(
    z: ArrayLike, free_amplitude: float, cutoff_distance: float
) -> NDArray[np.float64]:
    """Eq. 15, the array form of :func:`residence_fraction_linear_scalar` (see there)."""
    return _residence_fraction_linear_u(  # type: ignore[no-any-return]
        np.asarray(z, dtype=float), float(free_amplitude), float(cutoff_distance)
    )


@numba.njit(cache=True, error_model="numpy")
def linear_static_height_scalar(free_amplitude: float, j0_fext: float, cutoff: float) -> float:
    """P = J_0 F_ext (1/π) sqrt(2 d_c/A_f) [m]: the height of Eq. 16 for t ≫ τ_N, the static
    source J_0 F_ext τ_res/T with the τ_res/T of Eq. 15 at z = 0, and the P of the Appendix
    (Eqs. A6-A9).  At A_f = 1 m it is the first fit parameter of Fig. 11(a),
    p = (J_0 F_ext/π) sqrt(2 d_c) [m^1.5] (P = p/sqrt(A_f)).  Array form
    :func:`linear_static_height`.

    Evaluated as (J_0 F_ext/π)·sqrt(2d_c/A_f), the order the linearized model has always used;
    J_0 F_ext times :func:`residence_fraction_linear_scalar` at z = 0 rounds as
    J_0 F_ext·(sqrt(2d_c/A_f)/π), which can differ in the last bit, so the two are kept (each
    keeps its callers' bits: the linearized solution here, the growth models' source there) and
    tests/physics/test_scalar_forms.py checks that they agree to 1e-15.
    """
    return j0_fext / math.pi * math.sqrt(2.0 * cutoff / free_amplitude)


@numba.vectorize(cache=True)  # type: ignore[untyped-decorator, no-untyped-call]
def _linear_static_height_u(
    free_amplitude: float, j0_fext: float, cutoff: float
) -> float:  # pragma: no cover - compiled
    return linear_static_height_scalar(free_amplitude, j0_fext, cutoff)


def linear_static_height(
    free_amplitude: ArrayLike, j0_fext: float, cutoff_distance: float
) -> NDArray[np.float64]:
    """P = J_0 F_ext (1/π) sqrt(2 d_c/A_f) [m] (Eq. 16 for t ≫ τ_N; the Appendix's P): the
    array form of :func:`linear_static_height_scalar` (see there)."""
    return _linear_static_height_u(  # type: ignore[no-any-return]
        np.asarray(free_amplitude, dtype=float), float(j0_fext), float(cutoff_distance)
    )


def rectangular_pulse(t: ArrayLike, period: float, residence_time: float) -> NDArray[np.float64]:
    """The periodic rectangular function of Fig. 6(a): 1 within τ_res/2 of each closest
    approach (t = 0 mod T), 0 elsewhere."""
    t = np.asarray(t, dtype=float)
    phase = np.mod(t + period / 2.0, period) - period / 2.0
    result: NDArray[np.float64] = (np.abs(phase) <= residence_time / 2.0).astype(float)
    return result


def fourier_coefficients(residence_fraction: float, n_terms: int) -> NDArray[np.float64]:
    """Cosine coefficients [c_0, c_1, ..., c_N] of the rectangular pulse centred on the
    closest approach (what Eq. 7 should read):

    f(t) = τ_res/T + Σ_{n≥1} (2/(π n)) sin(n ω τ_res / 2) cos(n ω t).

    The pulse is even in t, so it has no sine terms.
    """
    n = np.arange(1, n_terms + 1)
    c = np.empty(n_terms + 1)
    c[0] = residence_fraction
    c[1:] = 2.0 / (np.pi * n) * np.sin(n * np.pi * residence_fraction)
    return c


def fourier_coefficients_printed(residence_fraction: float, n_terms: int) -> NDArray[np.float64]:
    """The cosine coefficients of Eq. 7 as printed: (1/(π n)) sin(n ω τ_res).

    They are the cosine half of a pulse on [0, τ_res] (not centred), whose sine terms
    (1/(π n))(1 − cos n ω τ_res) sin(n ω t) the paper drops; the printed series therefore does
    not converge to the rectangular pulse (see docs/paper-notes.md, test_residence.py).
    """
    n = np.arange(1, n_terms + 1)
    c = np.empty(n_terms + 1)
    c[0] = residence_fraction
    c[1:] = 1.0 / (np.pi * n) * np.sin(2.0 * n * np.pi * residence_fraction)
    return c


def fourier_series(t: ArrayLike, period: float, coefficients: ArrayLike) -> NDArray[np.float64]:
    """Evaluate c_0 + Σ c_n cos(2π n t / T) (Eq. 7 with the given coefficients)."""
    t = np.asarray(t, dtype=float)
    c = np.asarray(coefficients, dtype=float)
    n = np.arange(1, c.size)
    out = np.full(t.shape, c[0])
    if n.size:
        out = out + np.cos(2 * np.pi * np.multiply.outer(t, n) / period) @ c[1:]
    return out
