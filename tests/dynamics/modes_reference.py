"""An independent integration of the multi-mode lever over a rigid or Kelvin-Voigt surface.

The modal equations x_j'' + (Ω_j/Q_j) x_j' + Ω_j² x_j = Ω_j² κ_j [δ_j1 f_d cos u + f_ts]
(κ_j = k_1/k_j, tip deflection Σ x_j) with the van der Waals-DMT law of
:func:`tapgrowth.dynamics.forces.tip_force` written out here (−c_vdw/d² out of contact,
−c_vdw/a0² + c_hertz (a0 − d)^{3/2} in contact, d = zc + Σ x_j − h) and, for the
Kelvin-Voigt surface, τ̂ h' + h = ĵ (−f_ts): integrated by scipy's adaptive DOP853 with the
contact switch d = a0 located as an event, the lock-in and energy integrals as extra states.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp


def reference_modes(
    args: dict[str, Any],
    state: NDArray[np.float64],
    zc: float,
    n_periods: int,
    n_avg: int,
    rtol: float = 1e-11,
) -> dict[str, float]:
    """Amplitude, phase [deg], tip-sample dissipation, drive input and damping loss per cycle
    (scaled) of the last ``n_avg`` of ``n_periods`` periods from the scaled ``state``
    ([x_j, x_j', h_v, ...]) at rest distance ``zc``, for the kernel arguments ``args`` of
    :meth:`TappingSystem.kernel_args` (vdW-DMT law, no damping; rigid or Kelvin-Voigt)."""
    modes = np.asarray(args["modes"], dtype=float)
    nm = modes.shape[0]
    om, q, kr = modes[:, 0], modes[:, 1], modes[:, 2]
    c = args["c"]
    fd = float(args["fd"])
    kv = int(args["kind"]) == 1
    tau, jj = float(args["tau"]), float(args["jj"])
    ix, iv, ih = slice(0, nm), slice(nm, 2 * nm), 2 * nm
    ia = 2 * nm + 1  # X, Y, E_ts, E_drive, E_damp

    def force(y: NDArray[np.float64], inside: bool) -> float:
        d = zc + y[ix].sum() - y[ih]
        if inside:
            return float(-c.adh + c.hertz * max(c.a0 - d, 0.0) ** 1.5)
        return float(-c.vdw / (d * d))

    def rhs(u: float, y: NDArray[np.float64], inside: bool, rec: bool) -> NDArray[np.float64]:
        f = force(y, inside)
        x, v = y[ix], y[iv]
        drive = np.zeros(nm)
        drive[0] = fd * math.cos(u)
        dy = np.zeros_like(y)
        dy[ix] = v
        dy[iv] = om * om * (kr * (drive + f) - x) - om / q * v
        dy[ih] = (-jj * f - y[ih]) / tau if kv else 0.0
        if rec:
            z = x.sum()
            dy[ia] = z * math.cos(u)
            dy[ia + 1] = z * math.sin(u)
            dy[ia + 2] = -f * v.sum()
            dy[ia + 3] = fd * math.cos(u) * v[0]
            dy[ia + 4] = float(np.sum(v * v / (kr * om * q)))
        return dy

    def switch(u: float, y: NDArray[np.float64], inside: bool, rec: bool) -> float:
        return float(zc + y[ix].sum() - y[ih] - c.a0)

    switch.terminal = True  # type: ignore[attr-defined]
    y = np.zeros(2 * nm + 6)
    y[: 2 * nm + 1] = state[: 2 * nm + 1]
    u = 0.0
    inside = switch(0.0, y, False, False) <= 0.0
    u_rec = 2 * math.pi * (n_periods - n_avg)
    for u_stop, rec in ((u_rec, False), (2 * math.pi * n_periods, True)):
        while u < u_stop - 1e-12:
            sol = solve_ivp(
                rhs, (u, u_stop), y, method="DOP853", rtol=rtol, atol=1e-14,
                events=switch, args=(inside, rec),
            )  # fmt: skip
            y = sol.y[:, -1].copy()
            u = float(sol.t[-1])
            if sol.status == 1:
                inside = not inside
                # step off the switch so that the event does not fire again at once
                if u < u_stop - 1e-12:
                    nxt = solve_ivp(
                        rhs, (u, min(u + 1e-9, u_stop)), y, method="DOP853", rtol=rtol,
                        atol=1e-14, args=(inside, rec),
                    )  # fmt: skip
                    y = nxt.y[:, -1].copy()
                    u = float(nxt.t[-1])
    span = 2 * math.pi * n_avg
    xx, yy = 2.0 * y[ia] / span, 2.0 * y[ia + 1] / span
    return {
        "amplitude": math.hypot(xx, yy),
        "phase_deg": math.degrees(math.atan2(yy, xx)),
        "e_ts": y[ia + 2] / n_avg,
        "e_drive": y[ia + 3] / n_avg,
        "e_damp": y[ia + 4] / n_avg,
    }
