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

from tapgrowth.dynamics.forces import (
    I_A0,
    I_DC,
    I_HERTZ,
    I_STEP,
    I_VDW,
    I_VISC,
    elastic_force,
)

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
) -> tuple[float, float, float]:
    """(F, F_attractive, b) at gap d: the conservative force on the tip, its attractive part and
    the viscous coefficient b (F_visc = −b ḋ).  Same formulas as
    :func:`tapgrowth.dynamics.forces.elastic_force` and ``viscous_coefficient``; ``rect`` is a
    compile-time constant in every specialised kernel, so the law costs no branch."""
    if rect:
        fa = -fstep if d <= dc else 0.0
    elif d > a0:
        fa = -cv / (d * d)
    else:
        fa = -adh
    if d < a0:
        delta = a0 - d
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
) -> tuple[float, float]:
    """(F_ts, F_attractive) at gap d and gap rate ḋ, viscous term included: the
    :func:`_contact_force` of a rigid surface, with every branch returning its own total so
    that the non-contact path ends at the van der Waals division."""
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
) -> tuple[float, float, float, float, float, float]:
    """Tip-sample part of the right-hand side at one state: (f_ts, gap, h_v', f_s, f_s_attr,
    h_g).  ``kind`` and ``rect`` are compile-time constants in the specialised kernels."""
    if kind == 0:
        d = zc + x
        fts, fa = _rigid_force(rect, d, v + zr, cv, a0, adh, chz, cvisc, fstep, dc)
        return fts, d, 0.0, -fts, -fa, hg
    if kind == 1:
        d = zc + x - hv
        f, fa, b = _contact_force(rect, d, cv, a0, adh, chz, cvisc, fstep, dc)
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
    f, fa, b = _contact_force(rect, d, cv, a0, adh, chz, cvisc, fstep, dc)
    jv = jj - jg
    fel = fa if attract_only else f
    hvd0 = (-jv * fel - hv) * itau
    fts = f - b * (v + zr - hvd0)
    fs = -fa if attract_only else -fts
    hvd = (jv * fs - hv) * itau
    return fts, d, hvd, fs, -fa, hg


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
) -> int:
    """The time loop (see :func:`run_segments`); ``kind`` and ``rect`` are literal constants
    of the specialised kernel that inlines it."""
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
                zc = zc0 + zc_rate * ((p * n_steps + i) * du)
                zh = zc + zc_rate * hdu
                z1 = zc + zc_rate * du
                c0 = ctab[2 * i]
                ch = ctab[2 * i + 1]
                c1 = ctab[2 * i + 2]
                fts, d, k1h, fs, fsa, hg1 = _rhs(
                    kind, rect, x, v, hv, hg, zc, zc_rate, law, c,
                    cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only,
                )  # fmt: skip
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
                    cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only,
                )  # fmt: skip
                x3 = xh + hdu2 * k1v
                k2v = (om2fd * ch - oq * v2 - om2 * xh) + om2 * fts2
                v3 = v + hdu * k2v
                h3 = hv + hdu * k2h
                fts3, _, k3h, fs3, fsa3, hg3 = _rhs(
                    kind, rect, x3, v3, h3, hg2, zh, zc_rate, law, c,
                    cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only,
                )  # fmt: skip
                x4 = (x + du * v) + duh * k2v
                k3v = (om2fd * ch - oq * v3 - om2 * x3) + om2 * fts3
                v4 = v + du * k3v
                h4 = hv + du * k3h
                fts4, _, k4h, fs4, fsa4, hg4 = _rhs(
                    kind, rect, x4, v4, h4, hg3, z1, zc_rate, law, c,
                    cv, a0, adh, chz, cvisc, fstep, dc, tau, itau, jj, jg, attract_only,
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
                    s_fv += (fts * v + 2.0 * fts2 * v2 + 2.0 * fts3 * v3 + fts4 * v4) / 6.0
                    s_dr += fd * (c0 * v + 2.0 * ch * (v2 + v3) + c1 * v4) / 6.0
                    s_v2 += (v * v + 2.0 * v2 * v2 + 2.0 * v3 * v3 + v4 * v4) / 6.0
                    s_fs += (fs + 2.0 * fs2 + 2.0 * fs3 + fs4) / 6.0
                    s_fsa += (fsa + 2.0 * fsa2 + 2.0 * fsa3 + fsa4) / 6.0
                    s_h += (hv + hg1 + 2.0 * (h2 + hg2) + 2.0 * (h3 + hg3) + h4 + hg4) / 6.0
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
def _run_rigid_vdw(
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
        tau, jj, jg, attract_only, om, q, fd, out, 0, False,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_rigid_rect(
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
        tau, jj, jg, attract_only, om, q, fd, out, 0, True,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_kv_vdw(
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
        tau, jj, jg, attract_only, om, q, fd, out, 1, False,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_kv_rect(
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
        tau, jj, jg, attract_only, om, q, fd, out, 1, True,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_sls_vdw(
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
        tau, jj, jg, attract_only, om, q, fd, out, 2, False,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def _run_sls_rect(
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
        tau, jj, jg, attract_only, om, q, fd, out, 2, True,
    )  # fmt: skip


# the specialised kernels by (surface kind, rectangular law?)
_KERNELS = {
    (0, False): _run_rigid_vdw,
    (0, True): _run_rigid_rect,
    (1, False): _run_kv_vdw,
    (1, True): _run_kv_rect,
    (2, False): _run_sls_vdw,
    (2, True): _run_sls_rect,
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
) -> int:
    """Integrate segment after segment, carrying ``state`` = [x, x', h_v, h_g] (in place).

    Segment k starts at rest-position distance ``zc_start[k]`` and moves at ``zc_rate`` (per
    unit of u); it runs ``n_periods`` drive periods of ``n_steps`` RK4 steps, skips the first
    ``n_skip`` and records the others in blocks of ``n_avg`` periods, one row of ``out``
    (columns :data:`OUT_COLUMNS`) per block.  Returns the number of rows written.

    Dispatches to the compiled kernel specialised for the surface ``kind`` and for the force
    law (the van der Waals-DMT laws, codes 0 and 1, or the rectangular law, code 2): the
    whole time loop runs in that one numba function, with no branch on the model codes.
    """
    try:
        kernel = _KERNELS[(int(kind), int(law) == 2)]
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
