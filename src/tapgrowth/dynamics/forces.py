"""Tip-sample force laws as compiled scalar functions, selected by an integer code.

The laws (see :class:`tapgrowth.dynamics.params.ContactModel`), for the gap d [any length
unit] and force on the tip positive upward (repulsive):

* ``vdw-dmt`` (code 0) and ``vdw-dmt-viscous`` (code 1):
  F = −c_vdw/d² for d > a0 (Eq. 4, c_vdw = HR/6);
  F = −c_vdw/a0² + c_hertz δ^{3/2} for d ≤ a0, δ = a0 − d (DMT, c_hertz = (4/3)E*√R).
* ``rectangular`` (code 2): F = −f_step for a0 < d ≤ d_c, 0 for d > d_c (the periodic
  rectangular force of Fig. 6 / Eq. 7 produced by the motion itself), and
  F = −f_step + c_hertz δ^{3/2} for d ≤ a0.
* the viscous contact term, for every law when c_visc > 0: F_visc = −b(d)·ḋ with
  b = c_visc √δ (c_visc = η√R), i.e. η √(Rδ) dδ/dt, opposing the indentation rate.

The coefficients are packed in a float64 array by :func:`force_coefficients`, in whatever
consistent units the caller uses (the integrator uses lengths in A_f and forces in k·A_f;
:func:`tip_sample_force` uses SI).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth.dynamics.params import FORCE_LAWS, ContactModel
from tapgrowth.params import Tip

__all__ = [
    "force_coefficients",
    "force_law_code",
    "tip_sample_force",
]

# indices of the packed coefficient array
I_VDW, I_A0, I_HERTZ, I_VISC, I_STEP, I_DC = 0, 1, 2, 3, 4, 5
N_COEF = 6


def force_law_code(name: str) -> int:
    """Integer code of a force law name (ValueError for an unknown one)."""
    try:
        return FORCE_LAWS[name]
    except KeyError:
        raise ValueError(f"force_law = {name!r}: must be one of {list(FORCE_LAWS)}") from None


def force_coefficients(
    contact: ContactModel,
    tip: Tip,
    length_scale: float = 1.0,
    force_scale: float = 1.0,
    rate_scale: float = 1.0,
) -> NDArray[np.float64]:
    """Pack the coefficients of the force law, scaled.

    With gap d = L·d̂, force F = F0·F̂ and time t = t̂/ω (``rate_scale`` = ω, so that
    ḋ = L ω d̂'):  c_vdw = HR/(6 F0 L²), a0/L, c_hertz = (4/3) E* √R L^{3/2}/F0,
    c_visc = η √R L^{3/2} ω / F0, f_step = F_ext/F0, d_c/L.  SI for the defaults.
    """
    L, F0, w = length_scale, force_scale, rate_scale
    c = np.zeros(N_COEF)
    R = tip.tip_radius
    c[I_VDW] = tip.hamaker_constant * R / (6.0 * F0 * L**2)
    c[I_A0] = tip.contact_distance / L
    c[I_HERTZ] = 4.0 / 3.0 * contact.effective_modulus * math.sqrt(R) * L**1.5 / F0
    c[I_VISC] = contact.contact_damping * math.sqrt(R) * L**1.5 * w / F0
    c[I_STEP] = contact.step_force_for(tip) / F0
    c[I_DC] = tip.cutoff_distance / L
    return c


@numba.njit(cache=True, error_model="numpy", inline="always")
def elastic_force(law: int, d: float, c: np.ndarray) -> tuple[float, float, float, float]:
    """Conservative force on the tip at gap d: (F, F_attractive, dF/dd, dF_attractive/dd).

    F_attractive is the attraction alone (the adhesion held at its contact value inside the
    contact); F − F_attractive is the Hertz repulsion.
    """
    a0 = c[I_A0]
    if law == 2:
        if d > c[I_DC]:
            fa = 0.0
        else:
            fa = -c[I_STEP]
        dfa = 0.0
    else:
        if d > a0:
            fa = -c[I_VDW] / (d * d)
            dfa = 2.0 * c[I_VDW] / (d * d * d)
        else:
            fa = -c[I_VDW] / (a0 * a0)
            dfa = 0.0
    if d < a0:
        delta = a0 - d
        sd = math.sqrt(delta)
        return fa + c[I_HERTZ] * delta * sd, fa, dfa - 1.5 * c[I_HERTZ] * sd, dfa
    return fa, fa, dfa, dfa


@numba.njit(cache=True, error_model="numpy", inline="always")
def viscous_coefficient(d: float, c: np.ndarray) -> float:
    """b(d) = c_visc √δ for d < a0, else 0: the viscous contact force is −b·ḋ."""
    a0 = c[I_A0]
    if d < a0 and c[I_VISC] > 0.0:
        return c[I_VISC] * math.sqrt(a0 - d)
    return 0.0


@numba.njit(cache=True, error_model="numpy")
def _force_array(law: int, d: np.ndarray, ddot: np.ndarray, c: np.ndarray) -> np.ndarray:
    out = np.empty(d.size)
    for i in range(d.size):
        f, _, _, _ = elastic_force(law, d[i], c)
        out[i] = f - viscous_coefficient(d[i], c) * ddot[i]
    return out


def tip_sample_force(
    gap: ArrayLike,
    contact: ContactModel | None = None,
    tip: Tip | None = None,
    gap_rate: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    """Force on the tip [N] (positive = repulsive, upward) at gap d [m] and gap rate ḋ [m/s]
    with the compiled force law of ``contact`` (see the module docstring for the formulas)."""
    contact = ContactModel() if contact is None else contact
    tip = Tip() if tip is None else tip
    d = np.asarray(gap, dtype=float)
    dd = np.broadcast_to(np.asarray(gap_rate, dtype=float), d.shape)
    c = force_coefficients(contact, tip)
    out = _force_array(
        force_law_code(contact.force_law),
        np.ascontiguousarray(d.ravel()),
        np.ascontiguousarray(dd.ravel()),
        c,
    )
    return out.reshape(d.shape)
