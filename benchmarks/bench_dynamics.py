"""Speed of the time-domain simulator (issue 5, item 9), side by side with scipy's DOP853.

    /work/venv/bin/python benchmarks/bench_dynamics.py [--repeats 3] [--quick]

Prints (medians of the repeats):
* ns per RK4 step of the compiled loop (free, and tapping a DMT contact);
* the wall time of the standard approach-retract curve: 88 points (44 approach, 44 retract)
  × 600 periods × 512 steps per period, A_f = 10 nm, the paper's lever, rigid vdW-DMT surface;
* the amplitude accuracy of that setting at a tapping point, against a 4096-steps reference;
* solve_ivp(DOP853) on the same scaled equations with the loosest rtol (atol = rtol, lengths
  in units of A_f) that reaches the same amplitude accuracy, timed over whole points and
  extrapolated to the 88-point curve, and the speed ratio.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp

from tapgrowth.dynamics import Numerics, TappingSystem
from tapgrowth.dynamics.integrator import N_OUT, run_segments
from tapgrowth.dynamics.spectroscopy import run_points


def _system(steps: int = 512, periods: int = 600) -> TappingSystem:
    return TappingSystem(
        free_amplitude=10e-9, numerics=Numerics(steps_per_period=steps, periods_per_point=periods)
    )


def _standard_zc(af: float) -> np.ndarray:
    app = np.linspace(af + 11.5e-9, af - 3e-9, 44)
    return np.concatenate([app, app[::-1]])


def _kernel(
    system: TappingSystem, state: np.ndarray, zc: float, periods: int, steps: int, avg: int
) -> np.ndarray:
    a = system.kernel_args()
    out = np.empty((1, N_OUT))
    run_segments(
        state,
        np.array([zc]),
        0.0,
        periods,
        periods - avg,
        avg,
        steps,
        a["law"],
        a["c"],
        a["kind"],
        a["tau"],
        a["jj"],
        a["jg"],
        a["attract_only"],
        a["om"],
        a["q"],
        a["fd"],
        out,
    )
    return out[0]


def _amplitude_rk4(system: TappingSystem, zc: float, periods: int, steps: int, avg: int) -> float:
    r = _kernel(system, system.free_state(), zc, periods, steps, avg)
    return math.hypot(r[1], r[2])


def _rhs_factory(system: TappingSystem):  # type: ignore[no-untyped-def]
    a = system.kernel_args()
    c = a["c"]
    om, q, fd = a["om"], a["q"], a["fd"]
    cv, a0, ch = float(c[0]), float(c[1]), float(c[2])
    om2 = om * om
    adh = cv / (a0 * a0)

    def rhs(u: float, y: np.ndarray, zc: float) -> list[float]:
        x, v = y[0], y[1]
        d = zc + x
        if d > a0:
            f = -cv / (d * d)
        else:
            delta = a0 - d
            f = -adh + ch * delta * math.sqrt(delta)
        return [v, -(om / q) * v - om2 * x + om2 * (fd * math.cos(u) + f)]

    return rhs


def _amplitude_dop853(
    system: TappingSystem, zc: float, periods: int, avg: int, rtol: float, steps: int = 512
) -> tuple[float, float, int]:
    """Lock-in amplitude of DOP853 on the same window (dense output at the same samples)."""
    rhs = _rhs_factory(system)
    y0 = system.free_state()[:2]
    t_end = 2 * math.pi * periods
    t0 = time.perf_counter()
    sol = solve_ivp(
        rhs, (0.0, t_end), y0, method="DOP853", rtol=rtol, atol=rtol, dense_output=True, args=(zc,)
    )
    wall = time.perf_counter() - t0
    u = 2 * math.pi * (periods - avg) + np.arange(avg * steps) * (2 * math.pi / steps)
    x = sol.sol(u)[0]
    xa = 2 * np.mean(x * np.cos(u))
    ya = 2 * np.mean(x * np.sin(u))
    return math.hypot(xa, ya), wall, int(sol.nfev)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="fewer periods for the DOP853 part")
    args = ap.parse_args()
    rep = max(1, args.repeats)
    system = _system()
    af = system.free_amplitude

    # compile (cached) and warm up
    run_points(_system(64, 4), _standard_zc(af)[:2])

    print("== compiled RK4 loop ==")
    for label, zc in (("free (zc = 3 A_f)", 3.0), ("tapping (zc = 0.85 A_f)", 0.85)):
        times = []
        for _ in range(rep):
            st = system.free_state()
            t0 = time.perf_counter()
            _kernel(system, st, zc, 400, 512, 100)
            times.append(time.perf_counter() - t0)
        ns = statistics.median(times) / (400 * 512) * 1e9
        print(f"  ns per step, {label:24s}: {ns:7.1f}")

    zc = _standard_zc(af)
    times = []
    for _ in range(rep):
        t0 = time.perf_counter()
        run_points(system, zc)
        times.append(time.perf_counter() - t0)
    t_curve = statistics.median(times)
    n_steps = zc.size * 600 * 512
    print(
        f"  standard curve, 88 points x 600 periods x 512 steps ({n_steps:.3g} steps): "
        f"{t_curve:.3f} s  ({t_curve / n_steps * 1e9:.1f} ns/step)"
    )

    # ---- accuracy at a tapping point ------------------------------------------------------
    periods = 150 if args.quick else 600
    avg = 100
    zc_tap = 0.85
    ref = _amplitude_rk4(system, zc_tap, periods, 8192, avg)
    err_rk4 = abs(_amplitude_rk4(system, zc_tap, periods, 512, avg) - ref) / ref
    print(f"\n== accuracy at zc = {zc_tap} A_f (tapping), {periods} periods ==")
    print(f"  reference amplitude (RK4, 8192 steps/period): {ref:.12f} A_f")
    print(f"  RK4 512 steps/period: relative amplitude error {err_rk4:.2e}")

    chosen = None
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        amp, wall, nfev = _amplitude_dop853(system, zc_tap, periods, avg, rtol)
        err = abs(amp - ref) / ref
        print(
            f"  DOP853 rtol=atol={rtol:.0e}: error {err:.2e}, {wall:.2f} s, "
            f"{nfev / periods:.0f} RHS calls/period"
        )
        if err <= max(err_rk4, 1e-12):
            chosen = (rtol, err)
            break
    if chosen is None:
        print("  DOP853 did not reach the RK4 accuracy; comparing at rtol = 1e-12")
        chosen = (1e-12, err)
    rtol = chosen[0]

    # ---- timing side by side, one point each ---------------------------------------------
    t_rk4, t_dop = [], []
    for _ in range(rep):
        st = system.free_state()
        t0 = time.perf_counter()
        _kernel(system, st, zc_tap, periods, 512, avg)
        t_rk4.append(time.perf_counter() - t0)
        _, wall, _ = _amplitude_dop853(system, zc_tap, periods, avg, rtol)
        t_dop.append(wall)
    per_rk4 = statistics.median(t_rk4) / periods
    per_dop = statistics.median(t_dop) / periods
    print(
        f"\n== side by side, same amplitude accuracy (RK4 {err_rk4:.1e}, "
        f"DOP853 {chosen[1]:.1e} at rtol {rtol:.0e}) =="
    )
    print(f"  time per drive period: RK4 {per_rk4 * 1e6:.1f} us, DOP853 {per_dop * 1e6:.1f} us")
    print(
        f"  standard curve: RK4 {t_curve:.2f} s measured; DOP853 "
        f"{per_dop * 88 * 600:.1f} s extrapolated from {periods} periods"
    )
    print(f"  speed ratio (medians of {rep}): {per_dop / per_rk4:.0f}x")


if __name__ == "__main__":
    main()
