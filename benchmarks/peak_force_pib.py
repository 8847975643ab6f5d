"""The peak force over the PIB surface, side by side with López-Guerra & Solares' table.

    python benchmarks/peak_force_pib.py [--zc 300,220,100,20] [--steps 200,1000]

Not a speed benchmark: the numbers of the "peak force" paragraph of docs/dynamics.md.  Their
table (tests/data/prony/1stMode.txt) comes from a central-difference (Verlet) integration of
the three-mode lever over the Lee-Radok generalized-Maxwell surface at Δt = T_2/10⁴, the arms
with τ_i ≤ 10 Δt dropped, the last 10 periods of 845 printed every T_1/1000 and **decimated
by 10** before ``peakF = max(F)`` (their notebook ``Simulation_SoftMatter_1stMode.ipynb``,
ealopez/TappingMode_Simulations, PIB/NoIdeal_EulerBernoulli).  This script

* integrates the same equations with that scheme and step (written here from the equations
  of :mod:`tapgrowth.dynamics.maxwell`, not copied), keeping the force of every step, and
  prints max F over every step and over the record sampled as theirs (every T_1/100, the
  phase of the samples scanned over the 10 offsets of their printing grid);
* runs tapgrowth's kernel (:func:`tapgrowth.dynamics.maxwell.run_maxwell`) at the same points
  and step counts per period, whose peak is the largest |F| over every step;
* and both again with the first mode alone (are the higher modes ringing?).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numba
import numpy as np

from tapgrowth.dynamics.spectroscopy import approach_retract
from tapgrowth.dynamics.system import TappingSystem
from tapgrowth.materials import read_prony_file

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "prony"
F1, F2, F3 = 45e3, 280e3, 792e3
K1, K2, K3 = 5.8, 210.0, 1796.6
Q1, Q2, Q3 = 167.0, 340.0, 500.0
A1 = 350e-9
R, HAM, A0 = 10e-9, 2e-19, 0.2e-9


@numba.njit(cache=False)
def _verlet_run(
    zb: float,
    freq: np.ndarray,
    kk: np.ndarray,
    qq: np.ndarray,
    fo1: float,
    g: np.ndarray,
    tau: np.ndarray,
    dt: float,
    n_total: int,
    n_start: int,
    every: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Central-difference integration of the modal equations
    x_j'' + (ω_j/Q_j) x_j' + ω_j² x_j = (ω_j²/k_j)(F_d cos ω_1 t + F) (the damping with the
    previous central-difference velocity, the force of the previous step), the arms by
    explicit Euler; contact as in :mod:`tapgrowth.dynamics.maxwell`.  Returns the tip position
    and the force sampled every ``every`` steps after step ``n_start``."""
    nm = freq.size
    na = g.size
    w = 2.0 * np.pi * freq
    gg = g.sum()
    alfa = 16.0 / 3.0 * math.sqrt(R)
    x = np.zeros(nm)
    xo = np.zeros(nm)
    v = np.zeros(nm)
    pc = np.zeros(na)
    xc = np.zeros(na)
    xb = 0.0
    f = 0.0
    n_rec = (n_total - n_start) // every + 1
    tips = np.empty(n_rec)
    forces = np.empty(n_rec)
    r = 0
    for n in range(1, n_total + 1):
        t = n * dt
        tip = zb
        fd = fo1 * math.cos(w[0] * t)
        for j in range(nm):
            acc = w[j] * w[j] * ((fd + f) / kk[j] - x[j]) - w[j] / qq[j] * v[j]
            xn = 2.0 * x[j] - xo[j] + acc * dt * dt
            v[j] = (xn - xo[j]) / (2.0 * dt)
            xo[j] = x[j]
            x[j] = xn
            tip += xn
        if n >= n_start and (n - n_start) % every == 0 and r < n_rec:
            tips[r] = tip
            forces[r] = f  # the force of the step (evaluated at the previous position)
            r += 1
        contact = tip <= xb
        if not contact:
            s = 0.0
            for i in range(na):
                s += g[i] * xc[i]
            contact = s / gg > tip
            if not contact:
                xb = s / gg
                for i in range(na):
                    xc[i] += (xb - xc[i]) / tau[i] * dt
                    pc[i] = max(-xc[i], 0.0) ** 1.5
                f = -HAM * R / (6.0 * ((tip - xb) + A0) ** 2)
        if contact:
            xb = tip
            pb = max(-xb, 0.0) ** 1.5
            s = 0.0
            for i in range(na):
                s += g[i] * (pb - pc[i])
            f = alfa * s - HAM * R / (6.0 * A0 * A0)
            for i in range(na):
                pc[i] += (pb - pc[i]) / tau[i] * dt
                xc[i] = -(max(pc[i], 0.0) ** (2.0 / 3.0))
    return tips[:r], forces[:r]


def _published() -> np.ndarray:
    return np.loadtxt(DATA / "1stMode.txt")


def _lock_in_amplitude(tip: np.ndarray, per_period: int) -> float:
    n = (tip.size // per_period) * per_period
    u = 2 * np.pi * np.arange(n) / per_period
    z = tip[:n] - tip[:n].mean()
    return float(math.hypot(2 * np.mean(z * np.cos(u)), 2 * np.mean(z * np.sin(u))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--zc", default="300,220,100,20", help="rest distances [nm]")
    ap.add_argument("--steps", default="200,1000", help="our steps per drive period")
    args = ap.parse_args()
    zcs = [float(v) * 1e-9 for v in args.zc.split(",")]
    spectrum = read_prony_file(DATA / "PIB.txt")
    tau_all, g_all = np.asarray(spectrum.times), np.asarray(spectrum.moduli)
    dt = 1.0 / F2 / 1e4
    keep = tau_all > 10 * dt
    t1 = 1.0 / F1
    n_start = round(5 * Q1 * t1 / dt)
    n_total = n_start + round(10 * t1 / dt)
    per_print = t1 / 1000 / dt  # steps per printed sample (not an integer: 6.22)
    table = _published()
    for label, modes in (("three modes", 3), ("first mode only", 1)):
        freq = np.array([F1, F2, F3])[:modes]
        kk = np.array([K1, K2, K3])[:modes]
        qq = np.array([Q1, Q2, Q3])[:modes]
        print(f"== {label}: Verlet at T2/1e4 ({round(t1 / dt)} steps per T1), their sampling ==")
        for zb in zcs:
            tip, force = _verlet_run(
                zb, freq, kk, qq, K1 * A1 / Q1, g_all[keep], tau_all[keep], dt, n_total,
                n_start, 1,
            )  # fmt: skip
            steps_per_t1 = t1 / dt
            amp = _lock_in_amplitude(tip, round(steps_per_t1))
            # their record: a sample every T1/1000 (6.22 steps), then every 10th: T1/100
            idx = np.floor(np.arange(0, tip.size / per_print) * per_print).astype(int)
            idx = idx[idx < tip.size]
            dec = [float(force[idx[o::10]].max()) for o in range(10)]
            row = table[np.argmin(abs(table[:, 0] - amp / A1))]
            print(
                f"  zc {zb * 1e9:5.0f} nm: A/A0 {amp / A1:.3f}; max F every step "
                f"{force.max() * 1e9:6.1f} nN, sampled every T1/100 {min(dec) * 1e9:6.1f}-"
                f"{max(dec) * 1e9:6.1f} nN (their table at A/A0 {row[0]:.3f}: {row[1]:.1f} nN)"
            )
        for n_steps in [int(s) for s in args.steps.split(",")]:
            extra: dict[str, Any] = {}
            if modes == 3:
                extra = {
                    "mode_frequency": [F1, F2, F3],
                    "mode_stiffness": [K1, K2, K3],
                    "mode_quality": [Q1, Q2, Q3],
                }
            else:
                extra = {"resonance_frequency": F1, "spring_constant": K1, "quality_factor": Q1}
            s = TappingSystem.from_flat(
                kind="generalized-maxwell", prony_times=spectrum.times,
                prony_moduli=spectrum.moduli, min_arm_time=3.6e-9, free_amplitude=A1,
                tip_radius=R, hamaker_constant=HAM, contact_distance=A0,
                steps_per_period=n_steps, periods_per_point=845, averaging_periods=10, **extra,
            )  # fmt: skip
            for zb in zcs:
                res = approach_retract(s, zb, zb - 1e-9, 1e-9, retrace=False, from_rest=True)
                print(
                    f"  tapgrowth {n_steps:5d} steps/period, zc {zb * 1e9:5.0f} nm: A/A0 "
                    f"{res.amplitude[0] / A1:.3f}, peak {res.max_force[0] * 1e9:6.1f} nN"
                )


if __name__ == "__main__":
    main()
