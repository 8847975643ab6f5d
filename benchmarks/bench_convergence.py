"""Do posteriors converge with the defaults?  Per curve: τ, steps run, wall and CPU time.

    PYTHONPATH=src python benchmarks/bench_convergence.py [--model a11|kv|both] [--curves 20]
        [--steps N] [--sampler whitened|native] [--seed0 0]

The curves of issue 18 (item 3), sampled as ``tapgrowth fit FILE --model M --method mcmc``
does with its defaults (32 walkers, sampled until converged up to 20 000 steps, the onset
fitted, every parameter of the model free, sampler seed 0), noise seeds ``seed0``,
``seed0 + 1``, ...:

* ``a11``: Eq. A11 with A_f = 32 nm, v_p = 400 nm/s, p = 7.8 nm^1.5, β = 5000 /s, α = 0.25,
  600 points over 6 ms (20 before the onset), noise 0.05 nm;
* ``kv``: the continuous Kelvin-Voigt model with A_f = 12 nm, J0·F_ext = 15 nm, τN = 143 µs,
  d_c = 3 nm, v_p = 400 nm/s, 400 points over 8 ms (20 before the onset), noise 0.05 nm,
  fitted with kv (J0·F_ext, τN, d_c and α free).

Prints one line per curve (the largest τ over the parameters, the steps run and the burn-in,
why the run stopped, wall and CPU time (``time.process_time``) of the fit and the sampling,
converged, the reduced χ² of the best fit, the acceptance fraction), then the count
converged and the median and worst wall and CPU time, with the load average before and
after (the machine is shared: the CPU time is the one to compare; a short run first
compiles the kernels, outside the times).  Figures only: nothing is
asserted.  ``--steps N``: a fixed-length run; ``--steps 3000 --sampler native`` is the run of
before issue 18.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

from tapgrowth.analysis.fitting import model_z
from tapgrowth.analysis.inference import sample_posterior
from tapgrowth.analysis.synthetic import curve_from_function, curve_from_result
from tapgrowth.io.curves import Curve

VP, NOISE, LEAD = 400e-9, 0.05e-9, 20
A11 = {"p": 7.8 * 1e-9**1.5, "beta": 5000.0, "alpha": 0.25}
A11_AF, A11_DURATION, A11_POINTS = 32e-9, 6e-3, 600
KV_AF, KV_DURATION, KV_POINTS = 12e-9, 8e-3, 400


def a11_curve(seed: int) -> Curve:
    """The Eq. A11 curve of noise ``seed``."""
    return curve_from_function(
        lambda t: model_z("a11", t, A11, A11_AF, VP),
        A11_AF,
        VP,
        A11_DURATION,
        n_points=A11_POINTS,
        noise=NOISE,
        seed=seed,
        lead=LEAD,
    )


def kv_curve(seed: int) -> Curve:
    """The Kelvin-Voigt curve of noise ``seed``."""
    from tapgrowth.growth import simulate
    from tapgrowth.params import GrowthParameters

    base = GrowthParameters().replace(
        j0_fext=15e-9,
        relaxation_time=143e-6,
        cutoff_distance=3e-9,
        piezo_velocity=VP,
        free_amplitude=KV_AF,
    )
    r = simulate(base, model="kv")
    return curve_from_result(
        r, n_points=KV_POINTS, duration=KV_DURATION, noise=NOISE, seed=seed, lead=LEAD
    )


def load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan


def run(model: str, curves: int, seed0: int, steps: int | None, sampler: str) -> None:
    make = a11_curve if model == "a11" else kv_curve
    sample_posterior(make(seed0), model, steps=40, burn=10)  # compile the kernels first
    print(f"{model}: {curves} curves, load average {load():.1f} on {os.cpu_count()} cores")
    print(
        "| seed | max τ [steps] | steps | burn | stopped | wall [s] | CPU [s] | converged "
        "| reduced χ² | acceptance |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    walls, cpus, n_conv = [], [], 0
    for s in range(seed0, seed0 + curves):
        c = make(s)
        t, cpu = time.perf_counter(), time.process_time()
        post = sample_posterior(c, model, steps=steps, sampler=sampler)
        walls.append(time.perf_counter() - t)
        cpus.append(time.process_time() - cpu)
        tau = max(post.autocorr_time.values())
        n_conv += post.converged
        print(
            f"| {s} | {tau:.1f} | {post.steps} | {post.burn} | {post.stopped} | "
            f"{walls[-1]:.1f} | {cpus[-1]:.1f} | {post.converged} | "
            f"{post.fit.reduced_chi2:.3f} | {post.acceptance_fraction:.2f} |",
            flush=True,
        )
    print(
        f"{model}: {n_conv}/{curves} converged; wall median {statistics.median(walls):.1f} s, "
        f"worst {max(walls):.1f} s; CPU median {statistics.median(cpus):.1f} s, worst "
        f"{max(cpus):.1f} s; load average at the end {load():.1f}",
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", choices=["a11", "kv", "both"], default="both")
    ap.add_argument("--curves", type=int, default=20)
    ap.add_argument("--seed0", type=int, default=0)
    ap.add_argument("--steps", type=int, default=None, help="a fixed-length run")
    ap.add_argument("--sampler", choices=["whitened", "native"], default="whitened")
    a = ap.parse_args()
    for m in ("a11", "kv") if a.model == "both" else (a.model,):
        run(m, a.curves, a.seed0, a.steps, a.sampler)


if __name__ == "__main__":
    main()
