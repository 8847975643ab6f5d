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

Scheme: classical fixed-step RK4 on (x, x', h_v); fourth order for smooth forces (the
convergence test), reduced at the kinks of the contact law, as any fixed-step scheme.  The drive
phase is taken from a table of cos(π j/N) so that it is exactly periodic over any run length.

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

from tapgrowth.dynamics.forces import elastic_force, viscous_coefficient

__all__ = ["N_OUT", "OUT_COLUMNS", "run_segments"]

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


@numba.njit(cache=True, error_model="numpy", inline="always")
def _deriv(
    x: float,
    v: float,
    hv: float,
    hg: float,
    zc: float,
    zr: float,
    cosu: float,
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
) -> tuple[float, float, float, float, float, float, float, float]:
    """Right-hand side at one state: (x', v', h_v', f_ts, gap, f_s, f_s_attr, h_g)."""
    if kind == 0:
        d = zc + x
        f, fa, _, _ = elastic_force(law, d, c)
        b = viscous_coefficient(d, c)
        fts = f - b * (v + zr)
        hvd = 0.0
        fs = -fts
        fsa = -fa
    elif kind == 1:
        d = zc + x - hv
        f, fa, _, _ = elastic_force(law, d, c)
        b = viscous_coefficient(d, c)
        if attract_only:
            hvd = (-jj * fa - hv) / tau
            fs = -fa
        else:
            hvd = (jj * (-f + b * (v + zr)) - hv) / (tau + jj * b)
        fts = f - b * (v + zr - hvd)
        if not attract_only:
            fs = -fts
        fsa = -fa
    else:
        hg = _solve_glassy(law, attract_only, zc + x - hv, hg, jg, c)
        d = zc + x - hv - hg
        f, fa, _, _ = elastic_force(law, d, c)
        b = viscous_coefficient(d, c)
        jv = jj - jg
        fel = fa if attract_only else f
        hvd0 = (-jv * fel - hv) / tau
        fts = f - b * (v + zr - hvd0)
        fs = -fa if attract_only else -fts
        hvd = (jv * fs - hv) / tau
        fsa = -fa
    acc = -(om / q) * v - om * om * x + om * om * (fd * cosu + fts)
    return v, acc, hvd, fts, d, fs, fsa, hg


@numba.njit(cache=True, error_model="numpy")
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
) -> int:
    """Integrate segment after segment, carrying ``state`` = [x, x', h_v, h_g] (in place).

    Segment k starts at rest-position distance ``zc_start[k]`` and moves at ``zc_rate`` (per
    unit of u); it runs ``n_periods`` drive periods of ``n_steps`` RK4 steps, skips the first
    ``n_skip`` and records the others in blocks of ``n_avg`` periods, one row of ``out``
    (columns :data:`OUT_COLUMNS`) per block.  Returns the number of rows written.
    """
    two_n = 2 * n_steps
    ctab = np.empty(two_n)
    stab = np.empty(two_n)
    for j in range(two_n):
        ctab[j] = math.cos(math.pi * j / n_steps)
        stab[j] = math.sin(math.pi * j / n_steps)
    du = 2.0 * math.pi / n_steps
    x = state[0]
    v = state[1]
    hv = state[2]
    hg = state[3]
    a0 = c[1]
    dc = c[5]
    row = 0
    inv_qo = 1.0 / (q * om)
    # accumulators
    s_zc = s_xc = s_xs = s_x = s_fv = s_fx = s_h = s_dr = s_v2 = s_fs = s_fsa = 0.0
    n_res = n_con = 0
    min_d = 1e300
    peak = 0.0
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
                max_h = -1e300
                min_h = 1e300
                n_acc = 0
            for i in range(n_steps):
                ul = (p * n_steps + i) * du
                zc = zc0 + zc_rate * ul
                c0 = ctab[2 * i]
                ch = ctab[2 * i + 1]
                c1 = ctab[(2 * i + 2) % two_n]
                k1x, k1v, k1h, fts, d, fs, fsa, hg = _deriv(
                    x,
                    v,
                    hv,
                    hg,
                    zc,
                    zc_rate,
                    c0,
                    law,
                    c,
                    kind,
                    tau,
                    jj,
                    jg,
                    attract_only,
                    om,
                    q,
                    fd,
                )
                if rec:
                    h = hv + hg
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
                zh = zc + zc_rate * 0.5 * du
                x2 = x + 0.5 * du * k1x
                v2 = v + 0.5 * du * k1v
                h2 = hv + 0.5 * du * k1h
                k2x, k2v, k2h, fts2, _, fs2, fsa2, hg2 = _deriv(
                    x2,
                    v2,
                    h2,
                    hg,
                    zh,
                    zc_rate,
                    ch,
                    law,
                    c,
                    kind,
                    tau,
                    jj,
                    jg,
                    attract_only,
                    om,
                    q,
                    fd,
                )
                x3 = x + 0.5 * du * k2x
                v3 = v + 0.5 * du * k2v
                h3 = hv + 0.5 * du * k2h
                k3x, k3v, k3h, fts3, _, fs3, fsa3, hg3 = _deriv(
                    x3,
                    v3,
                    h3,
                    hg2,
                    zh,
                    zc_rate,
                    ch,
                    law,
                    c,
                    kind,
                    tau,
                    jj,
                    jg,
                    attract_only,
                    om,
                    q,
                    fd,
                )
                x4 = x + du * k3x
                v4 = v + du * k3v
                h4 = hv + du * k3h
                k4x, k4v, k4h, fts4, _, fs4, fsa4, hg4 = _deriv(
                    x4,
                    v4,
                    h4,
                    hg3,
                    zc + zc_rate * du,
                    zc_rate,
                    c1,
                    law,
                    c,
                    kind,
                    tau,
                    jj,
                    jg,
                    attract_only,
                    om,
                    q,
                    fd,
                )
                if rec:
                    # Simpson (RK4-stage) weights: the step integrals consistent with the scheme
                    s_fv += (fts * v + 2.0 * fts2 * v2 + 2.0 * fts3 * v3 + fts4 * v4) / 6.0
                    s_dr += fd * (c0 * v + 2.0 * ch * (v2 + v3) + c1 * v4) / 6.0
                    s_v2 += (v * v + 2.0 * v2 * v2 + 2.0 * v3 * v3 + v4 * v4) / 6.0
                    s_fs += (fs + 2.0 * fs2 + 2.0 * fs3 + fs4) / 6.0
                    s_fsa += (fsa + 2.0 * fsa2 + 2.0 * fsa3 + fsa4) / 6.0
                    s_h += (hv + hg + 2.0 * (h2 + hg2) + 2.0 * (h3 + hg3) + h4 + hg4) / 6.0
                x += du / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
                v += du / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
                hv += du / 6.0 * (k1h + 2.0 * k2h + 2.0 * k3h + k4h)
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
