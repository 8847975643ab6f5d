"""The tip-sample force laws: one compiled function, :func:`tip_force`, for every caller.

The time loop (:mod:`tapgrowth.dynamics.integrator`, every scheme and surface), the Newton solve
of the standard linear solid and the SI function :func:`tip_sample_force` all evaluate the law
through :func:`tip_force`; a new law is a branch there, an entry of
:data:`tapgrowth.dynamics.params.FORCE_LAWS` and its coefficients in :class:`ForceParams` (see
docs/development.md, "Adding a force law").

The laws (see :class:`tapgrowth.dynamics.params.ContactModel`), for the gap d [any length
unit] and force on the tip positive upward (repulsive), δ = a0 − d:

* ``vdw-dmt`` and ``vdw-dmt-viscous`` (compiled law :data:`LAW_DMT`):
  F = −c_vdw/d² for d > a0 (Eq. 4, c_vdw = HR/6);
  F = −c_vdw/a0² + c_hertz δ^{3/2} for d ≤ a0 (DMT, c_hertz = (4/3)E*√R).
* ``rectangular`` (:data:`LAW_RECT`): F = −f_step for a0 < d ≤ d_c, 0 for d > d_c (the
  periodic rectangular force of Fig. 6 / Eq. 7 produced by the motion itself), and
  F = −f_step + c_hertz δ^{3/2} for d ≤ a0.
* ``jkr`` (:data:`LAW_JKR`): Johnson-Kendall-Roberts contact with the hysteresis of the neck.
  Out of contact F = −c_vdw/d² (Eq. 4).  The contact forms when d reaches a0 on approach and
  then follows the JKR relation between load F, indentation δ and contact radius a
  (Johnson, Kendall, Roberts, Proc. R. Soc. Lond. A 324, 301 (1971); Maugis, *Contact,
  Adhesion and Rupture of Elastic Solids*, Springer 2000, Eqs. 4.147-4.148), K = (4/3)E*:

      F = K a³/R − sqrt(6π W K a³),        δ = a²/R − (2/3) sqrt(6π W a/K)
                                              (= a²/R − sqrt(2π W a/E*)),

  on its stable branch (the larger a at given δ, dδ/da > 0).  On retraction the neck holds for
  δ < 0 down to the end of that branch, dδ/da = 0 at a³ = πWR²/(6K), where it breaks
  (F = −(5/6)πWR there, the fixed-grips instability); the force passes through its minimum
  −(3/2)πWR (the JKR pull-off force, a³ = (3/2)πWR²/K) on the way.  Whether the tip is in
  contact in the band a0 < d ≤ a0 − δ_break is the state ``in_contact`` carried by the
  integrator (as dForce 2.0 does: Guzman, Garcia, Garcia, Beilstein J. Nanotechnol. 6, 369
  (2015)).  a(δ) is solved by Newton on s = √a (:func:`_jkr_radius`).
* the viscous contact term, for every law when c_visc > 0: F_visc = −b(d)·ḋ with
  b = c_visc √δ (c_visc = η√R) for δ > 0, i.e. η √(Rδ) dδ/dt, opposing the indentation rate.

The coefficients are packed in a :class:`ForceParams` named tuple by :func:`force_coefficients`,
in whatever consistent units the caller uses (the integrator uses lengths in A_f and forces in
k·A_f; :func:`tip_sample_force` uses SI).  Eq. 4 (and its derivative), the Hertz term and
the JKR load and indentation are not written here: they are the compiled scalars of
:mod:`tapgrowth.physics.forces`
(:func:`~tapgrowth.physics.forces.vdw_force_prescaled_scalar` with the prescaled −c_vdw, the
force on the tip, and divisor 1;
:func:`~tapgrowth.physics.forces.hertz_force_prescaled_scalar`;
:func:`~tapgrowth.physics.forces.jkr_load_prescaled_scalar` and its adhesive part (and their
derivatives in a),
:func:`~tapgrowth.physics.forces.jkr_indentation_prescaled_scalar`, which :func:`_jkr_radius`
inverts and :func:`force_coefficients` evaluates at the end of the branch; :func:`jkr_contact`
is their SI array form), in the operation order this law has always used (the same machine
code: the scalars are inlined, and the sign carried by the coefficient is hoisted out of the
loop).  Editing them there does not invalidate the
cached kernels: clear numba's caches (docs/development.md).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth._jit import numba
from tapgrowth.dynamics.params import FORCE_LAWS, LAW_DMT, LAW_JKR, LAW_RECT, ContactModel
from tapgrowth.errors import ParameterError
from tapgrowth.params import Tip
from tapgrowth.physics.forces import (
    hertz_force_prescaled_scalar,
    jkr_adhesion_derivative_prescaled_scalar,
    jkr_adhesion_prescaled_scalar,
    jkr_indentation,
    jkr_indentation_derivative_prescaled_scalar,
    jkr_indentation_prescaled_scalar,
    jkr_load,
    jkr_load_derivative_prescaled_scalar,
    jkr_load_prescaled_scalar,
    vdw_force_derivative_prescaled_scalar,
    vdw_force_prescaled_scalar,
)

__all__ = [
    "LAW_DMT",
    "LAW_JKR",
    "LAW_RECT",
    "ForceParams",
    "force_coefficients",
    "force_law_code",
    "jkr_contact",
    "tip_force",
    "tip_sample_force",
]


class ForceParams(NamedTuple):
    """Coefficients of the force laws in the caller's units (see :func:`force_coefficients`).

    The first six keep the order of the former packed array (c_vdw, a0, c_hertz, c_visc,
    f_step, d_c); ``adh`` = c_vdw/a0²; the ``jkr_*`` entries are those of the JKR law (zero
    work of adhesion: Hertz).
    """

    vdw: float  # c_vdw = HR/6 [force × length²]
    a0: float  # contact distance [length]
    hertz: float  # (4/3) E* √R [force / length^1.5]
    visc: float  # η √R [force × time / length^1.5]
    step: float  # f_step of the rectangular law [force]
    dc: float  # cutoff d_c of the rectangular law [length]
    adh: float  # c_vdw / a0² [force]
    jkr_k: float  # K/R [force / length³]
    jkr_c2: float  # sqrt(6π W K) [force / length^1.5]
    jkr_cr: float  # c3 R, c3 = (2/3) sqrt(6π W/K) [length^1.5]
    jkr_r: float  # R [length]
    jkr_s0: float  # (c3 R)^{1/3}: the Newton start's first term [length^0.5]
    jkr_dmin: float  # δ at the end of the stable branch (≤ 0) [length]
    jkr_amin: float  # a there [length]
    jkr_break: float  # a0 − δ_min: the gap where the neck breaks [length]


def force_law_code(name: str) -> int:
    """Compiled law code of a force law name (:class:`ParameterError` for an unknown one)."""
    try:
        return FORCE_LAWS[name]
    except KeyError:
        raise ParameterError(f"force_law = {name!r}: must be one of {list(FORCE_LAWS)}") from None


def force_coefficients(
    contact: ContactModel,
    tip: Tip,
    length_scale: float = 1.0,
    force_scale: float = 1.0,
    rate_scale: float = 1.0,
) -> ForceParams:
    """Pack the coefficients of the force law, scaled.

    With gap d = L·d̂, force F = F0·F̂ and time t = t̂/ω (``rate_scale`` = ω, so that
    ḋ = L ω d̂'):  c_vdw = HR/(6 F0 L²), a0/L, c_hertz = (4/3) E* √R L^{3/2}/F0,
    c_visc = η √R L^{3/2} ω / F0, f_step = F_ext/F0, d_c/L; JKR with R/L, K L²/F0 and
    W L/F0.  SI for the defaults.
    """
    L, F0, w = length_scale, force_scale, rate_scale
    R = tip.tip_radius
    vdw = tip.hamaker_constant * R / (6.0 * F0 * L**2)
    a0 = tip.contact_distance / L
    r = R / L
    k = 4.0 / 3.0 * contact.effective_modulus * L**2 / F0
    wa = contact.work_of_adhesion * L / F0
    cr = 2.0 / 3.0 * math.sqrt(6.0 * math.pi * wa / k) * r
    amin = (math.pi * wa * r * r / (6.0 * k)) ** (1.0 / 3.0)
    dmin = jkr_indentation_prescaled_scalar(amin, r, cr)
    return ForceParams(
        vdw=vdw,
        a0=a0,
        hertz=4.0 / 3.0 * contact.effective_modulus * math.sqrt(R) * L**1.5 / F0,
        visc=contact.contact_damping * math.sqrt(R) * L**1.5 * w / F0,
        step=contact.step_force_for(tip) / F0,
        dc=tip.cutoff_distance / L,
        adh=vdw_force_prescaled_scalar(a0, vdw, 1.0),
        jkr_k=k / r,
        jkr_c2=math.sqrt(6.0 * math.pi * wa * k),
        jkr_cr=cr,
        jkr_r=r,
        jkr_s0=cr ** (1.0 / 3.0),
        jkr_dmin=dmin,
        jkr_amin=amin,
        jkr_break=a0 - dmin,
    )


@numba.njit(cache=True, error_model="numpy")
def _jkr_radius(delta: float, p: ForceParams) -> float:
    """Contact radius a on the stable JKR branch at indentation δ (clamped at δ_min).

    With s = √a the relation δ = a²/R − c3 √a
    (:func:`~tapgrowth.physics.forces.jkr_indentation_prescaled_scalar`) reads
    g(s) = s⁴ − c3R s − Rδ = 0; g is convex
    for s > 0 and increasing past s_min (4 s_min³ = c3 R), and s0 = (c3 R)^{1/3} + (R δ⁺)^{1/4}
    has g(s0) ≥ 0, so Newton from s0 decreases monotonically onto the larger root."""
    if delta <= p.jkr_dmin:
        return p.jkr_amin
    rd = p.jkr_r * delta
    s = p.jkr_s0 + (math.sqrt(math.sqrt(rd)) if rd > 0.0 else 0.0)
    for _ in range(60):
        s2 = s * s
        g = s2 * s2 - p.jkr_cr * s - rd
        gp = 4.0 * s2 * s - p.jkr_cr
        if gp <= 0.0:
            break
        step = g / gp
        s -= step
        if step <= 4e-16 * s:
            break
    return s * s


@numba.njit(cache=True, error_model="numpy", inline="always")
def tip_force(
    law: int, d: float, p: ForceParams, in_contact: bool, side: int, lv: int
) -> tuple[float, float, float, float, float]:
    """The force law (see the module docstring) at gap d: (F, F_attractive, b, dF/dd,
    dF_attractive/dd) — the conservative force on the tip, its attractive part (the adhesion
    held at its contact value inside a DMT contact, the JKR adhesion term −sqrt(6πWKa³)), the
    viscous coefficient b (F_visc = −b ḋ) and the derivatives (for the Newton solve of the
    glassy surface; dead code, removed by the compiler, in the time loop).

    ``law`` is :data:`LAW_DMT`, :data:`LAW_RECT` or :data:`LAW_JKR` (a compile-time constant in
    every specialised kernel, so the law costs no branch there).  ``in_contact``: the JKR
    contact state (the neck exists) carried by the integrator; ignored by the other laws.
    ``side`` ≠ 0 holds the branch of the law at one switching level (``lv`` = 0: the contact
    distance a0, 1: the cutoff d_c of the rectangular law or the neck's break of JKR) on the
    outer (+1) or inner (−1) side whatever d is: the smooth continuation of that branch, used
    by the sub-steps that end or start exactly on the switch (``side`` = 0 in the regular
    steps)."""
    a0 = p.a0
    if law == LAW_JKR:
        con = d <= a0 or (in_contact and d <= p.jkr_break)
        if side != 0:
            con = side < 0
        if not con:
            fa = vdw_force_prescaled_scalar(d, -p.vdw, 1.0)
            dfa = vdw_force_derivative_prescaled_scalar(d, -p.vdw, 1.0)
            return fa, fa, 0.0, dfa, dfa
        delta = a0 - d
        a = _jkr_radius(delta, p)
        fa = jkr_adhesion_prescaled_scalar(a, p.jkr_c2)
        f = jkr_load_prescaled_scalar(a, p.jkr_k, p.jkr_c2)
        ddelta = (
            jkr_indentation_derivative_prescaled_scalar(a, p.jkr_r, p.jkr_cr)
            if delta > p.jkr_dmin
            else 0.0
        )
        dfa_da = jkr_adhesion_derivative_prescaled_scalar(a, p.jkr_c2)
        df_da = jkr_load_derivative_prescaled_scalar(a, p.jkr_k, p.jkr_c2)
        df = -df_da / ddelta if ddelta > 0.0 else 0.0
        dfa = -dfa_da / ddelta if ddelta > 0.0 else 0.0
        b = p.visc * math.sqrt(delta) if p.visc > 0.0 and delta > 0.0 else 0.0
        return f, fa, b, df, dfa
    far = d > a0
    inner = d < a0
    in_dc = d <= p.dc
    if side != 0:
        if lv == 1:
            in_dc = side < 0
        else:
            far = side > 0
            inner = side < 0
    if law == LAW_RECT:
        fa = -p.step if in_dc else 0.0
        dfa = 0.0
    elif far:
        fa = vdw_force_prescaled_scalar(d, -p.vdw, 1.0)
        dfa = vdw_force_derivative_prescaled_scalar(d, -p.vdw, 1.0)
    else:
        fa = -p.adh
        dfa = 0.0
    if inner:
        delta = a0 - d
        if side != 0 and delta < 0.0:
            delta = 0.0
        sd = math.sqrt(delta)
        b = p.visc * sd if p.visc > 0.0 else 0.0
        f = fa + hertz_force_prescaled_scalar(delta, p.hertz)
        return f, fa, b, dfa - 1.5 * p.hertz * sd, dfa
    return fa, fa, 0.0, dfa, dfa


@numba.njit(cache=True, error_model="numpy")
def _force_array(
    law: int, d: np.ndarray, ddot: np.ndarray, con: np.ndarray, p: ForceParams
) -> np.ndarray:
    out = np.empty(d.size)
    for i in range(d.size):
        f, _, b, _, _ = tip_force(law, d[i], p, con[i], 0, 0)
        out[i] = f - b * ddot[i]
    return out


def tip_sample_force(
    gap: ArrayLike,
    contact: ContactModel | None = None,
    tip: Tip | None = None,
    gap_rate: ArrayLike = 0.0,
    in_contact: ArrayLike = False,
) -> NDArray[np.float64]:
    """Force on the tip [N] (positive = repulsive, upward) at gap d [m] and gap rate ḋ [m/s]
    with the compiled force law of ``contact`` (see the module docstring for the formulas).

    ``in_contact`` selects the JKR branch in the neck band a0 < d ≤ a0 − δ_break (True: the
    retraction branch, the neck holds; False: the approach branch, van der Waals); the other
    laws ignore it."""
    contact = ContactModel() if contact is None else contact
    tip = Tip() if tip is None else tip
    d = np.asarray(gap, dtype=float)
    dd = np.broadcast_to(np.asarray(gap_rate, dtype=float), d.shape)
    con = np.broadcast_to(np.asarray(in_contact, dtype=bool), d.shape)
    out = _force_array(
        force_law_code(contact.force_law),
        np.ascontiguousarray(d.ravel()),
        np.ascontiguousarray(dd.ravel()),
        np.ascontiguousarray(con.ravel()),
        force_coefficients(contact, tip),
    )
    return out.reshape(d.shape)


def jkr_contact(
    contact_radius: ArrayLike, effective_modulus: float, tip_radius: float, work_of_adhesion: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The JKR load and indentation at contact radius a [m] (Maugis 2000, Eqs. 4.147-4.148;
    Johnson, Kendall, Roberts 1971): (F [N], δ [m]) with K = (4/3)E*,
    F = K a³/R − sqrt(6πWKa³), δ = a²/R − (2/3) sqrt(6πWa/K).  The parametric form that
    :func:`tip_force` inverts, from the same compiled scalars
    (:func:`tapgrowth.physics.jkr_load`, :func:`tapgrowth.physics.jkr_indentation`); F minimal
    (−(3/2)πWR, the pull-off force) at a³ = (3/2)πWR²/K."""
    return (
        jkr_load(contact_radius, effective_modulus, tip_radius, work_of_adhesion),
        jkr_indentation(contact_radius, effective_modulus, tip_radius, work_of_adhesion),
    )
