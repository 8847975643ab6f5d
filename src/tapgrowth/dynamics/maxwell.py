"""The compiled time loop of the generalized-Maxwell surface, on a cantilever of 1 to 3 modes.

The formulation of López-Guerra & Solares, Beilstein J. Nanotechnol. 5, 2149 (2014)
("Modeling viscoelasticity through spring-dashpot models in intermittent-contact atomic
force microscopy") for a parabolic tip of radius R on a generalized-Maxwell solid of shear
moduli G_e (equilibrium) and G_i, τ_i (arms), ν = 1/2, with the Lee-Radok viscoelastic Hertz
contact.  z is the tip position (positive upward, 0 the undeformed surface level minus the
rest distance: z = zc + Σ_j x_j), x_b the surface under the tip.

* In contact the surface follows the tip (x_b = z), p_b = δ^{3/2} with δ = −z, each arm obeys
  dp_i/dt = (p_b − p_i)/τ_i and the force on the tip is
  F = (16√R/3)[G_e p_b + Σ G_i (p_b − p_i)] − HR/(6a0²).
* Out of contact each arm relaxes, dx_i/dt = (x_b − x_i)/τ_i with
  x_b = Σ G_i x_i / (G_e + Σ G_i) (the force balance of the free surface), and the tip feels
  the van der Waals attraction −HR/(6(d + a0)²), d = z − x_b.
* Contact starts when the tip reaches x_b (d ≤ 0) and ends when the tip rises above
  x_r = −Σ G_i p_i^{2/3}/(G_e + Σ G_i), the surface the arms' stored deformation would leave;
  at each switch the arm states are converted by x_i = −p_i^{2/3} (and back), so that contact
  can hold under tension and the force jumps at release.

The cantilever: modes j = 1..n (n ≤ 3) of stiffness k_j, angular frequency ω_j, quality Q_j,
in the kernel units of :mod:`tapgrowth.dynamics.integrator` (lengths in A_f, time u = ωt,
forces in k_1 A_f): x_j'' + (Ω_j/Q_j) x_j' + Ω_j² x_j = Ω_j² (k_1/k_j) [δ_j1 f_d cos u + f_ts],
Ω_j = ω_j/ω; the drive acts on the first mode only (the published three-mode setup), the tip
deflection is Σ_j x_j.  One mode is the point-mass equation of the other surfaces.

Scheme (fixed step Δ = 2π/N in u), second order:

* the modes by the impulse method (Grubmüller et al., Mol. Sim. 6, 121 (1991); Tuckerman et
  al., J. Chem. Phys. 97, 1990 (1992)): a half kick v += Δ/2 Ω_j² (k_1/k_j) F, the driven
  damped oscillator propagated exactly over the step (e^{A_j Δ} on the deviation from its
  periodic particular solution x_p = Re(C_j e^{iu})), the force at the end, a second half
  kick — second order, one force evaluation per step, and exact for the free oscillation
  (no phase error of the high-Q resonance, which velocity Verlet shifts by ~QΔ²/12 rad);
* the arms by their exact exponential integrating factor with the input held linear over the
  step (first-order-hold exponential integrator: for y' = (g − y)/τ and g linear from g₀ to
  g₁, y⁺ = e y + (1 − e) g₀ + c (g₁ − g₀), e = e^{−Δ/τ}, c = 1 − (τ/Δ)(1 − e)), exact for
  linear input and stable for every τ, so that arms with τ_i ≪ Δ (picoseconds in the PIB
  series) simply follow their input instead of limiting the step.  In contact g = p_b is known
  at both ends of the step; out of contact g = x_b is a weighted mean of the arms, taken by one
  predictor (g held at g₀) and one corrector (g linear to the predicted x_b) pass;
* a contact switch is detected at the end of the step, the arm states converted there
  (first order in the switch time, as in the published code); the independent reference
  (tests/dynamics) locates every switch as an event.

Recording as the other kernels (columns :data:`tapgrowth.dynamics.integrator.OUT_COLUMNS`):
lock-in of the total deflection at the drive, mean deflection, minimum gap (0 in contact),
peak force, the energy sums by the trapezoidal rule (tip-sample −∮F dz, drive input on the
first mode, damping Σ_j (k_j/k_1)/(Ω_j Q_j) ∫x_j'² du), the virial (1/T)∫F z dt, the surface
height x_b (mean, end, max, min), contact fraction (in residence and contact alike), and in
the extra column :data:`COL_INDENT` the largest indentation below the surface where the
contact began (x_b at the onset minus the tip position).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from tapgrowth._jit import numba
from tapgrowth.dynamics import integrator as ig
from tapgrowth.dynamics.params import MAX_MODES
from tapgrowth.physics.forces import vdw_force_prescaled_scalar

__all__ = [
    "COL_INDENT",
    "MAX_MODES",
    "N_OUT_MAXWELL",
    "arm_coefficients",
    "mode_propagators",
    "run_maxwell",
]


COL_INDENT = ig.N_OUT
"""The extra output column of this kernel (rows of ``N_OUT + 1``): the largest indentation
x_b(onset) − z below the surface where each contact began, scaled."""
N_OUT_MAXWELL = ig.N_OUT + 1


def arm_coefficients(
    tau_hat: NDArray[np.float64], du: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(e, 1 − e, c) of the first-order-hold exponential integrator per arm: e = e^{−Δ/τ̂},
    c = 1 − (τ̂/Δ)(1 − e) (−expm1 for 1 − e, exact to round-off for every Δ/τ̂)."""
    r = du / np.asarray(tau_hat, dtype=float)
    one_m_e = -np.expm1(-r)
    e = 1.0 - one_m_e
    c = np.where(r > 1e-6, 1.0 - one_m_e / np.where(r > 0, r, 1.0), 0.5 * r)
    return e, one_m_e, c


def mode_propagators(modes: NDArray[np.float64], fd: float, du: float) -> NDArray[np.float64]:
    """Per mode (rows Ω_j, Q_j, k_1/k_j): e^{A_j Δ} of A_j = [[0, 1], [−Ω_j², −Ω_j/Q_j]]
    (scipy.linalg.expm, row-major) and the complex amplitude C_j of the periodic particular
    solution x_p = Re(C_j e^{iu}) of the driven mode, C_1 = Ω_1² f_d/(Ω_1² − 1 + iΩ_1/Q_1),
    C_j = 0 for the undriven higher modes."""
    from scipy.linalg import expm

    rows = []
    for j, (om, q, _) in enumerate(np.asarray(modes, dtype=float)):
        e = expm(np.array([[0.0, 1.0], [-om * om, -om / q]]) * du)
        c = om * om * fd / complex(om * om - 1.0, om / q) if j == 0 else 0j
        rows.append([e[0, 0], e[0, 1], e[1, 0], e[1, 1], c.real, c.imag])
    return np.array(rows, dtype=float)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _surface_force(
    z: float,
    xb: float,
    inc: bool,
    surf: tuple[float, float, float],
    gc: NDArray[np.float64],
    arms: NDArray[np.float64],
) -> float:  # pragma: no cover - compiled
    """The force on the tip (kernel units, see :func:`_kernel`) at tip position z over the
    surface x_b: in contact (``inc``) the Lee-Radok Hertz force of the arms,
    c_e p_b − f_a + Σ c_i (p_b − p_i) with p_b = δ^{3/2}, δ = −z (López-Guerra & Solares
    2014); out of contact the van der Waals attraction of Eq. 4 at the distance d + â0,
    d = z − x_b, −f_a â0²/(d + â0)² (:func:`tapgrowth.physics.forces.vdw_force_prescaled_scalar`
    with c = −f_a â0², divisor 1: the operation order the kernel has always used)."""
    ce, fa, a0 = surf
    if inc:
        dl = -z if z < 0.0 else 0.0
        pb = dl * math.sqrt(dl)
        f = ce * pb - fa
        for i in range(arms.size):
            f += gc[i] * (pb - arms[i])
        return f
    return vdw_force_prescaled_scalar(z - xb + a0, -fa * a0 * a0, 1.0)


@numba.njit(cache=True, error_model="numpy")
def _kernel(
    state: NDArray[np.float64],
    arms: NDArray[np.float64],
    zc_start: NDArray[np.float64],
    zc_rate: float,
    steps: tuple[int, int, int, int],
    modes: NDArray[np.float64],
    prop: NDArray[np.float64],
    fd: float,
    surf: tuple[float, float, float],
    arm_coef: tuple[
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
    ],
    out: NDArray[np.float64],
) -> int:
    """The loop.  ``state`` = [x_1..x_n, v_1..v_n, in_contact, x_b] (in place), ``arms`` the
    arm states (x_i out of contact, p_i in contact; in place), segment k starting at
    zc = ``zc_start[k]`` and moving at ``zc_rate`` per unit of u (the rest position is moved
    at the step ends, the tip position z = zc + Σ x_j), ``modes`` rows (Ω, Q, k_1/k_j),
    ``prop`` rows (e^{A_j Δ} row-major, Re C_j, Im C_j) of :func:`mode_propagators`,
    ``surf`` = (c_e, f_a, â0): c_e = 16√R G_e A_f^{1/2}/(3k_1), f_a = HR/(6a0² k_1 A_f),
    â0 = a0/A_f; ``arm_coef`` = (gc, wt, ea, ba, ca): gc = 16√R G_i A_f^{1/2}/(3k_1),
    wt = G_i/(G_e + Σ G), and ea, ba, ca the coefficients of :func:`arm_coefficients`."""
    n_periods, n_skip, n_avg, n_steps = steps
    gc, wt, ea, ba, ca = arm_coef
    nm = modes.shape[0]
    na = arms.size
    du = 2.0 * math.pi / n_steps
    hdu = 0.5 * du
    x = np.empty(nm)
    v = np.empty(nm)
    vh = np.empty(nm)
    om = modes[:, 0].copy()
    kr = modes[:, 2].copy()
    dmp = np.empty(nm)  # damping energy weights (k_j/k_1)/(Ω_j Q_j)
    for j in range(nm):
        x[j] = state[j]
        v[j] = state[nm + j]
        dmp[j] = 1.0 / (kr[j] * om[j] * modes[j, 1])
    inc = state[2 * nm] > 0.5
    xb = state[2 * nm + 1]
    xb_on = xb  # the surface where the current contact began
    we = wt * ea  # the weights of the out-of-contact update of x_b
    wb = 0.0
    wc = 0.0
    for i in range(na):
        wb += wt[i] * ba[i]
        wc += wt[i] * ca[i]
    ctab = np.cos(np.arange(n_steps + 1) * du)
    stab = np.sin(np.arange(n_steps + 1) * du)
    row = 0
    for seg in range(zc_start.size):
        zc0 = zc_start[seg]
        zc = zc0
        z = zc
        for j in range(nm):
            z += x[j]
        f = _surface_force(z, xb, inc, surf, gc, arms)  # at the start of the segment
        s_x = s_xc = s_xs = s_fz = s_h = s_fv = s_dr = s_dm = s_dz = 0.0
        n_con = 0
        min_d = 1e300
        peak = 0.0
        top = -1e300
        max_h = -1e300
        min_h = 1e300
        depth = 0.0
        n_acc = 0
        for p in range(n_periods):
            rec = p >= n_skip
            if rec and (p - n_skip) % n_avg == 0:
                s_x = s_xc = s_xs = s_fz = s_h = s_fv = s_dr = s_dm = s_dz = 0.0
                n_con = 0
                min_d = 1e300
                peak = 0.0
                top = -1e300
                max_h = -1e300
                min_h = 1e300
                depth = 0.0
                n_acc = 0
            for st in range(n_steps):
                c0 = ctab[st]
                c1 = ctab[st + 1]
                z0 = z
                f0 = f
                v10 = v[0]
                if rec:
                    s_dz += zc - zc0
                    s_x += z0 - zc
                    s_xc += (z0 - zc) * c0
                    s_xs += (z0 - zc) * stab[st]
                    s_fz += f0 * (z0 - zc)
                    s_h += xb
                    gap = 0.0 if inc else z0 - xb
                    if inc:
                        n_con += 1
                        if xb_on - z0 > depth:
                            depth = xb_on - z0
                    if gap < min_d:
                        min_d = gap
                    if abs(f0) > abs(peak):
                        peak = f0
                    if f0 > top:
                        top = f0
                    if xb > max_h:
                        max_h = xb
                    if xb < min_h:
                        min_h = xb
                    n_acc += 1
                    e0 = 0.0
                    for j in range(nm):
                        e0 += dmp[j] * v[j] * v[j]
                # impulse method: half kick of the tip-sample force, the driven damped
                # oscillator propagated exactly around its periodic particular solution
                s0 = stab[st]
                s1 = stab[st + 1]
                zc = zc0 + zc_rate * ((p * n_steps + st + 1) * du)
                z = zc
                for j in range(nm):
                    vk = v[j] + hdu * om[j] * om[j] * kr[j] * f0
                    cr = prop[j, 4]
                    ci = prop[j, 5]
                    px = x[j] - (cr * c0 - ci * s0)
                    pv = vk - (-cr * s0 - ci * c0)
                    x[j] = (cr * c1 - ci * s1) + prop[j, 0] * px + prop[j, 1] * pv
                    vh[j] = (-cr * s1 - ci * c1) + prop[j, 2] * px + prop[j, 3] * pv
                    z += x[j]
                # the surface over the step and the force at its end
                if inc:
                    dl0 = -z0 if z0 < 0.0 else 0.0
                    dl1 = -z if z < 0.0 else 0.0
                    pb0 = dl0 * math.sqrt(dl0)
                    pb1 = dl1 * math.sqrt(dl1)
                    dpb = pb1 - pb0
                    xr = 0.0
                    for i in range(na):
                        arms[i] = ea[i] * arms[i] + ba[i] * pb0 + ca[i] * dpb
                        cb = np.cbrt(arms[i])
                        xr -= wt[i] * (cb * cb)
                    if z > xr:  # released: the arms' stored deformation leaves the surface
                        inc = False
                        for i in range(na):
                            cb = np.cbrt(arms[i])
                            arms[i] = -(cb * cb)
                        xb = xr
                    else:
                        xb = z
                else:
                    xb0 = xb
                    pe = 0.0
                    for i in range(na):
                        pe += we[i] * arms[i]
                    # predictor (x_b held at its start value), then the corrector (x_b linear
                    # to the predicted value): x_b = Σ w_i (e_i x_i + b_i x_b0 + c_i Δx_b)
                    dxb = pe + wb * xb0 - xb0
                    for i in range(na):
                        arms[i] = ea[i] * arms[i] + ba[i] * xb0 + ca[i] * dxb
                    xb = pe + wb * xb0 + wc * dxb
                    if z <= xb:  # the tip reaches the surface: contact
                        inc = True
                        xb_on = xb
                        for i in range(na):
                            a = -arms[i] if arms[i] < 0.0 else 0.0
                            arms[i] = a * math.sqrt(a)
                        xb = z
                f = _surface_force(z, xb, inc, surf, gc, arms)
                # second half kick
                for j in range(nm):
                    v[j] = vh[j] + hdu * om[j] * om[j] * kr[j] * f
                if rec:
                    e1 = 0.0
                    for j in range(nm):
                        e1 += dmp[j] * v[j] * v[j]
                    s_fv -= 0.5 * (f0 + f) * (z - z0)
                    s_dr += 0.5 * fd * (c0 * v10 + c1 * v[0]) * du
                    s_dm += 0.5 * (e0 + e1) * du
            if rec and (p - n_skip + 1) % n_avg == 0:
                n = float(n_acc)
                cycles = n / n_steps
                out[row, ig.COL_ZC] = zc0 + s_dz / n
                out[row, ig.COL_X] = 2.0 * s_xc / n
                out[row, ig.COL_Y] = 2.0 * s_xs / n
                out[row, ig.COL_MEAN_X] = s_x / n
                out[row, ig.COL_MIN_GAP] = min_d
                out[row, ig.COL_PEAK_FORCE] = peak
                out[row, ig.COL_PEAK_REPULSIVE_FORCE] = top
                out[row, ig.COL_E_TS] = s_fv / cycles
                out[row, ig.COL_VIRIAL] = s_fz / n
                out[row, ig.COL_MEAN_H] = s_h / n
                out[row, ig.COL_E_DRIVE] = s_dr / cycles
                out[row, ig.COL_E_DAMP] = s_dm / cycles
                out[row, ig.COL_MEAN_FS] = 0.0
                out[row, ig.COL_MEAN_FS_ATTR] = 0.0
                out[row, ig.COL_RESIDENCE] = n_con / n
                out[row, ig.COL_CONTACT] = n_con / n
                out[row, ig.COL_U_END] = (p + 1) * 2.0 * math.pi
                out[row, ig.COL_H_END] = xb
                out[row, ig.COL_MAX_H] = max_h
                out[row, ig.COL_MIN_H] = min_h
                out[row, COL_INDENT] = depth
                row += 1
    for j in range(nm):
        state[j] = x[j]
        state[nm + j] = v[j]
    state[2 * nm] = 1.0 if inc else 0.0
    state[2 * nm + 1] = xb
    return row


def run_maxwell(
    state: NDArray[np.float64],
    arms: NDArray[np.float64],
    zc_start: NDArray[np.float64],
    n_periods: int,
    n_skip: int,
    n_avg: int,
    n_steps: int,
    modes: NDArray[np.float64],
    fd: float,
    surf: tuple[float, float, float],
    gc: NDArray[np.float64],
    wt: NDArray[np.float64],
    tau_hat: NDArray[np.float64],
    out: NDArray[np.float64],
    zc_rate: float = 0.0,
) -> int:
    """Integrate segment after segment (each starting at zc/A_f of ``zc_start`` and moving at
    ``zc_rate`` per unit of u = ωt: 0 for the stepwise protocol, v/(ωA_f) for a ramp), carrying
    ``state`` and ``arms`` in place; ``n_periods`` periods of ``n_steps`` steps per segment,
    the first ``n_skip`` skipped, the others recorded in blocks of ``n_avg`` (one row of
    ``out`` each, :data:`N_OUT_MAXWELL` columns: those of the other kernels and
    :data:`COL_INDENT`).  Returns the number of rows written.  The arguments as built by
    :meth:`tapgrowth.dynamics.system.TappingSystem.maxwell_args`."""
    from tapgrowth.errors import ParameterError

    rows = len(zc_start) * ((int(n_periods) - int(n_skip)) // max(int(n_avg), 1))
    if out.ndim != 2 or out.shape[1] < N_OUT_MAXWELL or out.shape[0] < rows:
        raise ParameterError(
            f"out: shape {out.shape}, needs at least ({rows}, {N_OUT_MAXWELL}) (N_OUT_MAXWELL)"
        )
    if state.size != 2 * len(modes) + 2 or arms.size != len(gc):
        raise ParameterError(
            f"state ({state.size} values) and arms ({arms.size}): need {2 * len(modes) + 2} "
            f"and {len(gc)} (TappingSystem.rest_state, one per kept arm)"
        )
    du = 2.0 * math.pi / int(n_steps)
    ea, ba, ca = arm_coefficients(tau_hat, du)
    modes = np.ascontiguousarray(modes, dtype=float)
    prop = mode_propagators(modes, float(fd), du)
    return int(
        _kernel(
            state,
            arms,
            np.ascontiguousarray(zc_start, dtype=float),
            float(zc_rate),
            (int(n_periods), int(n_skip), int(n_avg), int(n_steps)),
            modes,
            prop,
            float(fd),
            (float(surf[0]), float(surf[1]), float(surf[2])),
            (
                np.ascontiguousarray(gc, dtype=float),
                np.ascontiguousarray(wt, dtype=float),
                ea,
                ba,
                ca,
            ),
            out,
        )
    )
