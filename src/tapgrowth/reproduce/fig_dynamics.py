"""Time-domain simulator figure: approach-retract curves with hysteresis (as Figs. 1-2)
and the growth of Fig. 7 from first principles against the core models.

Panels: (a) amplitude against zc for A_f = 44 nm and 2 nm (the paper's Fig. 2 amplitudes), the
paper's lever (k = 40 N/m assumed), rigid surface, vdW + DMT (E* = 1 GPa), stepwise approach
then retract with the state carried over, and the harmonic-balance branches (stable solid,
unstable dotted) of the vdW-only balance; (b) the phase; (c) the retraction of Sec. II over a
Kelvin-Voigt surface with the Fig. 7 set mapped to J0 = 15 nm / F_ext(a0), τ_N = 143 µs,
the paper's rectangular force within d_c = 3 nm felt by the surface, stiff contact
(E* = 100 GPa), A_f = 10 nm, v_p = 400 nm/s: time-domain lock-in amplitude, Eq. 2 with the
simulated height, and the core map / continuous models; (d) the minimum amplitude against A_f,
time domain against the core continuous model.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tapgrowth.fileio import atomic_write_bytes
from tapgrowth.reproduce.base import Check, FigureResult

ID = "fig_dynamics"
TITLE = "Time-domain simulator: approach-retract hysteresis and growth from first principles"

# channels of the curve added after the figure's CSV was fixed: left out of it, so that
# `tapgrowth reproduce` writes the same bytes (the JSON of `tapgrowth dynamics` carries them)
_NOT_IN_CSV = ("peak_repulsive_force",)

_CURVES = ((44e-9, 48e-9, 42e-9, 0.1e-9), (2e-9, 6e-9, 0.4e-9, 0.1e-9))
_GROWTH_AF = (8e-9, 10e-9, 15e-9, 22e-9)


def _hysteresis_width(zc: np.ndarray, app: np.ndarray, ret: np.ndarray, af: float) -> float:
    """Width [m] of the zc range where approach and retract amplitudes differ by > 1 % A_f."""
    d = np.abs(app - ret) > 0.01 * af
    if not d.any():
        return 0.0
    step = float(np.median(np.abs(np.diff(zc))))
    return float(d.sum()) * step


def run(outdir: Path) -> FigureResult:
    """Compute, plot and write the figure and its data (deterministic, a few seconds)."""
    from tapgrowth.dynamics import Numerics, TappingSystem, approach_retract
    from tapgrowth.dynamics.growth_comparison import compare_growth, fig7_system
    from tapgrowth.dynamics.harmonic_balance import trace_branches
    from tapgrowth.params import Cantilever, Tip
    from tapgrowth.plotting import render_png
    from tapgrowth.plotting.reproduce import figure_fig_dynamics
    from tapgrowth.reproduce import write_csv

    outdir = Path(outdir)
    data: list[Path] = []
    drawn: list[tuple[float, Any, Any, float, float]] = []
    checks: list[Check] = []
    widths = {}
    for af, hi, lo, step in _CURVES:
        s = TappingSystem(
            free_amplitude=af, numerics=Numerics(steps_per_period=128, periods_per_point=400)
        )
        r = approach_retract(s, hi, lo, step)
        tag = f"{af * 1e9:.0f}nm"
        n = r.zc.size // 2
        app, ret = r.amplitude[: n + 1], r.amplitude[n:][::-1]
        widths[af] = _hysteresis_width(r.zc[: n + 1], app, ret, af)
        br = trace_branches(Cantilever(), Tip(), af, n=400)
        drawn.append((af, r, br, lo, hi))
        # the columns of the CSV are the channels it has always had (byte-identical output)
        df = r.to_dataframe().drop(columns=list(_NOT_IN_CSV))
        data.append(
            write_csv(
                outdir / f"fig_dynamics_curve_{tag}.csv", {c: df[c].to_numpy() for c in df.columns}
            )
        )
        keep = br.valid & (br.zc >= lo) & (br.zc <= hi)
        data.append(
            write_csv(
                outdir / f"fig_dynamics_branches_{tag}.csv",
                {
                    "zc_m": br.zc[keep],
                    "amplitude_m": br.amplitude[keep],
                    "phase_deg": br.phase_deg[keep],
                    "stable": br.stable[keep].astype(int),
                },
            )
        )
        checks.append(
            Check(
                id=f"dyn_hysteresis_{tag}",
                quantity=f"approach-retract hysteresis width, A_f={tag}",
                paper_value="present (44 nm) / absent (2 nm), Fig. 2",
                computed_value=float(widths[af]),
                unit="m",
                source="Fig. 2",
                agrees=(widths[af] > 0) == (af > 10e-9),
                note="k = 40 N/m assumed; vdW bistable window from harmonic balance folds "
                + ", ".join(f"{f * 1e9:.2f}" for f in br.folds)
                + " nm",
            )
        )
    # ---- growth from first principles --------------------------------------------------------
    comp = compare_growth(fig7_system(10e-9, effective_modulus=100e9), duration=12e-3)
    df = comp.to_dataframe()
    idx = np.arange(0, len(df), 4)
    data.append(
        write_csv(
            outdir / "fig_dynamics_growth_10nm.csv", {c: df[c].to_numpy()[idx] for c in df.columns}
        )
    )
    rows: dict[str, list[float]] = {
        "free_amplitude_m": [],
        "sim_min_amplitude_m": [],
        "kv_rectangular_min_amplitude_m": [],
        "map_elapsed_min_amplitude_m": [],
        "eq2_error_indentation_corrected_m": [],
        "eq7_max_rel_error": [],
        "mean_indentation_m": [],
    }
    for af in _GROWTH_AF:
        c = (
            comp
            if af == 10e-9
            else compare_growth(fig7_system(af, effective_modulus=100e9), duration=12e-3)
        )
        sm = c.summary
        rows["free_amplitude_m"].append(af)
        rows["sim_min_amplitude_m"].append(sm["min_amplitude_m"])
        rows["kv_rectangular_min_amplitude_m"].append(sm["kv_rectangular_min_amplitude_m"])
        rows["map_elapsed_min_amplitude_m"].append(sm["map_elapsed_min_amplitude_m"])
        rows["eq2_error_indentation_corrected_m"].append(
            sm["eq2_max_abs_error_indentation_corrected_m"]
        )
        rows["eq7_max_rel_error"].append(sm["eq7_max_rel_error"])
        rows["mean_indentation_m"].append(sm["mean_indentation_m"])
    data.append(
        write_csv(
            outdir / "fig_dynamics_growth_summary.csv", {k: np.array(v) for k, v in rows.items()}
        )
    )
    fig = figure_fig_dynamics(drawn, comp, {k: np.array(v) for k, v in rows.items()})
    png_path = outdir / "fig_dynamics.png"
    atomic_write_bytes(png_path, render_png(fig))
    sm = comp.summary
    j0 = fig7_system(10e-9).surface.compliance
    checks.append(
        Check(
            id="dyn_eq2_adiabatic",
            quantity="max |A − (A_f − z + indentation)|, A_f = 10 nm",
            paper_value="A/T bound: the amplitude follows",
            computed_value=float(sm["eq2_max_abs_error_indentation_corrected_m"]),
            unit="m",
            source="Eq. 2, Sec. III.A",
            agrees=sm["eq2_max_abs_error_indentation_corrected_m"] < 0.05 * 10e-9,
            note=f"peak dh/dt {sm['max_growth_rate_m_per_s']:.3g} m/s vs A/τ "
            f"{sm['adiabatic_bound_m_per_s']:.3g} m/s",
        )
    )
    checks.append(
        Check(
            id="dyn_eq7_static",
            quantity="max relative error of F_ext τres/T (Eq. 12 at simulated A)",
            paper_value="static part only",
            computed_value=float(sm["eq7_max_rel_error"]),
            unit="",
            source="Eq. 7",
            agrees=sm["eq7_max_rel_error"] < 0.1,
            note="rectangular law, attraction felt by the surface, E* = 100 GPa",
        )
    )
    caption = (
        "(a, b) Stepwise approach-retract curves (state carried from point to point) for the "
        "paper's lever with k = 40 N/m: hysteresis window "
        + ", ".join(f"{w * 1e9:.2f} nm at A_f = {a * 1e9:.0f} nm" for a, w in widths.items())
        + "; black: harmonic-balance branches of the vdW-only balance (dotted: unstable). "
        "(c) The Fig. 7 retraction simulated in the time domain over a Kelvin-Voigt surface "
        f"(J0 = {j0:.3g} m/N, τN = 143 µs): minimum "
        f"{sm['min_amplitude_m'] * 1e9:.2f} nm at {sm['time_of_min_s'] * 1e3:.2f} ms against "
        f"{sm['kv_rectangular_min_amplitude_m'] * 1e9:.2f} nm (continuous, rectangular) and "
        f"{sm['map_elapsed_min_amplitude_m'] * 1e9:.2f} nm (map, elapsed). (d) Minimum amplitude "
        "against A_f."
    )
    return FigureResult(
        id=ID,
        title=TITLE,
        caption=caption,
        png=png_path,
        data=tuple(data),
        checks=tuple(checks),
        parameters={
            "spring_constant": "40 N/m (assumed)",
            "effective_modulus": "1 GPa (a, b), 100 GPa (c, d)",
            "steps_per_period": "128",
            "periods_per_point": "400",
        },
    )
