"""Speed of the growth models, side by side with scipy, medians of repeats.

    python benchmarks/bench_growth.py [--repeats N] [--quick]

(``--quick``: only the compiled models' timings, no scipy reference and no processes.)

Prints:
* the cycle map in cycles per second (each reading), target >= 2e7 on one core;
* the map for a creep spectrum of 1, 3 and 5 elements (plus a glassy part), per cycle
  against the Kelvin-Voigt map;
* the continuous model for the same spectra (1, 2, 3, 5 elements, with and without a glassy
  part), per cycle against the Kelvin-Voigt continuous model in the same run, over the 1 s
  retraction (the tip out of reach for its last 81 %) and over its first 0.1 s (in reach);
* the continuous model over a 1 s retraction (292 570 cycles), target < 50 ms once compiled,
  against scipy's solve_ivp (LSODA and RK45 at rtol 1e-8, same equation, same samples) with
  the accuracy of each against Radau at rtol 1e-11;
* the wall time of two successive `tapgrowth simulate` processes (the second must not
  recompile: numba's on-disk cache).

Machines here are shared and noisy: read the ratios and medians, not single timings.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from tapgrowth import GrowthParameters
from tapgrowth.growth import simulate
from tapgrowth.materials import CreepSpectrum
from tapgrowth.params import Polymer, SpectrumPolymer
from tapgrowth.physics import residence_fraction


def median_time(fn, repeats: int) -> float:
    fn()  # compile / warm
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def scipy_kv(p: GrowthParameters, t_eval: np.ndarray, method: str, rtol: float) -> np.ndarray:
    tau = p.polymer.relaxation_time
    af, dc, vp = p.experiment.free_amplitude, p.tip.cutoff_distance, p.experiment.piezo_velocity
    s0 = p.polymer.j0_fext

    def rhs(t_us, y):  # h in nm, t in us
        h = y[0] * 1e-9
        z = h - vp * t_us * 1e-6
        amp, gap = (af, -z) if z < 0 else (af - z, 0.0)
        src = s0 * float(residence_fraction(amp, dc, gap, clip=True))
        return [(src - h) / tau * 1e-6 / 1e-9]

    sol = solve_ivp(
        rhs,
        (0, t_eval[-1] * 1e6),
        [0.0],
        method=method,
        t_eval=t_eval * 1e6,
        rtol=rtol,
        atol=rtol * 1e-3,
    )
    return sol.y[0] * 1e-9


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--quick", action="store_true", help="compiled models only (no scipy)")
    args = ap.parse_args()
    r = args.repeats

    one_second = GrowthParameters().replace(
        piezo_velocity=20e-9, duration=1.0, free_amplitude=15e-9, j0_fext=14e-9
    )
    n = len(simulate(one_second, "map").time) - 1
    print(f"1 s retraction, A_f = 15 nm, J0F_ext = 14 nm, v_p = 20 nm/s: {n} cycles")
    print()
    print(f"{'model':42s} {'median':>10s} {'cycles/s':>12s}")
    for reading in ("literal", "elapsed", "kelvin-voigt"):
        opts = {"reading": reading, "on_collapse": "saturate"}
        for cont in ("physical", "printed"):
            dt = median_time(
                lambda c=cont, o=opts: simulate(one_second, "map", continuation=c, **o), r
            )
            print(f"{'map ' + reading + ' ' + cont:42s} {dt * 1e3:8.2f}ms {n / dt:12.3e}")
    print()
    # the map for a creep spectrum (one Kelvin-Voigt element per retardation time), against
    # the Kelvin-Voigt map above: the per-cycle cost for 1 to 5 elements
    print(f"{'map kelvin-voigt, creep spectrum':42s} {'median':>10s} {'cycles/s':>12s} {'/KV':>6s}")
    kv_opts = {"reading": "kelvin-voigt", "on_collapse": "saturate"}
    kv_dt = median_time(lambda: simulate(one_second, "map", **kv_opts), r)
    for m in (1, 3, 5):
        spec = CreepSpectrum(tuple([1.0] * m), tuple(10.0 ** np.arange(m, dtype=float)), 0.2)
        pol = SpectrumPolymer(
            **{f.name: getattr(one_second.polymer, f.name) for f in dataclasses.fields(Polymer)},
            spectrum=spec,
        )
        pp = dataclasses.replace(one_second, polymer=pol)
        dt = median_time(lambda pp=pp: simulate(pp, "map", **kv_opts), r)
        print(
            f"{f'  {m} element(s) + glassy':42s} {dt * 1e3:8.2f}ms {n / dt:12.3e} {dt / kv_dt:6.2f}"
        )
    print()
    # the continuous model for the same spectra, against the Kelvin-Voigt continuous model in
    # the same run: the per-cycle cost for 1 to 5 elements, over the whole second (the tip out
    # of reach for its last 81 %) and over its first 0.1 s (in reach throughout)
    for label_run, pr in (
        ("1 s", one_second),
        ("first 0.1 s, in reach", one_second.replace(duration=0.1)),
    ):
        print(
            f"{'kv adaptive, creep spectrum, ' + label_run:42s} {'median':>10s} "
            f"{'cycles/s':>12s} {'/KV':>6s}"
        )
        nr = len(simulate(pr, "map").time) - 1
        kv_dt = median_time(lambda pr=pr: simulate(pr, "kv", on_collapse="saturate"), r)
        print(f"{'  Kelvin-Voigt (Eq. 9)':42s} {kv_dt * 1e3:8.2f}ms {nr / kv_dt:12.3e} {1.0:6.2f}")
        for m in (1, 2, 3, 5):
            for glassy in (0.0, 0.2):
                spec = CreepSpectrum(
                    tuple([1.0] * m), tuple(10.0 ** np.arange(m, dtype=float)), glassy
                )
                pol = SpectrumPolymer(
                    **{f.name: getattr(pr.polymer, f.name) for f in dataclasses.fields(Polymer)},
                    spectrum=spec,
                )
                pp = dataclasses.replace(pr, polymer=pol)
                dt = median_time(lambda pp=pp: simulate(pp, "kv", on_collapse="saturate"), r)
                label = f"  {m} element(s)" + (" + glassy" if glassy else "")
                print(f"{label:42s} {dt * 1e3:8.2f}ms {nr / dt:12.3e} {dt / kv_dt:6.2f}")
        print()
    if args.quick:
        for cont in ("physical", "printed"):
            dt = median_time(lambda c=cont: simulate(one_second, "kv", continuation=c), r)
            print(f"kv 1 s retraction {cont:9s} adaptive: {dt * 1e3:7.2f} ms")
        return
    # the continuous model, against scipy, on the same samples
    ref_params = one_second.replace(duration=0.02)  # scipy is too slow for the full second
    kv_small = simulate(ref_params, "kv", continuation="printed")
    t_eval = kv_small.time
    t_ref = time.perf_counter()
    radau = scipy_kv(ref_params, t_eval, "Radau", 1e-11)
    t_ref = time.perf_counter() - t_ref
    scale = np.max(np.abs(radau))
    print(
        f"continuous model, {len(t_eval) - 1} cycles (20 ms), accuracy vs Radau rtol 1e-11 "
        f"({t_ref:.1f} s):"
    )
    print(f"{'integrator':42s} {'median':>10s} {'max rel err':>12s} {'ratio':>8s}")
    rows = []
    for label, fn in [
        ("tapgrowth kv adaptive RK4", lambda: simulate(ref_params, "kv", continuation="printed")),
        (
            "tapgrowth kv fixed RK4, 1 step/cycle",
            lambda: simulate(ref_params, "kv", continuation="printed", steps_per_cycle=1),
        ),
    ]:
        dt = median_time(fn, r)
        err = np.max(np.abs(fn().height - radau)) / scale
        rows.append((label, dt, err))
    for method in ("LSODA", "RK45"):
        dt = median_time(lambda m=method: scipy_kv(ref_params, t_eval, m, 1e-8), max(1, r // 3))
        err = np.max(np.abs(scipy_kv(ref_params, t_eval, method, 1e-8) - radau)) / scale
        rows.append((f"scipy solve_ivp {method} rtol 1e-8", dt, err))
    base = rows[0][1]
    for label, dt, err in rows:
        print(f"{label:42s} {dt * 1e3:8.2f}ms {err:12.2e} {dt / base:7.0f}x")
    print()
    for cont in ("physical", "printed"):
        for steps, label in ((0, "adaptive"), (1, "fixed 1/cycle")):
            dt = median_time(
                lambda c=cont, s=steps: simulate(
                    one_second, "kv", continuation=c, steps_per_cycle=s
                ),
                r,
            )
            print(
                f"kv 1 s retraction {cont:9s} {label:14s}: {dt * 1e3:7.2f} ms "
                f"({n / dt:.3e} cycles/s; target < 50 ms)"
            )
    print()
    env = dict(os.environ)
    cmd = [sys.executable, "-m", "tapgrowth", "simulate", "--json"]
    walls = []
    for _ in range(3):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, env=env)
        walls.append(time.perf_counter() - t0)
    print(
        "tapgrowth simulate --json, three successive processes: "
        + ", ".join(f"{w:.2f} s" for w in walls)
        + " (equal times: kernels loaded from numba's cache, not recompiled)"
    )


if __name__ == "__main__":
    main()
