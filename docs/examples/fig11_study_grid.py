"""The Fig. 11 study over the slow element's time and weight (docs/paper-notes.md).

For each polymer: synthetic Sec. IV curves at A_f = 28-44 nm (the map with the exact
Kelvin-Voigt step, 600 points, 0.05 nm noise, the seeds of ``tapgrowth reproduce``), fitted
with Eq. A11; printed: the change of p, τN and α over the range (weighted slope × 16 nm, its
significance), the largest χ² per point after the minimum of the amplitude and the largest
lag-1 autocorrelation of the residuals in units of 1/√n.  Also: the noise-free drift of the
linearisation (0.002 nm of noise).

Run:  python docs/examples/fig11_study_grid.py [OUTDIR]   (OUTDIR unused; about 10 s)
"""

from __future__ import annotations

from tapgrowth.analysis.fitting import fit_curve
from tapgrowth.reproduce.fig11_study import (
    STUDY_AMPLITUDES,
    Case,
    case_curve,
    residual_statistics,
    trend_rows,
)


def study(case: Case, noise: float = 0.05e-9) -> str:
    rows = []
    for k, af in enumerate(STUDY_AMPLITUDES):
        _, c = case_curve(case, af, noise=noise, seed=2000 + k, n_points=600, lead=20)
        f = fit_curve(c, "a11")
        rows.append(
            {
                "case": case.key,
                "free_amplitude_m": af,
                **{n: f.value(n) for n in ("p", "alpha")},
                **{f"{n}_stderr": f.stderr(n) for n in ("p", "alpha")},
                "tau_n": 1 / f.value("beta"),
                "tau_n_stderr": f.stderr("beta") / f.value("beta") ** 2,
                **residual_statistics(f),
            }
        )
    t = {r["parameter"]: r for r in trend_rows(rows)}
    late = max(r["chi2_late"] for r in rows)
    lag = max(r["lag1_sigmas"] for r in rows)
    cells = [
        f"{100 * t[n]['relative_change']:+6.1f} % ({t[n]['slope_sigmas']:+5.1f} σ)"
        for n in ("p", "tau_n")
    ]
    a = [r["alpha"] for r in rows]
    return f"{cells[0]:>19s} {cells[1]:>19s} {min(a):6.3f}-{max(a):5.3f} {late:7.2f} {lag:6.1f}"


print(f"{'polymer':34s} {'p':>19s} {'τN':>19s} {'α':>12s} {'χ² late':>7s} {'lag1':>6s}")
print(f"{'one KV element, 0.002 nm noise':34s} {study(Case('kv', 'kv'), 0.002e-9)}")
print(f"{'one KV element':34s} {study(Case('kv', 'kv'))}")
print(f"{'cylinder (1 + h/Φ), Φ = 20 nm':34s} {study(Case('cyl', 'cyl', cylinder=True))}")
for ratio in (10.0, 30.0, 100.0):
    for weight in (0.25, 0.5, 1.0):
        case = Case("slow", "slow", ratio, weight)
        print(f"{f'slow element {weight:g} J0 at {ratio:g} τN':34s} {study(case)}")
case = Case("both", "both", 30.0, 0.5, cylinder=True)
print(f"{'slow 0.5 J0 at 30 τN + cylinder':34s} {study(case)}")
