"""The compiled time loop: a point-mass cantilever, a tip-sample force law, a moving surface.

Equation of motion (issue 5, item 1), z the tip displacement (positive upward):

    m z'' + (m ω0/Q) z' + k z = F_d cos(ωt) + F_ts(d, ḋ),    d = zc + z − h

Scaled variables: lengths in units of the free amplitude A_f, time u = ωt (drive phase),
forces in units of k A_f.  With Ω = ω0/ω the equation reads

    x'' + (Ω/Q) x' + Ω² x = Ω² [f_d cos u + f_ts],

and f_d = F_d/(k A_f) = sqrt((1 − r²)² + (r/Q)²), r = ω/ω0, is the drive that gives the free
amplitude A_f at the drive frequency (Eq. 1 with a = F_d/k and β = ω0/2Q).

Surface (item 3), in the same units (τ̂ = ω τ_N, ĵ = k J0, ĵ_g = k J_g):
rigid h = 0; Kelvin-Voigt τ̂ h' + h = ĵ f_s; standard linear solid h = h_g + h_v with
h_g = ĵ_g f_s (solved by Newton at every force evaluation) and τ̂ h_v' + h_v = (ĵ − ĵ_g) f_s.
f_s = −f_ts is the force on the sample, or its attractive part only when the surface is set to
feel only the attraction.  With viscous contact damping f_visc = −b(d) ḋ and ḋ = x' + zc' − h',
the Kelvin-Voigt rate h' is solved in closed form (the equation is linear in h'); for the SLS
the damping term uses ḋ = x' + zc' − h_v' with h_v' from the elastic force (one fixed-point
pass), the glassy rate h_g' left out.

Schemes (``scheme``), both fixed-step on (x, x', h_v): ``"ifrk4"`` (default), the
integrating-factor (Lawson) RK4 — the driven damped oscillator propagated exactly by e^{AΔ}
around the drive's periodic particular solution, the surface relaxation by e^{−Δ/τ̂}, RK4 on the
tip-sample force alone (:func:`_lawson`), and every step across a switch of the force law (a0;
d_c of the rectangular law) redone as two sub-steps meeting on the switch
(:func:`_split_step`), which restores about fourth order in tapping; ``"rk4"``, classical RK4,
fourth order for smooth forces, reduced at the kinks of the contact law.  The drive phase is
taken from a table of cos(π j/N) so that it is exactly periodic over any run length.

Recording: every step of a recorded block accumulates the lock-in sums
X = (2/n) Σ x cos u, Y = (2/n) Σ x sin u (x = A cos(u − φ) ⇒ X = A cos φ, Y = A sin φ, φ the
phase lag behind the drive), the mean deflection, the minimum gap, the peak force, the energy
sums −Σ f_ts x' Δu (tip-sample dissipation), Σ f_d cos u x' Δu (drive input),
Σ x'²/(QΩ) Δu (cantilever damping), the virial and the surface height.  Rectangle sums over a
whole number of periods of a periodic integrand are spectrally accurate.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from tapgrowth.dynamics.forces import (
    I_A0,
    I_DC,
    I_HERTZ,
    I_STEP,
    I_VDW,
    I_VISC,
    elastic_force,
)

__all__ = ["DEFAULT_SCHEME", "N_OUT", "OUT_COLUMNS", "SCHEMES", "run_segments"]

SCHEMES: tuple[str, ...] = ("ifrk4", "rk4")
"""Time-stepping schemes: integrating-factor (Lawson) RK4 and classical RK4."""
DEFAULT_SCHEME = "ifrk4"

# columns of one output row
OUT_COLUMNS: tuple[str, ...] = (
    "zc",  # mean rest-position distance over the block
    "X",  # in-phase lock-in component
    "Y",  # quadrature
    "mean_x",  # mean deflection
    "min_gap",
    "peak_force",  # signed force on the tip of largest magnitude
    "e_ts",  # energy dissipated in the tip-sample interaction per cycle
    "virial",  # (1/T)∫ F_ts z dt
    "mean_h",  # mean surface height
    "e_drive",  # energy input by the drive per cycle
    "e_damp",  # energy dissipated by the cantilever's damping per cycle
    "mean_fs",  # mean force on the sample
    "mean_fs_attr",  # mean attractive force (on the sample, positive)
    "residence",  # fraction of time with gap ≤ d_c
    "contact",  # fraction of time with gap ≤ a0
    "u_end",  # scaled time at the end of the block
    "h_end",  # surface height at the end of the block
    "max_h",
    "min_h",
)
N_OUT = len(OUT_COLUMNS)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _contact_force(
    rect: bool,
    d: float,
    cv: float,
    a0: float,
    adh: float,
    chz: float,
    cvisc: float,
    fstep: float,
    dc: float,
    side: int,
    lv: int,
) -> tuple[float, float, float]:
    """(F, F_attractive, b) at gap d: the conservative force on the tip, its attractive part and
    the viscous coefficient b (F_visc = −b ḋ).  Same formulas as
    :func:`tapgrowth.dynamics.forces.elastic_force` and ``viscous_coefficient``; ``rect`` is a
    compile-time constant in every specialised kernel, so the law costs no branch.

    ``side`` ≠ 0 holds the branch of the law at one switching level (``lv`` = 0: the contact
    distance a0, 1: the cutoff d_c of the rectangular law) on the outer (+1) or inner (−1) side
    whatever d is: the smooth continuation of that branch, used by the sub-steps that end or
    start exactly on the switch (``side`` = 0, a literal, in the regular steps)."""
    far = d > a0
    inner = d < a0
    in_dc = d <= dc
    if side != 0:
        if lv == 1:
            in_dc = side < 0
        else:
            far = side > 0
            inner = side < 0
    if rect:
        fa = -fstep if in_dc else 0.0
    elif far:
        fa = -cv / (d * d)
    else:
        fa = -adh
    if inner:
        delta = a0 - d
        if side != 0 and delta < 0.0:
            delta = 0.0
        sd = math.sqrt(delta)
        b = cvisc * sd if cvisc > 0.0 else 0.0
        return fa + chz * delta * sd, fa, b
    return fa, fa, 0.0


@numba.njit(cache=True, error_model="numpy", inline="always")
def _rigid_force(
    rect: bool,
    d: float,
    ddot: float,
    cv: float,
    a0: float,
    adh: float,
    chz: float,
    cvisc: float,
    fstep: float,
    dc: float,
    side: int,
    lv: int,
) -> tuple[float, float]:
    """(F_ts, F_attractive) at gap d and gap rate ḋ, viscous term included: the
    :func:`_contact_force` of a rigid surface, with every branch returning its own total so
    that the non-contact path ends at the van der Waals division."""
    if side != 0:
        f, fa, b = _contact_force(rect, d, cv, a0, adh, chz, cvisc, fstep, dc, side, lv)
        return f - b * ddot, fa
    if rect:
        fa = -fstep if d <= dc else 0.0
    elif d > a0:
        fa = -cv / (d * d)
        return fa, fa
    else:
        fa = -adh
    if d < a0:
        delta = a0 - d
        sd = math.sqrt(delta)
        f = fa + chz * delta * sd
        if cvisc > 0.0:
            f -= cvisc * sd * ddot
        return f, fa
    return fa, fa


@numba.njit(cache=True, error_model="numpy")
def _solve_glassy(
    law: int, attract_only: bool, dbase: float, hg0: float, jg: float, c: np.ndarray
) -> float:
    """Newton for h_g = ĵ_g f_s(dbase − h_g), f_s = −(elastic or attractive force on the tip)."""
    if jg == 0.0:
        return 0.0
    hg = hg0
    for _ in range(30):
        f, fa, df, dfa = elastic_force(law, dbase - hg, c)
        if attract_only:
            f, df = fa, dfa
        g = hg + jg * f
        gp = 1.0 - jg * df
        if gp < 0.05:
            gp = 0.05
        step = g / gp
        hg -= step
        if abs(step) < 1e-14 * (1.0 + abs(hg)):
            break
    return hg


@numba.njit(cache=True, error_model="numpy")
def _rhs(
    kind: int,
    rect: bool,
    x: float,
    v: float,
    hv: float,
    hg: float,
    zc: float,
    zr: float,
    law: int,
    c: np.ndarray,
    cv: float,
    a0: float,
    adh: float,
    chz: float,
    cvisc: float,
    fstep: float,
    dc: float,
    tau: float,
    itau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    side: int,
    lv: int,
) -> tuple[float, float, float, float, float, float]:
    """Tip-sample part of the right-hand side at one state: (f_ts, gap, h_v', f_s, f_s_attr,
    h_g).  ``kind`` and ``rect`` are compile-time constants in the specialised kernels;
    ``side``, ``lv`` hold a branch of the law (see :func:`_contact_force`)."""
    if kind == 0:
        d = zc + x
        fts, fa = _rigid_force(rect, d, v + zr, cv, a0, adh, chz, cvisc, fstep, dc, side, lv)
        return fts, d, 0.0, -fts, -fa, hg
    if kind == 1:
        d = zc + x - hv
        f, fa, b = _contact_force(rect, d, cv, a0, adh, chz, cvisc, fstep, dc, side, lv)
        if attract_only:
            hvd = (-jj * fa - hv) * itau
            fts = f - b * (v + zr - hvd)
            return fts, d, hvd, -fa, -fa, hg
        if b == 0.0:  # no viscous term: no division by τ̂ + ĵ b on the dependency chain
            return f, d, (-jj * f - hv) * itau, -f, -fa, hg
        hvd = (jj * (-f + b * (v + zr)) - hv) / (tau + jj * b)
        fts = f - b * (v + zr - hvd)
        return fts, d, hvd, -fts, -fa, hg
    hg = _solve_glassy(law, attract_only, zc + x - hv, hg, jg, c)
    d = zc + x - hv - hg
    f, fa, b = _contact_force(rect, d, cv, a0, adh, chz, cvisc, fstep, dc, side, lv)
    jv = jj - jg
    fel = fa if attract_only else f
    hvd0 = (-jv * fel - hv) * itau
    fts = f - b * (v + zr - hvd0)
    fs = -fa if attract_only else -fts
    hvd = (jv * fs - hv) * itau
    return fts, d, hvd, fs, -fa, hg


@numba.njit(cache=True, error_model="numpy")
def _expm2(
    a11: float, a12: float, a21: float, a22: float, t: float
) -> tuple[float, float, float, float]:
    """exp(A t) of a 2×2 matrix (row-major entries), by scaling and squaring of the Taylor
    series: the norm is scaled below 1/16 and the series taken to 16 terms, so the result is
    exact to a few units of round-off for any damping (under-, critically or over-damped)."""
    m11, m12, m21, m22 = a11 * t, a12 * t, a21 * t, a22 * t
    nrm = max(abs(m11) + abs(m12), abs(m21) + abs(m22))
    s = 0
    while nrm > 0.0625:
        nrm *= 0.5
        s += 1
    sc = 0.5**s
    m11 *= sc
    m12 *= sc
    m21 *= sc
    m22 *= sc
    # Horner: I + M (I + M/2 (I + M/3 (...)))
    r11, r12, r21, r22 = 1.0, 0.0, 0.0, 1.0
    for j in range(16, 0, -1):
        inv = 1.0 / j
        p11 = (m11 * r11 + m12 * r21) * inv
        p12 = (m11 * r12 + m12 * r22) * inv
        p21 = (m21 * r11 + m22 * r21) * inv
        p22 = (m21 * r12 + m22 * r22) * inv
        r11, r12, r21, r22 = 1.0 + p11, p12, p21, 1.0 + p22
    for _ in range(s):
        r11, r12, r21, r22 = (
            r11 * r11 + r12 * r21,
            r11 * r12 + r12 * r22,
            r21 * r11 + r22 * r21,
            r21 * r12 + r22 * r22,
        )
    return r11, r12, r21, r22


@numba.njit(cache=True, error_model="numpy", inline="always")
def _simpson(
    fd: float,
    c0: float,
    ch: float,
    c1: float,
    v1: float,
    v2: float,
    v3: float,
    v4: float,
    f1: float,
    f2: float,
    f3: float,
    f4: float,
    s1: float,
    s2: float,
    s3: float,
    s4: float,
    a1: float,
    a2: float,
    a3: float,
    a4: float,
    h1: float,
    h2: float,
    h3: float,
    h4: float,
) -> tuple[float, float, float, float, float, float]:
    """Step means with the RK4-stage (Simpson) weights 1, 2, 2, 1 over 6 of f_ts x',
    f_d cos u x', x'², f_s, f_s,attr and h."""
    return (
        (f1 * v1 + 2.0 * f2 * v2 + 2.0 * f3 * v3 + f4 * v4) / 6.0,
        fd * (c0 * v1 + 2.0 * ch * (v2 + v3) + c1 * v4) / 6.0,
        (v1 * v1 + 2.0 * v2 * v2 + 2.0 * v3 * v3 + v4 * v4) / 6.0,
        (s1 + 2.0 * s2 + 2.0 * s3 + s4) / 6.0,
        (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0,
        (h1 + 2.0 * h2 + 2.0 * h3 + h4) / 6.0,
    )


@numba.njit(cache=True, error_model="numpy", inline="always")
def _lawson(
    kind: int,
    rect: bool,
    x: float,
    v: float,
    hv: float,
    fts: float,
    k1h: float,
    hg1: float,
    zh: float,
    z1: float,
    zr: float,
    law: int,
    c: np.ndarray,
    fp: tuple[float, float, float, float, float, float, float],
    sp: tuple[float, float, float, float],
    attract_only: bool,
    side: int,
    lv: int,
    om2: float,
    dl: float,
    em: tuple[float, float, float, float],
    fm: tuple[float, float, float, float],
    gh: float,
    gf: float,
    xps: tuple[float, float, float, float, float, float],
) -> tuple[
    float, float, float, float, float, float, float, float, float, float, float,
    float, float, float, float, float, float, float, float, float, float, float,
]:  # fmt: skip
    """One integrating-factor (Lawson) RK4 step of length ``dl`` from the state (x, x', h_v)
    whose first stage (f_ts, h_v', h_g) is given.  ``fp`` = (c_vdw, a0, adh, c_hertz, c_visc,
    f_step, d_c), ``sp`` = (τ̂, 1/τ̂, ĵ, ĵ_g), ``em``/``fm`` the row-major E and F,
    ``xps`` = (x_p, v_p) at the start, the middle and the end of the step.

    On the deviation η = (x − x_p, x' − v_p) from the drive's particular solution,
    η' = A η + (0, Ω² f_ts) with E = e^{A dl/2}, F = e^{A dl}: η₂ = E(η + dl/2 N₁),
    η₃ = E η + dl/2 N₂, η₄ = F η + dl E N₃, η⁺ = F η + dl/6 (F N₁ + 2E(N₂ + N₃) + N₄); N has
    only a velocity component, so E N is the second column of E times a scalar, and the third
    position stage x₃ = x_p + (E η)ₓ needs no force at all.  The surface height the same way
    with the scalar factors gh = e^{−dl/2τ̂}, gf = e^{−dl/τ̂} on N_h = h_v' + h_v/τ̂.  Returns
    (x⁺, x'⁺, h_v⁺) and the stage values 2-4 (x', h_v, f_ts, f_s, f_s,attr, h_g) and h_v'(4).
    """
    cv, a0, adh, chz, cvisc, fstep, dc = fp
    tau, itau, jj, jg = sp
    e11, e12, e21, e22 = em
    f11, f12, f21, f22 = fm
    xp0, vp0, xph, vph, xp1, vp1 = xps
    hdl = 0.5 * dl
    dl6 = dl / 6.0
    px = x - xp0
    pv = v - vp0
    ahx = e11 * px + e12 * pv
    ahv = e21 * px + e22 * pv
    afx = f11 * px + f12 * pv
    afv = f21 * px + f22 * pv
    x3 = xph + ahx
    x2 = x3 + (hdl * e12 * om2) * fts
    v2 = (vph + ahv) + (hdl * e22 * om2) * fts
    n1h = k1h + hv * itau  # the surface rate minus its linear part −h_v/τ̂
    h2 = gh * (hv + hdl * n1h)
    fts2, _, k2h, fs2, fsa2, hg2 = _rhs(
        kind, rect, x2, v2, h2, hg1, zh, zr, law, c,
        cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only, side, lv,
    )  # fmt: skip
    v3 = (vph + ahv) + (hdl * om2) * fts2
    n2h = k2h + h2 * itau
    h3 = gh * hv + hdl * n2h
    fts3, _, k3h, fs3, fsa3, hg3 = _rhs(
        kind, rect, x3, v3, h3, hg2, zh, zr, law, c,
        cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only, side, lv,
    )  # fmt: skip
    x4 = (xp1 + afx) + (dl * e12 * om2) * fts3
    v4 = (vp1 + afv) + (dl * e22 * om2) * fts3
    n3h = k3h + h3 * itau
    h4 = gf * hv + (dl * gh) * n3h
    fts4, _, k4h, fs4, fsa4, hg4 = _rhs(
        kind, rect, x4, v4, h4, hg3, z1, zr, law, c,
        cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only, side, lv,
    )  # fmt: skip
    n4h = k4h + h4 * itau
    f23 = fts2 + fts3
    x_new = (xp1 + afx) + (dl6 * om2) * (f12 * fts + 2.0 * e12 * f23)
    v_new = (vp1 + afv) + (dl6 * om2) * (f22 * fts + 2.0 * e22 * f23 + fts4)
    hv_new = gf * hv + dl6 * (gf * n1h + 2.0 * gh * (n2h + n3h) + n4h)
    return (
        x_new, v_new, hv_new, v2, h2, fts2, fs2, fsa2, hg2,
        v3, h3, fts3, fs3, fsa3, hg3, v4, h4, fts4, fs4, fsa4, hg4, k4h,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _crossing(g0: float, g1: float, m0: float, m1: float) -> float:
    """The θ ∈ (0, 1) where the cubic Hermite interpolant of a gap offset g (values g0, g1
    and step-scaled slopes m0, m1 at θ = 0, 1; g0 g1 < 0) vanishes: safeguarded Newton."""
    lo, hi = 0.0, 1.0
    neg_lo = g0 < 0.0
    th = g0 / (g0 - g1)
    for _ in range(40):
        t2 = th * th
        t3 = t2 * th
        g = (
            (2.0 * t3 - 3.0 * t2 + 1.0) * g0
            + (t3 - 2.0 * t2 + th) * m0
            + (3.0 * t2 - 2.0 * t3) * g1
            + (t3 - t2) * m1
        )
        dg = (6.0 * t2 - 6.0 * th) * (g0 - g1) + (3.0 * t2 - 4.0 * th + 1.0) * m0
        dg += (3.0 * t2 - 2.0 * th) * m1
        if (g < 0.0) == neg_lo:
            lo = th
        else:
            hi = th
        nt = th - g / dg if dg != 0.0 else -1.0
        if not (lo < nt < hi):
            nt = 0.5 * (lo + hi)
        if abs(nt - th) < 1e-15:
            th = nt
            break
        th = nt
    return th


@numba.njit(cache=True, error_model="numpy")
def _split_step(
    kind: int,
    rect: bool,
    x: float,
    v: float,
    hv: float,
    hg: float,
    fts: float,
    k1h: float,
    fs: float,
    fsa: float,
    hg1: float,
    zc: float,
    u0: float,
    du: float,
    th: float,
    side: int,
    lv: int,
    zr: float,
    law: int,
    c: np.ndarray,
    fp: tuple[float, float, float, float, float, float, float],
    sp: tuple[float, float, float, float],
    attract_only: bool,
    om2: float,
    oq: float,
    xre: float,
    xim: float,
    fd: float,
) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """A Lawson step of length Δ = ``du`` split at θΔ, where the gap meets a switch of the
    force law: the first sub-step on the branch ``side`` of the start (its first stage, given,
    is the regular step's), the second on the other one.  Returns (x, x', h_v, h_g) at the end
    and the θ-weighted Simpson means of the recorded integrands (see :func:`_simpson`)."""
    cv, a0, adh, chz, cvisc, fstep, dc = fp
    tau, itau, jj, jg = sp
    out_fv = out_dr = out_v2 = out_fs = out_fsa = out_h = 0.0
    ua = u0
    za = zc
    fa1, ka1, sa1, aa1, ga1 = fts, k1h, fs, fsa, hg1
    sd = side
    for part in range(2):
        w = th if part == 0 else 1.0 - th
        dl = w * du
        if part == 1:
            fa1, _, ka1, sa1, aa1, ga1 = _rhs(
                kind, rect, x, v, hv, hg, za, zr, law, c,
                cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only, sd, lv,
            )  # fmt: skip
        e11, e12, e21, e22 = _expm2(0.0, 1.0, -om2, -oq, 0.5 * dl)
        f11, f12, f21, f22 = _expm2(0.0, 1.0, -om2, -oq, dl)
        gh = math.exp(-0.5 * dl * itau)
        gf = math.exp(-dl * itau)
        cs0, sn0 = math.cos(ua), math.sin(ua)
        csh, snh = math.cos(ua + 0.5 * dl), math.sin(ua + 0.5 * dl)
        cs1, sn1 = math.cos(ua + dl), math.sin(ua + dl)
        (
            x_n, v_n, hv_n, v2, h2, f2, s2, a2, g2, v3, h3, f3, s3, a3, g3, v4, h4, f4, s4, a4,
            g4, _,
        ) = _lawson(
            kind, rect, x, v, hv, fa1, ka1, ga1, za + 0.5 * dl * zr, za + dl * zr, zr, law, c,
            fp, sp, attract_only, sd, lv, om2, dl, (e11, e12, e21, e22), (f11, f12, f21, f22),
            gh, gf, (
                xre * cs0 - xim * sn0, -xre * sn0 - xim * cs0,
                xre * csh - xim * snh, -xre * snh - xim * csh,
                xre * cs1 - xim * sn1, -xre * sn1 - xim * cs1,
            ),
        )  # fmt: skip
        p_fv, p_dr, p_v2, p_fs, p_fsa, p_h = _simpson(
            fd, cs0, csh, cs1, v, v2, v3, v4, fa1, f2, f3, f4, sa1, s2, s3, s4, aa1, a2, a3,
            a4, hv + ga1, h2 + g2, h3 + g3, h4 + g4,
        )  # fmt: skip
        out_fv += w * p_fv
        out_dr += w * p_dr
        out_v2 += w * p_v2
        out_fs += w * p_fs
        out_fsa += w * p_fsa
        out_h += w * p_h
        x, v, hv, hg = x_n, v_n, hv_n, g4
        ua += dl
        za += dl * zr
        sd = -side
    return x, v, hv, hg, out_fv, out_dr, out_v2, out_fs, out_fsa, out_h


@numba.njit(cache=True, error_model="numpy", inline="always")
def _run_impl(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
    kind: int,
    rect: bool,
    ifrk4: bool,
) -> int:
    """The time loop (see :func:`run_segments`); ``kind``, ``rect`` and ``ifrk4`` (the
    scheme) are literal constants of the specialised kernel that inlines it."""
    # drive tables over one period, at the step starts and midpoints (index 2i, 2i + 1) and
    # the end of the last step (index 2N): exactly periodic, no cos/sin in the loop
    two_n = 2 * n_steps
    ctab = np.empty(two_n + 1)
    stab = np.empty(two_n + 1)
    for j in range(two_n + 1):
        ctab[j] = math.cos(math.pi * j / n_steps)
        stab[j] = math.sin(math.pi * j / n_steps)
    ctab[two_n] = ctab[0]
    stab[two_n] = stab[0]
    du = 2.0 * math.pi / n_steps
    hdu = 0.5 * du
    du6 = du / 6.0
    hdu2 = hdu * hdu
    duh = du * hdu
    du26 = du * du6
    om2 = om * om
    om2fd = om2 * fd
    oq = om / q
    cv = c[I_VDW]
    a0 = c[I_A0]
    adh = cv / (a0 * a0)
    chz = c[I_HERTZ]
    cvisc = c[I_VISC]
    fstep = c[I_STEP]
    dc = c[I_DC]
    itau = 1.0 / tau if tau > 0.0 else 0.0
    x = state[0]
    v = state[1]
    hv = state[2]
    hg = state[3]
    row = 0
    inv_qo = 1.0 / (q * om)
    # integrating-factor (Lawson) RK4: the exact flow of the linear oscillator over half a
    # step and a whole step, E = exp(A Δ/2), F = exp(A Δ), A = [[0, 1], [−Ω², −Ω/Q]]; the
    # drive enters through the exact periodic particular solution x_p = Re(X e^{iu}),
    # X = Ω² f_d / (Ω² − 1 + iΩ/Q), tabulated at the step starts and midpoints like the drive;
    # the surface's relaxation −h_v/τ̂ through g = e^{−Δ/2τ̂}, G = e^{−Δ/τ̂}
    e11, e12, e21, e22 = _expm2(0.0, 1.0, -om2, -oq, hdu)
    f11, f12, f21, f22 = _expm2(0.0, 1.0, -om2, -oq, du)
    gh = math.exp(-hdu * itau)
    gf = math.exp(-du * itau)
    dre = om2 - 1.0
    den = dre * dre + oq * oq
    xre = om2fd * dre / den
    xim = -om2fd * oq / den
    em = (e11, e12, e21, e22)
    fm = (f11, f12, f21, f22)
    fp = (cv, a0, adh, chz, cvisc, fstep, dc)
    sp = (tau, itau, jj, jg)
    xptab = np.empty(two_n + 1)
    vptab = np.empty(two_n + 1)
    for j in range(two_n + 1):
        xptab[j] = xre * ctab[j] - xim * stab[j]
        vptab[j] = -xre * stab[j] - xim * ctab[j]
    # accumulators
    s_zc = s_xc = s_xs = s_x = s_fv = s_fx = s_h = s_dr = s_v2 = s_fs = s_fsa = 0.0
    n_res = n_con = 0
    min_d = 1e300
    peak = 0.0
    max_h = -1e300
    min_h = 1e300
    n_acc = 0
    split = False
    q_fv = q_dr = q_v2 = q_fs = q_fsa = q_h = 0.0
    for seg in range(zc_start.size):
        zc0 = zc_start[seg]
        for p in range(n_periods):
            rec = p >= n_skip
            if rec and (p - n_skip) % n_avg == 0:
                s_zc = s_xc = s_xs = s_x = s_fv = s_fx = s_h = s_dr = s_v2 = s_fs = s_fsa = 0.0
                n_res = n_con = 0
                min_d = 1e300
                peak = 0.0
                max_h = -1e300
                min_h = 1e300
                n_acc = 0
            for i in range(n_steps):
                zc = zc0 + zc_rate * ((p * n_steps + i) * du)
                zh = zc + zc_rate * hdu
                z1 = zc + zc_rate * du
                c0 = ctab[2 * i]
                ch = ctab[2 * i + 1]
                c1 = ctab[2 * i + 2]
                fts, d, k1h, fs, fsa, hg1 = _rhs(
                    kind, rect, x, v, hv, hg, zc, zc_rate, law, c,
                    cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only, 0, 0,
                )  # fmt: skip
                if ifrk4:
                    (
                        x_new, v_new, hv_new, v2, h2, fts2, fs2, fsa2, hg2,
                        v3, h3, fts3, fs3, fsa3, hg3, v4, h4, fts4, fs4, fsa4, hg4, k4h,
                    ) = _lawson(
                        kind, rect, x, v, hv, fts, k1h, hg1, zh, z1, zc_rate, law, c, fp, sp,
                        attract_only, 0, 0, om2, du, em, fm, gh, gf, (
                            xptab[2 * i], vptab[2 * i], xptab[2 * i + 1], vptab[2 * i + 1],
                            xptab[2 * i + 2], vptab[2 * i + 2],
                        ),
                    )  # fmt: skip
                    # a step across a switch of the force law (a0; d_c of the rectangular law)
                    # is redone as two sub-steps that meet on the switch, each with one branch
                    # (not for an SLS with a glassy part, which makes the gap an implicit function)
                    d_end = z1 + x_new if kind == 0 else z1 + x_new - hv_new
                    lev = a0
                    can_split = kind != 2 or jg == 0.0
                    crossed = can_split and (d - a0) * (d_end - a0) < 0.0
                    lv = 0
                    if rect and can_split and not crossed and (d - dc) * (d_end - dc) < 0.0:
                        lev = dc
                        crossed = True
                        lv = 1
                    split = crossed
                    if crossed:
                        side = 1 if d > lev else -1
                        th = _crossing(
                            d - lev, d_end - lev, du * (v + zc_rate - k1h),
                            du * (v_new + zc_rate - k4h),
                        )  # fmt: skip
                        u0 = i * du
                        (
                            x_new, v_new, hv_new, hg_new, q_fv, q_dr, q_v2, q_fs, q_fsa, q_h,
                        ) = _split_step(
                            kind, rect, x, v, hv, hg, fts, k1h, fs, fsa, hg1, zc, u0, du, th,
                            side, lv, zc_rate, law, c, fp, sp, attract_only, om2, oq, xre, xim,
                            fd,
                        )  # fmt: skip
                        hg4 = hg_new
                else:
                    # classical RK4 written for x'' = a(x, x'): the position stages
                    # x + Δ/2 v2 = x + Δ/2 v + Δ²/4 k1v etc. regrouped so that each one is a
                    # single multiply-add away from the force before it (same scheme, shorter
                    # dependency chain)
                    xh = x + hdu * v
                    k1v = (om2fd * c0 - oq * v - om2 * x) + om2 * fts
                    v2 = v + hdu * k1v
                    h2 = hv + hdu * k1h
                    fts2, _, k2h, fs2, fsa2, hg2 = _rhs(
                        kind, rect, xh, v2, h2, hg1, zh, zc_rate, law, c,
                        cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only, 0, 0,
                    )  # fmt: skip
                    x3 = xh + hdu2 * k1v
                    k2v = (om2fd * ch - oq * v2 - om2 * xh) + om2 * fts2
                    v3 = v + hdu * k2v
                    h3 = hv + hdu * k2h
                    fts3, _, k3h, fs3, fsa3, hg3 = _rhs(
                        kind, rect, x3, v3, h3, hg2, zh, zc_rate, law, c,
                        cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only, 0, 0,
                    )  # fmt: skip
                    x4 = (x + du * v) + duh * k2v
                    k3v = (om2fd * ch - oq * v3 - om2 * x3) + om2 * fts3
                    v4 = v + du * k3v
                    h4 = hv + du * k3h
                    fts4, _, k4h, fs4, fsa4, hg4 = _rhs(
                        kind, rect, x4, v4, h4, hg3, z1, zc_rate, law, c,
                        cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only, 0, 0,
                    )  # fmt: skip
                    k4v = (om2fd * c1 - oq * v4 - om2 * x4) + om2 * fts4
                if rec:
                    h = hv + hg1
                    s_zc += zc
                    s_xc += x * c0
                    s_xs += x * stab[2 * i]
                    s_x += x
                    s_fx += fts * x
                    if d <= dc:
                        n_res += 1
                    if d <= a0:
                        n_con += 1
                    if d < min_d:
                        min_d = d
                    if abs(fts) > abs(peak):
                        peak = fts
                    if h > max_h:
                        max_h = h
                    if h < min_h:
                        min_h = h
                    n_acc += 1
                    # Simpson (RK4-stage) weights: the step integrals consistent with the scheme
                    if ifrk4 and split:  # the θ-weighted sums of the two sub-steps
                        s_fv += q_fv
                        s_dr += q_dr
                        s_v2 += q_v2
                        s_fs += q_fs
                        s_fsa += q_fsa
                        s_h += q_h
                    else:
                        p_fv, p_dr, p_v2, p_fs, p_fsa, p_h = _simpson(
                            fd, c0, ch, c1, v, v2, v3, v4, fts, fts2, fts3, fts4, fs, fs2, fs3,
                            fs4, fsa, fsa2, fsa3, fsa4, hv + hg1, h2 + hg2, h3 + hg3, h4 + hg4,
                        )  # fmt: skip
                        s_fv += p_fv
                        s_dr += p_dr
                        s_v2 += p_v2
                        s_fs += p_fs
                        s_fsa += p_fsa
                        s_h += p_h
                if ifrk4:
                    x = x_new
                    v = v_new
                    if kind != 0:
                        hv = hv_new
                else:
                    # x + Δ/6 (v + 2 v2 + 2 v3 + v4) = x + Δ v + Δ²/6 (k1v + k2v + k3v)
                    x = ((x + du * v) + du26 * (k1v + k2v)) + du26 * k3v
                    v += du6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
                    if kind != 0:
                        hv += du6 * (k1h + 2.0 * k2h + 2.0 * k3h + k4h)
                hg = hg4
            if rec and (p - n_skip + 1) % n_avg == 0:
                n = float(n_acc)
                cycles = n / n_steps
                out[row, 0] = s_zc / n
                out[row, 1] = 2.0 * s_xc / n
                out[row, 2] = 2.0 * s_xs / n
                out[row, 3] = s_x / n
                out[row, 4] = min_d
                out[row, 5] = peak
                out[row, 6] = -s_fv * du / cycles
                out[row, 7] = s_fx / n
                out[row, 8] = s_h / n
                out[row, 9] = s_dr * du / cycles
                out[row, 10] = s_v2 * inv_qo * du / cycles
                out[row, 11] = s_fs / n
                out[row, 12] = s_fsa / n
                out[row, 13] = n_res / n
                out[row, 14] = n_con / n
                out[row, 15] = (p + 1) * 2.0 * math.pi
                out[row, 16] = hv + hg
                out[row, 17] = max_h
                out[row, 18] = min_h
                row += 1
        # a segment's time origin restarts; the drive phase restarts with it (whole periods)
    state[0] = x
    state[1] = v
    state[2] = hv
    state[3] = hg
    return row


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_rigid_vdw(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 0, False, False,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_rigid_rect(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 0, True, False,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_kv_vdw(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 1, False, False,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_kv_rect(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 1, True, False,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_sls_vdw(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 2, False, False,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_sls_rect(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 2, True, False,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_rigid_vdw(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 0, False, True,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_rigid_rect(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 0, True, True,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_kv_vdw(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 1, False, True,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_kv_rect(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 1, True, True,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_sls_vdw(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 2, False, True,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_sls_rect(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
) -> int:
    return _run_impl(
        state, zc_start, zc_rate, n_periods, n_skip, n_avg, n_steps, law, c,
        tau, jj, jg, attract_only, om, q, fd, out, 2, True, True,
    )  # fmt: skip


# the specialised kernels by (scheme, surface kind, rectangular law?)
_KERNELS = {
    ("rk4", 0, False): _run_rk4_rigid_vdw,
    ("rk4", 0, True): _run_rk4_rigid_rect,
    ("rk4", 1, False): _run_rk4_kv_vdw,
    ("rk4", 1, True): _run_rk4_kv_rect,
    ("rk4", 2, False): _run_rk4_sls_vdw,
    ("rk4", 2, True): _run_rk4_sls_rect,
    ("ifrk4", 0, False): _run_ifrk4_rigid_vdw,
    ("ifrk4", 0, True): _run_ifrk4_rigid_rect,
    ("ifrk4", 1, False): _run_ifrk4_kv_vdw,
    ("ifrk4", 1, True): _run_ifrk4_kv_rect,
    ("ifrk4", 2, False): _run_ifrk4_sls_vdw,
    ("ifrk4", 2, True): _run_ifrk4_sls_rect,
}


def run_segments(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    law: int,
    c: np.ndarray,
    kind: int,
    tau: float,
    jj: float,
    jg: float,
    attract_only: bool,
    om: float,
    q: float,
    fd: float,
    out: np.ndarray,
    scheme: str = DEFAULT_SCHEME,
) -> int:
    """Integrate segment after segment, carrying ``state`` = [x, x', h_v, h_g] (in place).

    Segment k starts at rest-position distance ``zc_start[k]`` and moves at ``zc_rate`` (per
    unit of u); it runs ``n_periods`` drive periods of ``n_steps`` steps, skips the first
    ``n_skip`` and records the others in blocks of ``n_avg`` periods, one row of ``out``
    (columns :data:`OUT_COLUMNS`) per block.  Returns the number of rows written.

    Dispatches to the compiled kernel specialised for the surface ``kind`` and for the force
    law (the van der Waals-DMT laws, codes 0 and 1, or the rectangular law, code 2): the
    whole time loop runs in that one numba function, with no branch on the model codes —
    and for the ``scheme``: ``"ifrk4"`` (integrating-factor Lawson RK4, the linear oscillator
    and the surface relaxation exact) or ``"rk4"`` (classical RK4).
    """
    if scheme not in SCHEMES:
        raise ValueError(f"scheme = {scheme!r}: must be one of {list(SCHEMES)}")
    try:
        kernel = _KERNELS[(scheme, int(kind), int(law) == 2)]
    except KeyError:
        raise ValueError(
            f"kind = {kind!r}: must be 0 (rigid), 1 (kelvin-voigt) or 2 (sls)"
        ) from None
    return int(
        kernel(
            state, zc_start, float(zc_rate), int(n_periods), int(n_skip), int(n_avg),
            int(n_steps), int(law), c, float(tau), float(jj), float(jg), bool(attract_only),
            float(om), float(q), float(fd), out,
        )
    )  # fmt: skip
