"""The collapse boundary: for which (A_f, J0·F_ext) the amplitude collapses instead of
recovering, per model reading.

A collapse is where A_f − z reaches d_c/2: the arccos of Eq. 12 has no value, the tip stays
within d_c for the whole cycle (for the exact force of Eq. 5: where the oscillation is
extinguished).  Grid: A_f = 4-44 nm × J0·F_ext = 1-40 nm (40 × 40), τN = 143 µs,
d_c = 3 nm, v_p = 400 nm/s (the Fig. 7 set otherwise), every run until recovery or collapse.

Check: Fig. 3(d), M_w = 95 000: 'a drastic change is observed at the small A_f values 10 and
6 nm ... the amplitudes abruptly decrease, almost down to a zero value', against the Fig. 9
parameters for M_w = 95 000.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np

from tapgrowth.fileio import atomic_write_bytes
from tapgrowth.reproduce import (
    PAPER_SETS,
    VARIANTS,
    Columns,
    paper_parameters,
    parameter_line,
    run_variant,
    write_csv,
)
from tapgrowth.reproduce.base import Check, FigureResult

ID = "collapse"
TITLE = "Collapse boundary over (A_f, J0·F_ext)"

N_GRID = 40
AF_RANGE = (4e-9, 44e-9)
J0F_RANGE = (1e-9, 40e-9)
ALMOST_ZERO = 0.25  # 'almost down to a zero value': A_min below 25 % of A_f


def grid() -> tuple[np.ndarray, np.ndarray]:
    """The (A_f, J0·F_ext) axes [m]."""
    return (np.linspace(*AF_RANGE, N_GRID), np.linspace(*J0F_RANGE, N_GRID))


def base_set() -> dict[str, float]:
    """The fixed parameters of the grid (Fig. 7 set without J0·F_ext)."""
    return {k: v for k, v in PAPER_SETS["fig7"].items() if k != "j0_fext"}


@functools.lru_cache(maxsize=1)
def compute() -> dict[str, dict[str, np.ndarray]]:
    """``{variant key: {"collapsed", "collapse_time", "min_amplitude"}}``, arrays of shape
    (J0·F_ext, A_f) (cached)."""
    afs, j0fs = grid()
    s = base_set()
    out = {}
    for v in VARIANTS:
        col = np.zeros((j0fs.size, afs.size), dtype=bool)
        tc = np.full(col.shape, math.nan)
        amin = np.full(col.shape, math.nan)
        for i, j0f in enumerate(j0fs):
            for j, af in enumerate(afs):
                r = run_variant(v, free_amplitude=float(af), j0_fext=float(j0f), **s)
                col[i, j] = r.summary.collapsed
                tc[i, j] = r.summary.collapse_time
                amin[i, j] = r.summary.min_amplitude
        out[v.key] = {"collapsed": col, "collapse_time": tc, "min_amplitude": amin}
    return out


def linear_avalanche(afs: np.ndarray, cutoff: float) -> np.ndarray:
    """J0·F_ext [m] where c = P/(2A_f) = 1 (β_e = 0 in Eq. A9): 2π A_f^{3/2}/sqrt(2 d_c)."""
    result: np.ndarray = 2.0 * math.pi * afs**1.5 / math.sqrt(2.0 * cutoff)
    return result


def _checks() -> list[Check]:
    out = []
    s = PAPER_SETS["fig9-Mw95000"]
    for v in VARIANTS:
        rel = []
        for af in (6e-9, 10e-9):
            r = run_variant(v, free_amplitude=af, **s)
            rel.append((af, r.summary.min_amplitude / af, r.summary.collapsed))
        ok = all(c or x < ALMOST_ZERO for _, x, c in rel)
        out.append(
            Check(
                f"fig3d-Mw95000-{v.key}",
                f"A_min/A_f at A_f = 6 nm; 10 nm, Fig. 9 parameters for M_w = 95 000, {v.label}",
                "almost 0 (both)",
                "; ".join(f"{x:.3g}" for _, x, _ in rel),
                "1",
                "Sec. II.B, Fig. 3(d), Fig. 9",
                ok,
                f"agrees if each collapses (A = d_c/2, the tip held in the d_c layer) or drops "
                f"below {ALMOST_ZERO:g} A_f; collapsed: "
                + ", ".join(f"{af * 1e9:g} nm {'yes' if c else 'no'}" for af, _, c in rel)
                + f"; {parameter_line(s)}",
            )
        )
    return out


def run(outdir: Path) -> FigureResult:
    """Compute, plot, write collapse.png, collapse.csv and collapse_boundary.csv."""
    from tapgrowth.plotting import render_png
    from tapgrowth.plotting.reproduce import figure_collapse

    outdir = Path(outdir)
    afs, j0fs = grid()
    res = compute()
    cols, bnd = Columns(), Columns()
    jj, aa = np.meshgrid(j0fs, afs, indexing="ij")
    for v in VARIANTS:
        m = res[v.key]
        cols.add(
            variant=v.key,
            free_amplitude_m=aa.ravel(),
            j0_fext_m=jj.ravel(),
            collapsed=m["collapsed"].ravel(),
            collapse_time_s=m["collapse_time"].ravel(),
            min_amplitude_m=m["min_amplitude"].ravel(),
        )
        crit = []
        for j in range(afs.size):
            hit = np.flatnonzero(m["collapsed"][:, j])
            crit.append(float(j0fs[hit[0]]) if hit.size else math.nan)
        bnd.add(variant=v.key, free_amplitude_m=afs, smallest_collapsing_j0_fext_m=crit)
    data = write_csv(outdir / "collapse.csv", cols.data)
    boundary = write_csv(outdir / "collapse_boundary.csv", bnd.data)
    s = base_set()
    ref = (afs, linear_avalanche(afs, s["cutoff_distance"]))
    ok = ref[1] <= j0fs[-1]
    points = [
        (af, PAPER_SETS["fig7"]["j0_fext"], "Fig. 7")
        for af in (8e-9, 10e-9, 12e-9, 15e-9, 18e-9, 22e-9, 30e-9)
    ]
    points.append((PAPER_SETS["fig8"]["free_amplitude"], PAPER_SETS["fig8"]["j0_fext"], ""))
    footer = (
        f"{parameter_line(s)}; grid {N_GRID} × {N_GRID}; dots: the Fig. 7 curves "
        "(J0·F_ext = 15 nm) and Fig. 8 (14 nm, A_f = 15 nm); dashed: c = P/2A_f = 1"
    )
    png = outdir / "collapse.png"
    atomic_write_bytes(
        png,
        render_png(
            figure_collapse(
                afs,
                j0fs,
                {k: v["collapsed"] for k, v in res.items()},
                [(v.key, v.label) for v in VARIANTS],
                (ref[0][ok], ref[1][ok]),
                points,
                TITLE,
                footer,
            )
        ),
    )
    caption = (
        "Where the amplitude collapses (red: A_f − z reaches d_c/2, the arccos of Eq. 12 has "
        "no value and the tip stays within d_c for the whole cycle) instead of passing a "
        f"minimum and recovering, over A_f = {AF_RANGE[0] * 1e9:g}-{AF_RANGE[1] * 1e9:g} nm "
        f"and J0·F_ext = {J0F_RANGE[0] * 1e9:g}-{J0F_RANGE[1] * 1e9:g} nm ({N_GRID} × "
        f"{N_GRID} runs per model), {parameter_line(s)}. One panel per model, and their "
        "boundaries overlaid. With Eq. 13 read literally the height grows by ≈ S T/τN per "
        "cycle without bound, so nearly every run collapses. The dashed line is where the "
        "linearized solution (Eq. A9) turns into an exponential avalanche (c = P/(2A_f) = 1, "
        "β_e = 0), J0·F_ext = 2π A_f^{3/2}/sqrt(2 d_c). Dots: the parameters of Figs. 7 and 8. "
        "With the exact force of Eq. 5 (J0 = J0·F_ext/F_ext(0.165 nm)) the source is ~5 times "
        "weaker and the amplitude collapses only where it is extinguished. "
        "collapse_boundary.csv lists the smallest collapsing J0·F_ext per A_f."
    )
    params = {
        **paper_parameters(s),
        "A_f": f"{AF_RANGE[0] * 1e9:g}-{AF_RANGE[1] * 1e9:g} nm",
        "J0·F_ext": f"{J0F_RANGE[0] * 1e9:g}-{J0F_RANGE[1] * 1e9:g} nm",
    }
    return FigureResult(ID, TITLE, caption, png, (data, boundary), tuple(_checks()), params)
