"""Posterior sampling speed, and the coverage table of docs/inference.md.

    PYTHONPATH=src python benchmarks/bench_inference.py [--repeats 3]
    PYTHONPATH=src python benchmarks/bench_inference.py --coverage a11 [--seeds 50]
    PYTHONPATH=src python benchmarks/bench_inference.py --coverage kv [--seeds 20]
    PYTHONPATH=src python benchmarks/bench_inference.py --likelihood [--repeats 5]

Speed: wall time of :func:`tapgrowth.analysis.inference.sample_posterior` with the
fixed-length run of 32 walkers × 3000 steps, 1000 burn-in (``--steps``, ``--burn``; the run
sampled until converged is benchmarks/bench_convergence.py's) on the paper's Sec. IV regime
(A_f = 36 nm, J0·F_ext = 20 nm, τN = 143 µs, d_c = 3 nm, v_p = 400 nm/s, 0.05 nm noise): an
Eq. A11 curve (600 points; the compiled χ²) and a Kelvin-Voigt curve fitted with ``kv``
(d_c fixed, 400 points; one core simulation per parameter set), and the effective samples
per second (the smallest ESS over the parameters / wall time) and the CPU time of the
process (the wall time on an idle core), beside the targets (A11 < 10 s, kv < 2 min on 2
cores).  Median of ``--repeats`` runs (kv: a third as many, at least one).  The χ² of all
walkers of a step is one compiled call for both
(:mod:`tapgrowth.analysis.linear_likelihood`, :mod:`tapgrowth.analysis.kv_likelihood`).

Likelihood: the χ² of one parameter set (of 32 about the least-squares optimum, one call as
the sampler makes it) for kv, map, kv-spectrum and kv2 on the kv curve above, through the
compiled loop (:func:`tapgrowth.analysis.kv_likelihood.nonlinear_chi2`) and through the
registry's residual (:func:`tapgrowth.growth.simulate` per set) side by side: medians of
``--repeats`` calls, and their ratio.

Coverage: ``--seeds`` curves of known truth (seeds 100, 101, ...; the onset given; A11:
300 points as in the test suite), the
fraction of them whose 68 % / 95 % interval contains the true value of each parameter, and
the 99.7 % binomial range of that fraction.  Figures only: nothing is asserted (the test
suite asserts both coverages, with the run of ``--walkers 16 --steps 1000 --burn 300``).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from typing import Any

from tapgrowth.analysis.fitting import model_z
from tapgrowth.analysis.inference import DEFAULT_BURN, DEFAULT_STEPS, sample_posterior
from tapgrowth.analysis.synthetic import curve_from_function, curve_from_result
from tapgrowth.io.curves import Curve

AF, VP, NOISE = 36e-9, 400e-9, 0.05e-9
TRUE_A11 = {"p": 20e-9 / math.pi * math.sqrt(2 * 3e-9), "beta": 1 / 143e-6, "alpha": 1.0}
TRUE_KV = {"j0_fext": 20e-9, "relaxation_time": 143e-6, "alpha": 1.0}
LEAD = 20


def a11_curve(seed: int, n_points: int = 600, lead: int = LEAD) -> tuple[Curve, float]:
    """An Eq. A11 curve and its onset [s]."""
    dur = 0.0068
    c = curve_from_function(
        lambda t: model_z("a11", t, TRUE_A11, AF, VP),
        AF,
        VP,
        dur,
        n_points=n_points,
        noise=NOISE,
        seed=seed,
        lead=lead,
    )
    return c, lead * dur / (n_points - 1)


def kv_curve(seed: int, n_points: int = 400) -> tuple[Curve, float]:
    """A Kelvin-Voigt curve (α = 1: the observed velocity is v_p) and its onset [s]."""
    from tapgrowth.growth import simulate
    from tapgrowth.params import GrowthParameters

    base = GrowthParameters().replace(
        j0_fext=20e-9,
        relaxation_time=143e-6,
        cutoff_distance=3e-9,
        piezo_velocity=VP,
        free_amplitude=AF,
    )
    r = simulate(base, model="kv")
    dur = float(r.time[-1])
    c = curve_from_result(r, n_points=n_points, duration=dur, noise=NOISE, seed=seed, lead=LEAD)
    return c, LEAD * dur / (n_points - 1)


def run(model: str, seed: int, coverage: bool = False, **kw: Any) -> Any:
    """A posterior of ``model`` on the curve of noise ``seed``; coverage: the test suite's
    curves (A11: 300 points, 10 before the onset; noise seed 100 + sampler seed)."""
    if model == "a11":
        c, t0 = a11_curve(100 + seed, 300, 10) if coverage else a11_curve(seed)
        return sample_posterior(c, "a11", t0=t0, seed=seed, **kw)
    c, t0 = kv_curve(100 + seed if coverage else seed)
    return sample_posterior(c, "kv", t0=t0, fix={"cutoff_distance": 3e-9}, seed=seed, **kw)


TARGET_S = {"a11": 10.0, "kv": 120.0}


def speed(repeats: int, **kw: Any) -> None:
    import os

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    print(f"load average at start: {load:.1f} on {os.cpu_count()} cores")
    print(
        "| model | wall time [s] | target [s] | CPU time [s] | min ESS | ESS/s (wall) | "
        "acceptance | converged |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for model, n in (("a11", repeats), ("kv", max(1, repeats // 3))):
        times, cpus, posts = [], [], []
        for k in range(n):
            t, c = time.perf_counter(), time.process_time()
            posts.append(run(model, k, **kw))
            times.append(time.perf_counter() - t)
            cpus.append(time.process_time() - c)
        w, cpu = statistics.median(times), statistics.median(cpus)
        p = posts[-1]
        ess = min(p.n_effective.values())
        print(
            f"| {model} | {w:.2f} | < {TARGET_S[model]:g} | {cpu:.2f} | {ess:.0f} | "
            f"{ess / w:.0f} | {p.acceptance_fraction:.2f} | {p.converged} |"
        )


def likelihood(repeats: int) -> None:
    import numpy as np

    from tapgrowth.analysis.fitting import fit_curve
    from tapgrowth.analysis.inference import _chi2_function, posterior_problem

    c, t0 = kv_curve(0)
    print("| model | compiled [ms/set] | through simulate [ms/set] | ratio |")
    print("|---|---|---|---|")
    for model in ("kv", "map", "kv-spectrum", "kv2"):
        fit = fit_curve(c, model, t0=t0, fix={"cutoff_distance": 3e-9})
        problem = posterior_problem(fit)
        fast = _chi2_function(problem)
        assert fast is not problem.chi2, model
        best = np.array([fit.value(n) for n in problem.free])
        theta = best * (1 + 1e-3 * np.random.default_rng(0).standard_normal((32, len(best))))
        fast(theta)
        per_set = {}
        for label, f in (("compiled", fast), ("simulate", problem.chi2)):
            ts = []
            for _ in range(repeats):
                t = time.perf_counter()
                f(theta)
                ts.append(time.perf_counter() - t)
            per_set[label] = statistics.median(ts) / len(theta) * 1e3
        print(
            f"| {model} | {per_set['compiled']:.3f} | {per_set['simulate']:.3f} | "
            f"{per_set['simulate'] / per_set['compiled']:.2f} |"
        )


def coverage(model: str, seeds: int, **kw: Any) -> None:
    from scipy.stats import binom

    truth = TRUE_A11 if model == "a11" else TRUE_KV
    hits = {n: [0, 0] for n in truth}
    n_conv = 0
    for s in range(seeds):
        p = run(model, s, coverage=True, **kw)
        n_conv += p.converged
        q = p.quantiles()
        for n, v in truth.items():
            hits[n][0] += q[n]["q16"] <= v <= q[n]["q84"]
            hits[n][1] += q[n]["q025"] <= v <= q[n]["q975"]
    r68 = binom.interval(0.997, seeds, 0.68)
    r95 = binom.interval(0.997, seeds, 0.95)
    print(f"{model}: {seeds} curves, {n_conv} converged; run {kw or 'default'}")
    print("| parameter | in 68 % interval | in 95 % interval |")
    print("|---|---|---|")
    for n, (a, b) in hits.items():
        print(f"| `{n}` | {a}/{seeds} = {a / seeds:.2f} | {b}/{seeds} = {b / seeds:.2f} |")
    print(
        f"| 99.7 % binomial range | {r68[0]:.0f} … {r68[1]:.0f} of {seeds} | "
        f"{r95[0]:.0f} … {r95[1]:.0f} of {seeds} |"
    )
    for n, (a, b) in hits.items():
        print(f"{n}: {a}/{seeds} in 68 %, {b}/{seeds} in 95 %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--coverage", choices=["a11", "kv"], default=None)
    ap.add_argument("--seeds", type=int, default=None)
    ap.add_argument("--walkers", type=int, default=None)
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--burn", type=int, default=None)
    ap.add_argument("--likelihood", action="store_true", help="χ² per set, both ways")
    a = ap.parse_args()
    kw = {k: v for k, v in (("walkers", a.walkers), ("steps", a.steps), ("burn", a.burn)) if v}
    kw.setdefault("steps", DEFAULT_STEPS)  # the fixed-length run these figures have measured
    kw.setdefault("burn", DEFAULT_BURN)
    if a.likelihood:
        likelihood(max(3, a.repeats))
    elif a.coverage:
        coverage(a.coverage, a.seeds or (50 if a.coverage == "a11" else 20), **kw)
    else:
        speed(a.repeats, **kw)


if __name__ == "__main__":
    main()
