"""The compiled time loop: a point-mass cantilever, a tip-sample force law, a moving surface.

Equation of motion, z the tip displacement (positive upward):

    m z'' + (m ω0/Q) z' + k z = F_d cos(ωt) + F_ts(d, ḋ),    d = zc + z − h

Scaled variables: lengths in units of the free amplitude A_f, time u = ωt (drive phase),
forces in units of k A_f.  With Ω = ω0/ω the equation reads

    x'' + (Ω/Q) x' + Ω² x = Ω² [f_d cos u + f_ts],

and f_d = F_d/(k A_f) = sqrt((1 − r²)² + (r/Q)²), r = ω/ω0, is the drive that gives the free
amplitude A_f at the drive frequency (Eq. 1 with a = F_d/k and β = ω0/2Q).

Surface, in the same units (τ̂ = ω τ_N, ĵ = k J0, ĵ_g = k J_g):
rigid h = 0; Kelvin-Voigt τ̂ h' + h = ĵ f_s; standard linear solid h = h_g + h_v with
h_g = ĵ_g f_s (solved by Newton at every force evaluation) and τ̂ h_v' + h_v = (ĵ − ĵ_g) f_s.
f_s = −f_ts is the force on the sample, or its attractive part only when the surface is set to
feel only the attraction.  With viscous contact damping f_visc = −b(d) ḋ and ḋ = x' + zc' − h',
the Kelvin-Voigt rate h' is solved in closed form (the equation is linear in h'); for the SLS
the damping term uses ḋ = x' + zc' − h_v' with h_v' from the elastic force (one fixed-point
pass), the glassy rate h_g' left out.

The force law is :func:`tapgrowth.dynamics.forces.tip_force`, the one compiled law of the
package; the JKR contact state (the neck exists) is the fifth entry of the carried state.

Schemes (``scheme``), both fixed-step on (x, x', h_v): ``"ifrk4"`` (default), the
integrating-factor (Lawson) RK4 — the driven damped oscillator propagated exactly by e^{AΔ}
around the drive's periodic particular solution, the surface relaxation by e^{−Δ/τ̂}, RK4 on the
tip-sample force alone (:func:`_lawson`), and every step across a switch of the force law (a0;
d_c of the rectangular law; the neck's break of JKR) redone as two sub-steps meeting on the
switch (:func:`_split_step`), which restores about fourth order in tapping; ``"rk4"``,
classical RK4, fourth order for smooth forces, reduced at the kinks of the contact law.  The
drive phase is taken from a table of cos(π j/N) so that it is exactly periodic over any run
length.

Recording: every step of a recorded block accumulates the lock-in sums
X = (2/n) Σ x cos u, Y = (2/n) Σ x sin u (x = A cos(u − φ) ⇒ X = A cos φ, Y = A sin φ, φ the
phase lag behind the drive), the mean deflection, the minimum gap, the peak forces, the energy
sums −Σ f_ts x' Δu (tip-sample dissipation), Σ f_d cos u x' Δu (drive input),
Σ x'²/(QΩ) Δu (cantilever damping), the virial and the surface height.  Rectangle sums over a
whole number of periods of a periodic integrand are spectrally accurate.  The peak forces: the
signed one of largest magnitude and the largest.  Rows: :data:`OUT_COLUMNS`, by ``COL_*``.

Specialised kernels.  The time loop :func:`_run_impl` is inlined into one compiled kernel per
(scheme, surface, compiled force law) — :data:`SCHEMES` × :data:`SURFACE_KINDS` × the codes of
:data:`FORCE_LAWS` — with those three as compile-time constants, so that the loop carries no
branch on the model.  The kernels are explicit two-line functions, not closures of one
factory: numba's on-disk cache keys a function by its qualified name and line, so closures of
one factory would collide in the cache; and they live in this module, with the loop they
inline, because numba invalidates a cached function only when its own file changes.  The block
between the ``generated kernels`` markers is written by :func:`kernel_source` from the
registries (``python -c "from tapgrowth.dynamics.integrator import kernel_source;
print(kernel_source())"`` prints it), and
tests/dynamics/test_dyn_kernels.py checks that it is up to date and that :data:`_KERNELS` covers
the product exactly.  The kernels take plain tuples and build the named bundles inside the
compiled code (numba's dispatcher types a plain tuple in C in about a microsecond, a nested
named tuple in Python in about fifteen, on every call).  A second family from the same
generator, :data:`_MODE_KERNELS` (surface × law, Lawson scheme only), integrates a lever of 2
to 3 flexural eigenmodes (:func:`_modes_impl`); the one-mode kernels are not touched by it.
numba's IR-level ``inline="always"`` is used only for the loop, the force law and the Lawson
stage (inlining the right-hand side and the Newton solve as well made each
kernel take 45-60 s to compile for no gain at run time).
"""

from __future__ import annotations

import math
from itertools import product
from typing import NamedTuple

import numpy as np

from tapgrowth._jit import numba
from tapgrowth.dynamics.forces import ForceParams, tip_force
from tapgrowth.dynamics.params import FORCE_LAWS, LAW_JKR, LAW_RECT, SCHEMES, SURFACE_KINDS
from tapgrowth.errors import ParameterError

__all__ = [
    "DEFAULT_SCHEME",
    "N_OUT",
    "OUT_COLUMNS",
    "SCHEMES",
    "Drive",
    "KernelArgs",
    "Steps",
    "SurfaceParams",
    "kernel_source",
    "run_segments",
]

# SCHEMES (integrating-factor Lawson RK4 and classical RK4) is declared with the other
# registries in tapgrowth.dynamics.params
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
    "contact",  # fraction of time in contact (gap ≤ a0, or the JKR neck holds)
    "u_end",  # scaled time at the end of the block
    "h_end",  # surface height at the end of the block
    "max_h",
    "min_h",
    "peak_repulsive_force",  # the largest signed force on the tip (its most repulsive value)
)
N_OUT = len(OUT_COLUMNS)
# the index of each column (tests check them against OUT_COLUMNS)
(
    COL_ZC, COL_X, COL_Y, COL_MEAN_X, COL_MIN_GAP, COL_PEAK_FORCE, COL_E_TS, COL_VIRIAL,
    COL_MEAN_H, COL_E_DRIVE, COL_E_DAMP, COL_MEAN_FS, COL_MEAN_FS_ATTR, COL_RESIDENCE,
    COL_CONTACT, COL_U_END, COL_H_END, COL_MAX_H, COL_MIN_H, COL_PEAK_REPULSIVE_FORCE,
) = range(N_OUT)  # fmt: skip

# surface codes (SURFACE_KINDS)
_RIGID, _KV, _SLS = SURFACE_KINDS["rigid"], SURFACE_KINDS["kelvin-voigt"], SURFACE_KINDS["sls"]


class Steps(NamedTuple):
    """Counts of a run: drive periods per segment, skipped periods, periods per recorded
    block, steps per period."""

    periods: int
    skip: int
    avg: int
    per_period: int


class SurfaceParams(NamedTuple):
    """The surface in kernel units: τ̂ = ω τ_N, 1/τ̂ (0 for a rigid surface), ĵ = k J0,
    ĵ_g = k J_g, and whether the surface feels only the attraction."""

    tau: float
    itau: float
    jj: float
    jg: float
    attract_only: bool


class Drive(NamedTuple):
    """The oscillator in kernel units: Ω = ω0/ω, Q, f_d = F_d/(k A_f)."""

    om: float
    q: float
    fd: float


class KernelArgs(NamedTuple):
    """Everything a kernel takes: the carried state [x, x', h_v, h_g, in_contact] (updated in
    place), the segment starts zc/A_f, the rate dzc/du, the counts, the force law's and the
    surface's coefficients, the drive, and the output rows."""

    state: np.ndarray
    zc_start: np.ndarray
    zc_rate: float
    steps: Steps
    force: ForceParams
    surface: SurfaceParams
    drive: Drive
    out: np.ndarray


@numba.njit(cache=True, error_model="numpy")
def _solve_glassy(
    law: int, dbase: float, hg0: float, fp: ForceParams, sp: SurfaceParams, inc: bool
) -> float:
    """Newton for h_g = ĵ_g f_s(dbase − h_g), f_s = −(elastic or attractive force on the tip)."""
    jg = sp.jg
    if jg == 0.0:
        return 0.0
    hg = hg0
    for _ in range(30):
        f, fa, _, df, dfa = tip_force(law, dbase - hg, fp, inc, 0, 0)
        if sp.attract_only:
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
    law: int,
    x: float,
    v: float,
    hv: float,
    hg: float,
    zc: float,
    zr: float,
    fp: ForceParams,
    sp: SurfaceParams,
    br: tuple[bool, int, int],
) -> tuple[float, float, float, float, float, float]:
    """Tip-sample part of the right-hand side at one state: (f_ts, gap, h_v', f_s, f_s_attr,
    h_g).  ``kind`` and ``law`` are compile-time constants in the specialised kernels;
    ``br`` = (in_contact, side, lv) the JKR contact state and a held branch of the law (see
    :func:`tapgrowth.dynamics.forces.tip_force`)."""
    inc, side, lv = br
    tau, itau, jj = sp.tau, sp.itau, sp.jj
    if kind == _RIGID:
        d = zc + x
        f, fa, b, _, _ = tip_force(law, d, fp, inc, side, lv)
        # the non-contact path ends at the van der Waals division: no viscous term to add
        fts = f - b * (v + zr) if (side != 0 or b != 0.0) else f
        return fts, d, 0.0, -fts, -fa, hg
    if kind == _KV:
        d = zc + x - hv
        f, fa, b, _, _ = tip_force(law, d, fp, inc, side, lv)
        if sp.attract_only:
            hvd = (-jj * fa - hv) * itau
            fts = f - b * (v + zr - hvd)
            return fts, d, hvd, -fa, -fa, hg
        if b == 0.0:  # no viscous term: no division by τ̂ + ĵ b on the dependency chain
            return f, d, (-jj * f - hv) * itau, -f, -fa, hg
        hvd = (jj * (-f + b * (v + zr)) - hv) / (tau + jj * b)
        fts = f - b * (v + zr - hvd)
        return fts, d, hvd, -fts, -fa, hg
    hg = _solve_glassy(law, zc + x - hv, hg, fp, sp, inc)
    d = zc + x - hv - hg
    f, fa, b, _, _ = tip_force(law, d, fp, inc, side, lv)
    jv = jj - sp.jg
    fel = fa if sp.attract_only else f
    hvd0 = (-jv * fel - hv) * itau
    fts = f - b * (v + zr - hvd0)
    fs = -fa if sp.attract_only else -fts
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
    cs: tuple[float, float, float],
    v: tuple[float, float, float, float],
    f: tuple[float, float, float, float],
    s: tuple[float, float, float, float],
    a: tuple[float, float, float, float],
    h: tuple[float, float, float, float],
) -> tuple[float, float, float, float, float, float]:
    """Step means with the RK4-stage (Simpson) weights 1, 2, 2, 1 over 6 of f_ts x',
    f_d cos u x', x'², f_s, f_s,attr and h, from their values at the four stages (``cs`` the
    drive cos u at the start, the middle and the end of the step)."""
    c0, ch, c1 = cs
    v1, v2, v3, v4 = v
    f1, f2, f3, f4 = f
    s1, s2, s3, s4 = s
    a1, a2, a3, a4 = a
    h1, h2, h3, h4 = h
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
    law: int,
    y: tuple[float, float, float],
    k1: tuple[float, float, float],
    zs: tuple[float, float, float],
    fp: ForceParams,
    sp: SurfaceParams,
    br: tuple[bool, int, int],
    lw: tuple[
        float, float, tuple[float, float, float, float], tuple[float, float, float, float],
        float, float,
    ],
    xps: tuple[float, float, float, float, float, float],
) -> tuple[
    float, float, float, float, float, float, float, float, float, float, float,
    float, float, float, float, float, float, float, float, float, float, float,
]:  # fmt: skip
    """One integrating-factor (Lawson) RK4 step of length ``dl`` from the state
    ``y`` = (x, x', h_v) whose first stage ``k1`` = (f_ts, h_v', h_g) is given; ``zs`` =
    (zc at the middle and the end of the step, dzc/du), ``br`` as in :func:`_rhs`,
    ``lw`` = (Ω², dl, E, F, gh, gf) with E/F row-major, ``xps`` = (x_p, v_p) at the start,
    the middle and the end of the step.

    On the deviation η = (x − x_p, x' − v_p) from the drive's particular solution,
    η' = A η + (0, Ω² f_ts) with E = e^{A dl/2}, F = e^{A dl}: η₂ = E(η + dl/2 N₁),
    η₃ = E η + dl/2 N₂, η₄ = F η + dl E N₃, η⁺ = F η + dl/6 (F N₁ + 2E(N₂ + N₃) + N₄); N has
    only a velocity component, so E N is the second column of E times a scalar, and the third
    position stage x₃ = x_p + (E η)ₓ needs no force at all.  The surface height the same way
    with the scalar factors gh = e^{−dl/2τ̂}, gf = e^{−dl/τ̂} on N_h = h_v' + h_v/τ̂.  Returns
    (x⁺, x'⁺, h_v⁺) and the stage values 2-4 (x', h_v, f_ts, f_s, f_s,attr, h_g) and h_v'(4).
    """
    x, v, hv = y
    fts, k1h, hg1 = k1
    zh, z1, zr = zs
    om2, dl, em, fm, gh, gf = lw
    itau = sp.itau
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
    fts2, _, k2h, fs2, fsa2, hg2 = _rhs(kind, law, x2, v2, h2, hg1, zh, zr, fp, sp, br)
    v3 = (vph + ahv) + (hdl * om2) * fts2
    n2h = k2h + h2 * itau
    h3 = gh * hv + hdl * n2h
    fts3, _, k3h, fs3, fsa3, hg3 = _rhs(kind, law, x3, v3, h3, hg2, zh, zr, fp, sp, br)
    x4 = (xp1 + afx) + (dl * e12 * om2) * fts3
    v4 = (vp1 + afv) + (dl * e22 * om2) * fts3
    n3h = k3h + h3 * itau
    h4 = gf * hv + (dl * gh) * n3h
    fts4, _, k4h, fs4, fsa4, hg4 = _rhs(kind, law, x4, v4, h4, hg3, z1, zr, fp, sp, br)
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
    law: int,
    y: tuple[float, float, float, float],
    k1: tuple[float, float, float, float, float],
    seg: tuple[float, float, float, float, float],
    br: tuple[bool, int, int],
    fp: ForceParams,
    sp: SurfaceParams,
    osc: tuple[float, float, float, float, float],
) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """A Lawson step of length Δ split at θΔ, where the gap meets a switch of the force law:
    the first sub-step on the branch ``side`` of the start (its first stage ``k1`` =
    (f_ts, h_v', f_s, f_s,attr, h_g), given, is the regular step's), the second on the other
    one.  ``y`` = (x, x', h_v, h_g), ``seg`` = (zc, dzc/du, u at the start, Δ, θ),
    ``br`` = (in_contact, side, lv), ``osc`` = (Ω², Ω/Q, Re X, Im X, f_d).  Returns
    (x, x', h_v, h_g) at the end and the θ-weighted Simpson means of the recorded integrands
    (see :func:`_simpson`)."""
    x, v, hv, hg = y
    zc, zr, u0, du, th = seg
    inc, side, lv = br
    om2, oq, xre, xim, fd = osc
    itau = sp.itau
    out_fv = out_dr = out_v2 = out_fs = out_fsa = out_h = 0.0
    ua = u0
    za = zc
    fa1, ka1, sa1, aa1, ga1 = k1
    sd = side
    for part in range(2):
        w = th if part == 0 else 1.0 - th
        dl = w * du
        if part == 1:
            fa1, _, ka1, sa1, aa1, ga1 = _rhs(
                kind, law, x, v, hv, hg, za, zr, fp, sp, (inc, sd, lv)
            )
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
            kind, law, (x, v, hv), (fa1, ka1, ga1), (za + 0.5 * dl * zr, za + dl * zr, zr), fp,
            sp, (inc, sd, lv), (om2, dl, (e11, e12, e21, e22), (f11, f12, f21, f22), gh, gf), (
                xre * cs0 - xim * sn0, -xre * sn0 - xim * cs0,
                xre * csh - xim * snh, -xre * snh - xim * csh,
                xre * cs1 - xim * sn1, -xre * sn1 - xim * cs1,
            ),
        )  # fmt: skip
        p_fv, p_dr, p_v2, p_fs, p_fsa, p_h = _simpson(
            fd, (cs0, csh, cs1), (v, v2, v3, v4), (fa1, f2, f3, f4), (sa1, s2, s3, s4),
            (aa1, a2, a3, a4), (hv + ga1, h2 + g2, h3 + g3, h4 + g4),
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
def _run_impl(a: KernelArgs, kind: int, law: int, ifrk4: bool) -> int:
    """The time loop (see :func:`run_segments`); ``kind`` (the surface), ``law`` (the compiled
    force law) and ``ifrk4`` (the scheme) are literal constants of the specialised kernel that
    inlines it."""
    state, zc_start, zc_rate, steps, fp, sp, drive, out = a
    n_periods, n_skip, n_avg, n_steps = steps
    om, q, fd = drive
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
    a0 = fp.a0
    dc = fp.dc
    brk = fp.jkr_break
    itau = sp.itau
    x = state[0]
    v = state[1]
    hv = state[2]
    hg = state[3]
    inc = state.size > 4 and state[4] != 0.0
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
    lw = (om2, du, (e11, e12, e21, e22), (f11, f12, f21, f22), gh, gf)
    osc = (om2, oq, xre, xim, fd)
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
    top = -1e300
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
                top = -1e300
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
                    kind, law, x, v, hv, hg, zc, zc_rate, fp, sp, (inc, 0, 0)
                )
                if law == LAW_JKR:
                    # the contact state of this step: the branch the first stage evaluated
                    inc = d <= a0 or (inc and d <= brk)
                if ifrk4:
                    (
                        x_new, v_new, hv_new, v2, h2, fts2, fs2, fsa2, hg2,
                        v3, h3, fts3, fs3, fsa3, hg3, v4, h4, fts4, fs4, fsa4, hg4, k4h,
                    ) = _lawson(
                        kind, law, (x, v, hv), (fts, k1h, hg1), (zh, z1, zc_rate), fp, sp,
                        (inc, 0, 0), lw, (
                            xptab[2 * i], vptab[2 * i], xptab[2 * i + 1], vptab[2 * i + 1],
                            xptab[2 * i + 2], vptab[2 * i + 2],
                        ),
                    )  # fmt: skip
                    # a step across a switch of the force law (a0; d_c of the rectangular law;
                    # the neck's break of JKR) is redone as two sub-steps that meet on the
                    # switch, each with one branch (not for an SLS with a glassy part, which
                    # makes the gap an implicit function)
                    d_end = z1 + x_new if kind == _RIGID else z1 + x_new - hv_new
                    can_split = kind != _SLS or sp.jg == 0.0
                    if law == LAW_JKR:
                        lev = brk if inc else a0
                        lv = 1 if inc else 0
                        crossed = can_split and (d - lev) * (d_end - lev) < 0.0
                    else:
                        lev = a0
                        crossed = can_split and (d - a0) * (d_end - a0) < 0.0
                        lv = 0
                        if (
                            law == LAW_RECT
                            and can_split
                            and not crossed
                            and (d - dc) * (d_end - dc) < 0.0
                        ):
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
                            kind, law, (x, v, hv, hg), (fts, k1h, fs, fsa, hg1),
                            (zc, zc_rate, u0, du, th), (inc, side, lv), fp, sp, osc,
                        )  # fmt: skip
                        hg4 = hg_new
                else:
                    # classical RK4 written for x'' = a(x, x'): the position stages
                    # x + Δ/2 v2 = x + Δ/2 v + Δ²/4 k1v etc. regrouped so that each one is a
                    # single multiply-add away from the force before it (same scheme, shorter
                    # dependency chain)
                    br = (inc, 0, 0)
                    xh = x + hdu * v
                    k1v = (om2fd * c0 - oq * v - om2 * x) + om2 * fts
                    v2 = v + hdu * k1v
                    h2 = hv + hdu * k1h
                    fts2, _, k2h, fs2, fsa2, hg2 = _rhs(
                        kind, law, xh, v2, h2, hg1, zh, zc_rate, fp, sp, br
                    )
                    x3 = xh + hdu2 * k1v
                    k2v = (om2fd * ch - oq * v2 - om2 * xh) + om2 * fts2
                    v3 = v + hdu * k2v
                    h3 = hv + hdu * k2h
                    fts3, _, k3h, fs3, fsa3, hg3 = _rhs(
                        kind, law, x3, v3, h3, hg2, zh, zc_rate, fp, sp, br
                    )
                    x4 = (x + du * v) + duh * k2v
                    k3v = (om2fd * ch - oq * v3 - om2 * x3) + om2 * fts3
                    v4 = v + du * k3v
                    h4 = hv + du * k3h
                    fts4, _, k4h, fs4, fsa4, hg4 = _rhs(
                        kind, law, x4, v4, h4, hg3, z1, zc_rate, fp, sp, br
                    )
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
                    if d <= a0 or inc:
                        n_con += 1
                    if d < min_d:
                        min_d = d
                    if abs(fts) > abs(peak):
                        peak = fts
                    if fts > top:
                        top = fts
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
                            fd, (c0, ch, c1), (v, v2, v3, v4), (fts, fts2, fts3, fts4),
                            (fs, fs2, fs3, fs4), (fsa, fsa2, fsa3, fsa4),
                            (hv + hg1, h2 + hg2, h3 + hg3, h4 + hg4),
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
                    if kind != _RIGID:
                        hv = hv_new
                else:
                    # x + Δ/6 (v + 2 v2 + 2 v3 + v4) = x + Δ v + Δ²/6 (k1v + k2v + k3v)
                    x = ((x + du * v) + du26 * (k1v + k2v)) + du26 * k3v
                    v += du6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
                    if kind != _RIGID:
                        hv += du6 * (k1h + 2.0 * k2h + 2.0 * k3h + k4h)
                hg = hg4
            if rec and (p - n_skip + 1) % n_avg == 0:
                n = float(n_acc)
                cycles = n / n_steps
                out[row, COL_ZC] = s_zc / n
                out[row, COL_X] = 2.0 * s_xc / n
                out[row, COL_Y] = 2.0 * s_xs / n
                out[row, COL_MEAN_X] = s_x / n
                out[row, COL_MIN_GAP] = min_d
                out[row, COL_PEAK_FORCE] = peak
                out[row, COL_PEAK_REPULSIVE_FORCE] = top
                out[row, COL_E_TS] = -s_fv * du / cycles
                out[row, COL_VIRIAL] = s_fx / n
                out[row, COL_MEAN_H] = s_h / n
                out[row, COL_E_DRIVE] = s_dr * du / cycles
                out[row, COL_E_DAMP] = s_v2 * inv_qo * du / cycles
                out[row, COL_MEAN_FS] = s_fs / n
                out[row, COL_MEAN_FS_ATTR] = s_fsa / n
                out[row, COL_RESIDENCE] = n_res / n
                out[row, COL_CONTACT] = n_con / n
                out[row, COL_U_END] = (p + 1) * 2.0 * math.pi
                out[row, COL_H_END] = hv + hg
                out[row, COL_MAX_H] = max_h
                out[row, COL_MIN_H] = min_h
                row += 1
        # a segment's time origin restarts; the drive phase restarts with it (whole periods)
    state[0] = x
    state[1] = v
    state[2] = hv
    state[3] = hg
    if state.size > 4:
        state[4] = 1.0 if inc else 0.0
    return row


_Ints4 = tuple[int, int, int, int]
_Float3 = tuple[float, float, float]
_Surf = tuple[float, float, float, float, bool]


# ---- the cantilever of 1 to 3 flexural eigenmodes (the multi-mode kernels) ----------------
#
# Modes j = 1..n of x_j'' + (Ω_j/Q_j) x_j' + Ω_j² x_j = Ω_j² κ_j [δ_j1 f_d cos u + f_ts],
# κ_j = k_1/k_j, tip deflection x = Σ_j x_j (the modal equations of Rodríguez & García, Appl.
# Phys. Lett. 80, 1646 (2002); one mode is the point-mass equation above).  The force and the
# surface see only the sums x = Σ x_j and x' = Σ x_j', and the Lawson stages are linear in the
# forces, so a multi-mode step is the one-mode step with the sums of the modes' propagated
# deviations and the coefficients Σ_j e_j Ω_j² κ_j: the chain of force evaluations is the
# same; the modes are updated one by one at the end of the step.


@numba.njit(cache=True, error_model="numpy")
def _lawson_modes(
    kind: int,
    law: int,
    xv: tuple[np.ndarray, np.ndarray, float],
    k1: tuple[float, float, float],
    zs: tuple[float, float, float],
    fp: ForceParams,
    sp: SurfaceParams,
    br: tuple[bool, int, int],
    lw: tuple[float, np.ndarray, np.ndarray, np.ndarray, float, float],
    xps: tuple[float, float, float, float, float, float],
    work: np.ndarray,
) -> tuple[
    float, float, float, float, float, float, float, float, float, float, float,
    float, float, float, float, float, float, float, float, float, float, float,
]:  # fmt: skip
    """One Lawson RK4 step of the multi-mode lever (:func:`_lawson` for n modes).  ``xv`` =
    (x_j, x_j', h_v), ``lw`` = (dl, E, F, c, gh, gf) with E/F the rows (row-major 2×2) of
    e^{A_j dl/2}, e^{A_j dl} and c_j = Ω_j² κ_j; ``xps`` the first mode's particular solution
    (x_p, v_p) at the start, the middle and the end of the step (the others are not driven).
    ``work`` (8 × n) receives in rows 0-3 the new x_j, x_j' and the stage velocities x_j'(2),
    x_j'(3), x_j'(4) in rows 4-6.  Returns what :func:`_lawson` returns, with x, x' the sums
    over the modes (x⁺ and x'⁺ the sums of the new mode states)."""
    x, v, hv = xv
    fts, k1h, hg1 = k1
    zh, z1, zr = zs
    dl, em, fm, cf, gh, gf = lw
    itau = sp.itau
    nm = x.size
    hdl = 0.5 * dl
    dl6 = dl / 6.0
    s3x = shv = s4x = s4v = se12 = se22 = scf = 0.0
    for j in range(nm):
        if j == 0:
            xp0, vp0, xph, vph, xp1, vp1 = xps
        else:
            xp0 = vp0 = xph = vph = xp1 = vp1 = 0.0
        px = x[j] - xp0
        pv = v[j] - vp0
        bhx = xph + (em[j, 0] * px + em[j, 1] * pv)
        bhv = vph + (em[j, 2] * px + em[j, 3] * pv)
        bfx = xp1 + (fm[j, 0] * px + fm[j, 1] * pv)
        bfv = vp1 + (fm[j, 2] * px + fm[j, 3] * pv)
        work[0, j] = bhv
        work[1, j] = bfx
        work[2, j] = bfv
        s3x += bhx
        shv += bhv
        s4x += bfx
        s4v += bfv
        se12 += em[j, 1] * cf[j]
        se22 += em[j, 3] * cf[j]
        scf += cf[j]
    x3 = s3x
    x2 = x3 + (hdl * se12) * fts
    v2 = shv + (hdl * se22) * fts
    n1h = k1h + hv * itau
    h2 = gh * (hv + hdl * n1h)
    fts2, _, k2h, fs2, fsa2, hg2 = _rhs(kind, law, x2, v2, h2, hg1, zh, zr, fp, sp, br)
    v3 = shv + (hdl * scf) * fts2
    n2h = k2h + h2 * itau
    h3 = gh * hv + hdl * n2h
    fts3, _, k3h, fs3, fsa3, hg3 = _rhs(kind, law, x3, v3, h3, hg2, zh, zr, fp, sp, br)
    x4 = s4x + (dl * se12) * fts3
    v4 = s4v + (dl * se22) * fts3
    n3h = k3h + h3 * itau
    h4 = gf * hv + (dl * gh) * n3h
    fts4, _, k4h, fs4, fsa4, hg4 = _rhs(kind, law, x4, v4, h4, hg3, z1, zr, fp, sp, br)
    n4h = k4h + h4 * itau
    f23 = fts2 + fts3
    x_new = v_new = 0.0
    for j in range(nm):
        bhv = work[0, j]
        bfx = work[1, j]
        bfv = work[2, j]
        c = cf[j]
        xn = bfx + (dl6 * c) * (fm[j, 1] * fts + 2.0 * em[j, 1] * f23)
        vn = bfv + (dl6 * c) * (fm[j, 3] * fts + 2.0 * em[j, 3] * f23 + fts4)
        work[4, j] = bhv + (hdl * em[j, 3] * c) * fts
        work[5, j] = bhv + (hdl * c) * fts2
        work[6, j] = bfv + (dl * em[j, 3] * c) * fts3
        work[0, j] = xn
        work[1, j] = vn
        x_new += xn
        v_new += vn
    hv_new = gf * hv + dl6 * (gf * n1h + 2.0 * gh * (n2h + n3h) + n4h)
    return (
        x_new, v_new, hv_new, v2, h2, fts2, fs2, fsa2, hg2,
        v3, h3, fts3, fs3, fsa3, hg3, v4, h4, fts4, fs4, fsa4, hg4, k4h,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _mode_energy(
    fd: float, cs: tuple[float, float, float], v: np.ndarray, work: np.ndarray, dmp: np.ndarray
) -> tuple[float, float]:
    """The Simpson (RK4-stage) means over a step of the drive input f_d cos u x_1' (the drive
    acts on the first mode) and of the damping loss Σ_j w_j x_j'², w_j = 1/(κ_j Ω_j Q_j), from
    the modes' velocities at the start (``v``) and at the stages 2-4 (rows 4-6 of ``work``)."""
    c0, ch, c1 = cs
    dr = fd * (c0 * v[0] + 2.0 * ch * (work[4, 0] + work[5, 0]) + c1 * work[6, 0]) / 6.0
    dm = 0.0
    for j in range(v.size):
        a, b, c = work[4, j], work[5, j], work[6, j]
        dm += dmp[j] * (v[j] * v[j] + 2.0 * a * a + 2.0 * b * b + c * c) / 6.0
    return dr, dm


@numba.njit(cache=True, error_model="numpy")
def _mode_propagators(
    om2: np.ndarray, oq: np.ndarray, dl: float, em: np.ndarray, fm: np.ndarray
) -> None:
    """e^{A_j dl/2} and e^{A_j dl} of every mode (rows of ``em`` and ``fm``, row-major)."""
    for j in range(om2.size):
        em[j, 0], em[j, 1], em[j, 2], em[j, 3] = _expm2(0.0, 1.0, -om2[j], -oq[j], 0.5 * dl)
        fm[j, 0], fm[j, 1], fm[j, 2], fm[j, 3] = _expm2(0.0, 1.0, -om2[j], -oq[j], dl)


@numba.njit(cache=True, error_model="numpy")
def _split_step_modes(
    kind: int,
    law: int,
    xv: tuple[np.ndarray, np.ndarray, float, float],
    k1: tuple[float, float, float, float, float],
    seg: tuple[float, float, float, float, float],
    br: tuple[bool, int, int],
    fp: ForceParams,
    sp: SurfaceParams,
    osc: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float, float, float],
    work: np.ndarray,
) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """:func:`_split_step` for the multi-mode lever: the step split at θΔ where the gap meets
    a switch of the force law.  ``xv`` = (x_j, x_j', h_v, h_g), updated in place;
    ``osc`` = (Ω_j², Ω_j/Q_j, c_j, w_j, Re X, Im X, f_d), X the first mode's particular
    solution.  Returns (Σ x_j, Σ x_j', h_v, h_g) at the end and the θ-weighted Simpson means
    (the drive and the damping as :func:`_mode_energy`)."""
    x, v, hv, hg = xv
    zc, zr, u0, du, th = seg
    inc, side, lv = br
    om2, oq, cf, dmp, xre, xim, fd = osc
    nm = x.size
    itau = sp.itau
    em = np.empty((nm, 4))
    fm = np.empty((nm, 4))
    out_fv = out_dr = out_v2 = out_fs = out_fsa = out_h = 0.0
    ua = u0
    za = zc
    fa1, ka1, sa1, aa1, ga1 = k1
    sd = side
    xs = 0.0
    vs = 0.0
    for part in range(2):
        w = th if part == 0 else 1.0 - th
        dl = w * du
        xs = 0.0
        vs = 0.0
        for j in range(nm):
            xs += x[j]
            vs += v[j]
        if part == 1:
            fa1, _, ka1, sa1, aa1, ga1 = _rhs(
                kind, law, xs, vs, hv, hg, za, zr, fp, sp, (inc, sd, lv)
            )
        _mode_propagators(om2, oq, dl, em, fm)
        gh = math.exp(-0.5 * dl * itau)
        gf = math.exp(-dl * itau)
        cs0, sn0 = math.cos(ua), math.sin(ua)
        csh, snh = math.cos(ua + 0.5 * dl), math.sin(ua + 0.5 * dl)
        cs1, sn1 = math.cos(ua + dl), math.sin(ua + dl)
        (
            xs_n, vs_n, hv_n, v2, h2, f2, s2, a2, g2, v3, h3, f3, s3, a3, g3, v4, h4, f4, s4, a4,
            g4, _,
        ) = _lawson_modes(
            kind, law, (x, v, hv), (fa1, ka1, ga1), (za + 0.5 * dl * zr, za + dl * zr, zr), fp,
            sp, (inc, sd, lv), (dl, em, fm, cf, gh, gf), (
                xre * cs0 - xim * sn0, -xre * sn0 - xim * cs0,
                xre * csh - xim * snh, -xre * snh - xim * csh,
                xre * cs1 - xim * sn1, -xre * sn1 - xim * cs1,
            ), work,
        )  # fmt: skip
        p_fv, _, _, p_fs, p_fsa, p_h = _simpson(
            fd, (cs0, csh, cs1), (vs, v2, v3, v4), (fa1, f2, f3, f4), (sa1, s2, s3, s4),
            (aa1, a2, a3, a4), (hv + ga1, h2 + g2, h3 + g3, h4 + g4),
        )  # fmt: skip
        p_dr, p_v2 = _mode_energy(fd, (cs0, csh, cs1), v, work, dmp)
        out_fv += w * p_fv
        out_dr += w * p_dr
        out_v2 += w * p_v2
        out_fs += w * p_fs
        out_fsa += w * p_fsa
        out_h += w * p_h
        for j in range(nm):
            x[j] = work[0, j]
            v[j] = work[1, j]
        xs, vs = xs_n, vs_n
        hv, hg = hv_n, g4
        ua += dl
        za += dl * zr
        sd = -side
    return xs, vs, hv, hg, out_fv, out_dr, out_v2, out_fs, out_fsa, out_h


@numba.njit(cache=True, error_model="numpy", inline="always")
def _modes_impl(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    fp: ForceParams,
    sp: SurfaceParams,
    modes: np.ndarray,
    fd: float,
    out: np.ndarray,
    kind: int,
    law: int,
) -> int:
    """The time loop of the multi-mode lever (Lawson RK4, as :func:`_run_impl` with
    ``ifrk4``): ``state`` = [x_1..x_n, x_1'..x_n', h_v, h_g, in_contact] (in place),
    ``modes`` rows (Ω_j, Q_j, κ_j = k_1/k_j), the drive f_d on the first mode; ``kind`` and
    ``law`` literal constants of the specialised kernel that inlines it.  The columns as
    :func:`_run_impl`: lock-in, mean and virial of the tip deflection Σ x_j, the drive input of
    the first mode and the damping loss Σ_j (k_j/k_1)/(Ω_j Q_j) ∫x_j'² du."""
    n_periods, n_skip, n_avg, n_steps = steps
    nm = modes.shape[0]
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
    a0 = fp.a0
    dc = fp.dc
    brk = fp.jkr_break
    itau = sp.itau
    om2 = np.empty(nm)
    oq = np.empty(nm)
    cf = np.empty(nm)
    dmp = np.empty(nm)
    x = np.empty(nm)
    v = np.empty(nm)
    for j in range(nm):
        om, q, kr = modes[j, 0], modes[j, 1], modes[j, 2]
        om2[j] = om * om
        oq[j] = om / q
        cf[j] = om * om * kr
        dmp[j] = 1.0 / (kr * om * q)
        x[j] = state[j]
        v[j] = state[nm + j]
    hv = state[2 * nm]
    hg = state[2 * nm + 1]
    inc = state.size > 2 * nm + 2 and state[2 * nm + 2] != 0.0
    em = np.empty((nm, 4))
    fm = np.empty((nm, 4))
    _mode_propagators(om2, oq, du, em, fm)
    gh = math.exp(-hdu * itau)
    gf = math.exp(-du * itau)
    om2fd = om2[0] * fd
    dre = om2[0] - 1.0
    den = dre * dre + oq[0] * oq[0]
    xre = om2fd * dre / den
    xim = -om2fd * oq[0] / den
    osc = (om2, oq, cf, dmp, xre, xim, fd)
    lw = (du, em, fm, cf, gh, gf)
    xptab = np.empty(two_n + 1)
    vptab = np.empty(two_n + 1)
    for j in range(two_n + 1):
        xptab[j] = xre * ctab[j] - xim * stab[j]
        vptab[j] = -xre * stab[j] - xim * ctab[j]
    work = np.empty((8, nm))
    p_fv = p_dr = p_v2 = p_fs = p_fsa = p_h = 0.0
    row = 0
    s_zc = s_xc = s_xs = s_x = s_fv = s_fx = s_h = s_dr = s_v2 = s_fs = s_fsa = 0.0
    n_res = n_con = 0
    min_d = 1e300
    peak = 0.0
    top = -1e300
    max_h = -1e300
    min_h = 1e300
    n_acc = 0
    for seg in range(zc_start.size):
        zc0 = zc_start[seg]
        for p in range(n_periods):
            rec = p >= n_skip
            if rec and (p - n_skip) % n_avg == 0:
                s_zc = s_xc = s_xs = s_x = s_fv = s_fx = s_h = s_dr = s_v2 = s_fs = s_fsa = 0.0
                n_res = n_con = 0
                min_d = 1e300
                peak = 0.0
                top = -1e300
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
                xs = 0.0
                vs = 0.0
                for j in range(nm):
                    xs += x[j]
                    vs += v[j]
                fts, d, k1h, fs, fsa, hg1 = _rhs(
                    kind, law, xs, vs, hv, hg, zc, zc_rate, fp, sp, (inc, 0, 0)
                )
                if law == LAW_JKR:
                    inc = d <= a0 or (inc and d <= brk)
                (
                    xs_new, vs_new, hv_new, v2, h2, fts2, fs2, fsa2, hg2,
                    v3, h3, fts3, fs3, fsa3, hg3, v4, h4, fts4, fs4, fsa4, hg4, k4h,
                ) = _lawson_modes(
                    kind, law, (x, v, hv), (fts, k1h, hg1), (zh, z1, zc_rate), fp, sp,
                    (inc, 0, 0), lw, (
                        xptab[2 * i], vptab[2 * i], xptab[2 * i + 1], vptab[2 * i + 1],
                        xptab[2 * i + 2], vptab[2 * i + 2],
                    ), work,
                )  # fmt: skip
                d_end = z1 + xs_new if kind == _RIGID else z1 + xs_new - hv_new
                can_split = kind != _SLS or sp.jg == 0.0
                if law == LAW_JKR:
                    lev = brk if inc else a0
                    lv = 1 if inc else 0
                    crossed = can_split and (d - lev) * (d_end - lev) < 0.0
                else:
                    lev = a0
                    crossed = can_split and (d - a0) * (d_end - a0) < 0.0
                    lv = 0
                    if (
                        law == LAW_RECT
                        and can_split
                        and not crossed
                        and (d - dc) * (d_end - dc) < 0.0
                    ):
                        lev = dc
                        crossed = True
                        lv = 1
                if rec and not crossed:
                    p_fv, _, _, p_fs, p_fsa, p_h = _simpson(
                        fd, (c0, ch, c1), (vs, v2, v3, v4), (fts, fts2, fts3, fts4),
                        (fs, fs2, fs3, fs4), (fsa, fsa2, fsa3, fsa4),
                        (hv + hg1, h2 + hg2, h3 + hg3, h4 + hg4),
                    )  # fmt: skip
                    p_dr, p_v2 = _mode_energy(fd, (c0, ch, c1), v, work, dmp)
                if crossed:
                    side = 1 if d > lev else -1
                    th = _crossing(
                        d - lev, d_end - lev, du * (vs + zc_rate - k1h),
                        du * (vs_new + zc_rate - k4h),
                    )  # fmt: skip
                    (
                        xs_new, vs_new, hv_new, hg4, p_fv, p_dr, p_v2, p_fs, p_fsa, p_h,
                    ) = _split_step_modes(
                        kind, law, (x, v, hv, hg), (fts, k1h, fs, fsa, hg1),
                        (zc, zc_rate, i * du, du, th), (inc, side, lv), fp, sp, osc, work,
                    )  # fmt: skip
                else:
                    for j in range(nm):
                        x[j] = work[0, j]
                        v[j] = work[1, j]
                if rec:
                    h = hv + hg1
                    s_zc += zc
                    s_xc += xs * c0
                    s_xs += xs * stab[2 * i]
                    s_x += xs
                    s_fx += fts * xs
                    if d <= dc:
                        n_res += 1
                    if d <= a0 or inc:
                        n_con += 1
                    if d < min_d:
                        min_d = d
                    if abs(fts) > abs(peak):
                        peak = fts
                    if fts > top:
                        top = fts
                    if h > max_h:
                        max_h = h
                    if h < min_h:
                        min_h = h
                    n_acc += 1
                    s_fv += p_fv
                    s_dr += p_dr
                    s_v2 += p_v2
                    s_fs += p_fs
                    s_fsa += p_fsa
                    s_h += p_h
                if kind != _RIGID:
                    hv = hv_new
                hg = hg4
            if rec and (p - n_skip + 1) % n_avg == 0:
                n = float(n_acc)
                cycles = n / n_steps
                out[row, COL_ZC] = s_zc / n
                out[row, COL_X] = 2.0 * s_xc / n
                out[row, COL_Y] = 2.0 * s_xs / n
                out[row, COL_MEAN_X] = s_x / n
                out[row, COL_MIN_GAP] = min_d
                out[row, COL_PEAK_FORCE] = peak
                out[row, COL_PEAK_REPULSIVE_FORCE] = top
                out[row, COL_E_TS] = -s_fv * du / cycles
                out[row, COL_VIRIAL] = s_fx / n
                out[row, COL_MEAN_H] = s_h / n
                out[row, COL_E_DRIVE] = s_dr * du / cycles
                out[row, COL_E_DAMP] = s_v2 * du / cycles
                out[row, COL_MEAN_FS] = s_fs / n
                out[row, COL_MEAN_FS_ATTR] = s_fsa / n
                out[row, COL_RESIDENCE] = n_res / n
                out[row, COL_CONTACT] = n_con / n
                out[row, COL_U_END] = (p + 1) * 2.0 * math.pi
                out[row, COL_H_END] = hv + hg
                out[row, COL_MAX_H] = max_h
                out[row, COL_MIN_H] = min_h
                row += 1
    for j in range(nm):
        state[j] = x[j]
        state[nm + j] = v[j]
    state[2 * nm] = hv
    state[2 * nm + 1] = hg
    if state.size > 2 * nm + 2:
        state[2 * nm + 2] = 1.0 if inc else 0.0
    return row


@numba.njit(cache=True, error_model="numpy", inline="always")
def _bundle(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> KernelArgs:
    """The named bundles of a kernel call, built inside the compiled code from plain tuples:
    numba's dispatcher types a plain tuple of floats in C in about a microsecond, a nested
    named tuple in Python in about fifteen (the set-up cost of every call)."""
    return KernelArgs(
        state, zc_start, zc_rate, Steps(*steps), ForceParams(*force), SurfaceParams(*surface),
        Drive(*drive), out,
    )  # fmt: skip


def _law_names() -> dict[int, str]:
    """Each compiled force law code and the first name of FORCE_LAWS that selects it."""
    names: dict[int, str] = {}
    for name, code in FORCE_LAWS.items():
        names.setdefault(code, name)
    return names


# the parameters of a generated kernel: plain tuples, which numba's dispatcher types fast
_KERNEL_PARAMS = (
    "state: np.ndarray",
    "zc_start: np.ndarray",
    "zc_rate: float",
    "steps: _Ints4",
    "force: tuple[float, ...]",
    "surface: _Surf",
    "drive: _Float3",
    "out: np.ndarray",
)


def _kernel_name(scheme: str, surface: str, law: str) -> str:
    return "_run_" + "_".join(s.replace("-", "_") for s in (scheme, surface, law))


# the parameters of a generated multi-mode kernel
_MODE_KERNEL_PARAMS = (
    "state: np.ndarray",
    "zc_start: np.ndarray",
    "zc_rate: float",
    "steps: _Ints4",
    "force: tuple[float, ...]",
    "surface: _Surf",
    "modes: np.ndarray",
    "fd: float",
    "out: np.ndarray",
)


def _mode_kernel_name(surface: str, law: str) -> str:
    return "_modes_" + "_".join(s.replace("-", "_") for s in (surface, law))


def _mode_kernel_product() -> list[tuple[str, str]]:
    """(surface name, law name) of every multi-mode kernel (the Lawson scheme only)."""
    return list(product(SURFACE_KINDS, _law_names().values()))


def _kernel_product() -> list[tuple[str, str, str]]:
    """(scheme, surface name, law name) of every kernel: SCHEMES × SURFACE_KINDS × laws."""
    return list(product(SCHEMES, SURFACE_KINDS, _law_names().values()))


def kernel_source() -> str:
    """The source of the specialised kernels, one per (scheme, surface, compiled law)."""
    blocks = []
    for scheme, surface, law in _kernel_product():
        blocks.append(
            '@numba.njit(cache=True, error_model="numpy")\n'
            f"def {_kernel_name(scheme, surface, law)}(\n"
            + "".join(f"    {arg},\n" for arg in _KERNEL_PARAMS)
            + ") -> int:\n"
            "    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)\n"
            f"    return _run_impl(a, {SURFACE_KINDS[surface]}, {FORCE_LAWS[law]}, "
            f"{scheme == 'ifrk4'})\n"
        )
    for surface, law in _mode_kernel_product():
        blocks.append(
            '@numba.njit(cache=True, error_model="numpy")\n'
            f"def {_mode_kernel_name(surface, law)}(\n"
            + "".join(f"    {arg},\n" for arg in _MODE_KERNEL_PARAMS)
            + ") -> int:\n"
            "    fp, sp = ForceParams(*force), SurfaceParams(*surface)\n"
            "    return _modes_impl(state, zc_start, zc_rate, steps, fp, sp, modes, fd, out, "
            f"{SURFACE_KINDS[surface]}, {FORCE_LAWS[law]})\n"
        )
    return "\n\n".join(blocks)


# --- generated kernels: the output of kernel_source(), do not edit by hand ---
@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_rigid_vdw_dmt(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 0, 0, True)


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_rigid_rectangular(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 0, 1, True)


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_rigid_jkr(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 0, 2, True)


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_kelvin_voigt_vdw_dmt(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 1, 0, True)


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_kelvin_voigt_rectangular(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 1, 1, True)


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_kelvin_voigt_jkr(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 1, 2, True)


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_sls_vdw_dmt(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 2, 0, True)


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_sls_rectangular(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 2, 1, True)


@numba.njit(cache=True, error_model="numpy")
def _run_ifrk4_sls_jkr(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 2, 2, True)


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_rigid_vdw_dmt(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 0, 0, False)


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_rigid_rectangular(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 0, 1, False)


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_rigid_jkr(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 0, 2, False)


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_kelvin_voigt_vdw_dmt(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 1, 0, False)


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_kelvin_voigt_rectangular(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 1, 1, False)


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_kelvin_voigt_jkr(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 1, 2, False)


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_sls_vdw_dmt(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 2, 0, False)


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_sls_rectangular(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 2, 1, False)


@numba.njit(cache=True, error_model="numpy")
def _run_rk4_sls_jkr(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    drive: _Float3,
    out: np.ndarray,
) -> int:
    a = _bundle(state, zc_start, zc_rate, steps, force, surface, drive, out)
    return _run_impl(a, 2, 2, False)


@numba.njit(cache=True, error_model="numpy")
def _modes_rigid_vdw_dmt(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    modes: np.ndarray,
    fd: float,
    out: np.ndarray,
) -> int:
    fp, sp = ForceParams(*force), SurfaceParams(*surface)
    return _modes_impl(state, zc_start, zc_rate, steps, fp, sp, modes, fd, out, 0, 0)


@numba.njit(cache=True, error_model="numpy")
def _modes_rigid_rectangular(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    modes: np.ndarray,
    fd: float,
    out: np.ndarray,
) -> int:
    fp, sp = ForceParams(*force), SurfaceParams(*surface)
    return _modes_impl(state, zc_start, zc_rate, steps, fp, sp, modes, fd, out, 0, 1)


@numba.njit(cache=True, error_model="numpy")
def _modes_rigid_jkr(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    modes: np.ndarray,
    fd: float,
    out: np.ndarray,
) -> int:
    fp, sp = ForceParams(*force), SurfaceParams(*surface)
    return _modes_impl(state, zc_start, zc_rate, steps, fp, sp, modes, fd, out, 0, 2)


@numba.njit(cache=True, error_model="numpy")
def _modes_kelvin_voigt_vdw_dmt(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    modes: np.ndarray,
    fd: float,
    out: np.ndarray,
) -> int:
    fp, sp = ForceParams(*force), SurfaceParams(*surface)
    return _modes_impl(state, zc_start, zc_rate, steps, fp, sp, modes, fd, out, 1, 0)


@numba.njit(cache=True, error_model="numpy")
def _modes_kelvin_voigt_rectangular(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    modes: np.ndarray,
    fd: float,
    out: np.ndarray,
) -> int:
    fp, sp = ForceParams(*force), SurfaceParams(*surface)
    return _modes_impl(state, zc_start, zc_rate, steps, fp, sp, modes, fd, out, 1, 1)


@numba.njit(cache=True, error_model="numpy")
def _modes_kelvin_voigt_jkr(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    modes: np.ndarray,
    fd: float,
    out: np.ndarray,
) -> int:
    fp, sp = ForceParams(*force), SurfaceParams(*surface)
    return _modes_impl(state, zc_start, zc_rate, steps, fp, sp, modes, fd, out, 1, 2)


@numba.njit(cache=True, error_model="numpy")
def _modes_sls_vdw_dmt(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    modes: np.ndarray,
    fd: float,
    out: np.ndarray,
) -> int:
    fp, sp = ForceParams(*force), SurfaceParams(*surface)
    return _modes_impl(state, zc_start, zc_rate, steps, fp, sp, modes, fd, out, 2, 0)


@numba.njit(cache=True, error_model="numpy")
def _modes_sls_rectangular(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    modes: np.ndarray,
    fd: float,
    out: np.ndarray,
) -> int:
    fp, sp = ForceParams(*force), SurfaceParams(*surface)
    return _modes_impl(state, zc_start, zc_rate, steps, fp, sp, modes, fd, out, 2, 1)


@numba.njit(cache=True, error_model="numpy")
def _modes_sls_jkr(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    steps: _Ints4,
    force: tuple[float, ...],
    surface: _Surf,
    modes: np.ndarray,
    fd: float,
    out: np.ndarray,
) -> int:
    fp, sp = ForceParams(*force), SurfaceParams(*surface)
    return _modes_impl(state, zc_start, zc_rate, steps, fp, sp, modes, fd, out, 2, 2)


# --- end of generated kernels ---

# the specialised kernels by (scheme, surface code, compiled law code)
_KERNELS = {
    (scheme, SURFACE_KINDS[surface], FORCE_LAWS[law]): globals()[_kernel_name(scheme, surface, law)]
    for scheme, surface, law in _kernel_product()
}


# the multi-mode kernels by (surface code, compiled law code)
_MODE_KERNELS = {
    (SURFACE_KINDS[surface], FORCE_LAWS[law]): globals()[_mode_kernel_name(surface, law)]
    for surface, law in _mode_kernel_product()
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
    c: ForceParams,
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
    modes: np.ndarray | None = None,
) -> int:
    """Integrate segment after segment, carrying ``state`` = [x, x', h_v, h_g, in_contact]
    (in place; a state of four entries starts out of contact and does not carry it).

    ``modes`` (rows Ω_j = ω_j/ω, Q_j, κ_j = k_1/k_j of 2 to 3 flexural eigenmodes, the first
    mode first, as :meth:`~tapgrowth.dynamics.system.TappingSystem.kernel_args` builds them)
    makes the lever a sum of modes, integrated by the multi-mode kernels (Lawson scheme only;
    ``om`` and ``q`` are then the first row's); the state is then
    [x_1..x_n, x_1'..x_n', h_v, h_g, in_contact].  None (or one row): the point-mass kernels.

    Segment k starts at rest-position distance ``zc_start[k]`` and moves at ``zc_rate`` (per
    unit of u); it runs ``n_periods`` drive periods of ``n_steps`` steps, skips the first
    ``n_skip`` and records the others in blocks of ``n_avg`` periods, one row of ``out``
    (columns :data:`OUT_COLUMNS`) per block.  Returns the number of rows written.  ``law`` is
    the compiled law code (:data:`FORCE_LAWS`) and ``c`` its coefficients
    (:func:`tapgrowth.dynamics.forces.force_coefficients`); the rest as in
    :meth:`tapgrowth.dynamics.system.TappingSystem.kernel_args`.

    Dispatches to the compiled kernel specialised for the ``scheme`` (``"ifrk4"``,
    integrating-factor Lawson RK4, the linear oscillator and the surface relaxation exact, or
    ``"rk4"``, classical RK4), the surface ``kind`` and the force law: the whole time loop
    runs in that one numba function, with no branch on the model codes.
    """
    if scheme not in SCHEMES:
        raise ParameterError(f"scheme = {scheme!r}: must be one of {list(SCHEMES)}")
    try:
        kernel = _KERNELS[(scheme, int(kind), int(law))]
    except KeyError:
        if int(kind) not in SURFACE_KINDS.values():
            raise ParameterError(
                f"kind = {kind!r}: must be 0 (rigid), 1 (kelvin-voigt) or 2 (sls)"
            ) from None
        raise ParameterError(
            f"law = {law!r}: must be one of the compiled law codes {sorted(_law_names())}"
        ) from None
    t = float(tau)
    if modes is not None and len(modes) > 1:
        return _dispatch_modes(
            state, zc_start, zc_rate, (n_periods, n_skip, n_avg, n_steps), law, c, kind,
            (t, 1.0 / t if t > 0.0 else 0.0, float(jj), float(jg), bool(attract_only)), fd,
            out, scheme, modes,
        )  # fmt: skip
    return int(
        kernel(
            state,
            zc_start,
            float(zc_rate),
            (int(n_periods), int(n_skip), int(n_avg), int(n_steps)),
            tuple([float(v) for v in c]),
            (t, 1.0 / t if t > 0.0 else 0.0, float(jj), float(jg), bool(attract_only)),
            (float(om), float(q), float(fd)),
            out,
        )
    )


def _dispatch_modes(
    state: np.ndarray,
    zc_start: np.ndarray,
    zc_rate: float,
    counts: tuple[int, int, int, int],
    law: int,
    c: ForceParams,
    kind: int,
    surface: tuple[float, float, float, float, bool],
    fd: float,
    out: np.ndarray,
    scheme: str,
    modes: np.ndarray,
) -> int:
    """:func:`run_segments` on the multi-mode kernels (checked arguments)."""
    m = np.ascontiguousarray(modes, dtype=float)
    nm = m.shape[0] if m.ndim == 2 else 0
    if m.ndim != 2 or m.shape[1] != 3 or not 2 <= nm <= 3:
        raise ParameterError(
            f"modes: shape {m.shape}, needs (n, 3) rows (Ω_j, Q_j, k_1/k_j) of 2 to 3 modes"
        )
    if scheme != "ifrk4":
        raise ParameterError(
            f"scheme = {scheme!r}: {nm} eigenmodes are integrated by the Lawson scheme only "
            "(allowed: 'ifrk4')"
        )
    if state.size not in (2 * nm + 2, 2 * nm + 3):
        raise ParameterError(
            f"state: {state.size} values, needs {2 * nm + 3} for {nm} modes "
            "[x_1..x_n, x_1'..x_n', h_v, h_g, in_contact] (TappingSystem.free_state)"
        )
    return int(
        _MODE_KERNELS[(int(kind), int(law))](
            state,
            zc_start,
            float(zc_rate),
            tuple(int(v) for v in counts),
            tuple([float(v) for v in c]),
            surface,
            m,
            float(fd),
            out,
        )
    )
