"""Plots of the Fig. 11 study (:mod:`tapgrowth.reproduce.fig11_study`).

Every ``plot_*`` takes the study's rows (a sequence of dicts, or a DataFrame's records: the
columns of the CSVs ``fig11_study.csv``, ``fig11_study_residuals.csv``,
``fig11_study_posterior.csv``) and an optional Axes and returns the Axes it drew on (the
convention of :mod:`tapgrowth.plotting`); :func:`figure_fig11_study` composes them.  Lengths
are drawn in nm, times in ms; parameters relative to their true values.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from tapgrowth.plotting import pyplot

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "figure_fig11_study",
    "plot_model_comparison",
    "plot_posterior_parameter",
    "plot_study_fit_quality",
    "plot_study_parameter",
    "plot_study_residuals",
]

NM = 1e9
Rows = Sequence[Mapping[str, Any]]

#: marker and colour of each case of the study
STYLE: dict[str, tuple[str, str]] = {
    "kv": ("o", "0.25"),
    "slow": ("s", "C0"),
    "cylinder": ("^", "C1"),
    "both": ("v", "C3"),
}
LABELS = {"p": "p / p_true", "tau_n": "τN / τN,true", "alpha": "α", "beta": "β / β_true"}


def _axes(ax: Axes | None, figsize: tuple[float, float] = (4.0, 3.2)) -> Axes:
    if ax is not None:
        return ax
    _, new = pyplot().subplots(figsize=figsize)
    return new  # type: ignore[no-any-return]


def _groups(rows: Rows, column: str = "case") -> list[tuple[str, list[Mapping[str, Any]]]]:
    keys = list(dict.fromkeys(str(r[column]) for r in rows))
    return [(k, [r for r in rows if str(r[column]) == k]) for k in keys]


def _col(rows: Rows, name: str) -> np.ndarray:
    return np.asarray([float(r[name]) for r in rows], dtype=np.float64)


def plot_study_parameter(
    rows: Rows,
    ax: Axes | None = None,
    *,
    name: str = "p",
    truth: float | None = None,
    **kwargs: Any,
) -> Axes:
    """The A11 parameter ``name`` (``p``, ``tau_n``, ``alpha``) against A_f [nm], one series
    per case, error bars its standard error; divided by ``truth`` when given."""
    ax = _axes(ax)
    scale = 1.0 if truth is None else 1.0 / truth
    for key, sub in _groups(rows):
        marker, colour = STYLE.get(key, ("o", "C7"))
        style: dict[str, Any] = {
            "fmt": marker + "-",
            "ms": 4,
            "capsize": 2,
            "lw": 0.8,
            "color": colour,
        }
        style.update(kwargs)
        ax.errorbar(
            _col(sub, "free_amplitude_m") * NM,
            _col(sub, name) * scale,
            yerr=_col(sub, f"{name}_stderr") * scale,
            label=key,
            **style,
        )
    if truth is not None or name == "alpha":
        ax.axhline(1.0, color="0.5", ls="--", lw=0.8)
    ax.set_xlabel("A_f [nm]")
    ax.set_ylabel(LABELS.get(name, name) if truth is not None or name == "alpha" else name)
    return ax


def plot_study_fit_quality(rows: Rows, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """The mean squared normalised residual of the A11 fit after the minimum of the amplitude
    (filled) and before it (open), against A_f, per case; 1 is a fit within the noise."""
    ax = _axes(ax)
    for key, sub in _groups(rows):
        marker, colour = STYLE.get(key, ("o", "C7"))
        x = _col(sub, "free_amplitude_m") * NM
        ax.plot(
            x,
            _col(sub, "chi2_late"),
            marker + "-",
            color=colour,
            ms=4,
            lw=0.8,
            label=f"{key}, after min",
            **kwargs,
        )
        ax.plot(
            x,
            _col(sub, "chi2_early"),
            marker + ":",
            color=colour,
            ms=4,
            lw=0.8,
            mfc="none",
            **kwargs,
        )
    ax.axhline(1.0, color="0.5", ls="--", lw=0.8)
    ax.set_yscale("log")
    ax.set_xlabel("A_f [nm]")
    ax.set_ylabel("χ² per point (A11)")
    return ax


def plot_study_residuals(
    residuals: Rows,
    ax: Axes | None = None,
    *,
    free_amplitude: float | None = None,
    **kwargs: Any,
) -> Axes:
    """The binned residuals z − z_A11 [nm] against time [ms], one line per case, at the
    A_f given (default the smallest)."""
    ax = _axes(ax)
    afs = sorted({float(r["free_amplitude_m"]) for r in residuals})
    af = afs[0] if free_amplitude is None else free_amplitude
    sel = [r for r in residuals if abs(float(r["free_amplitude_m"]) - af) < 1e-15]
    for key, sub in _groups(sel):
        marker, colour = STYLE.get(key, ("o", "C7"))
        ax.plot(
            _col(sub, "time_s") * 1e3,
            _col(sub, "residual_m") * NM,
            marker + "-",
            color=colour,
            ms=3,
            lw=0.8,
            label=key,
            **kwargs,
        )
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("t − t0 [ms]")
    ax.set_ylabel(f"binned residual [nm], A_f = {af * NM:.0f} nm")
    return ax


def plot_posterior_parameter(
    rows: Rows,
    ax: Axes | None = None,
    *,
    name: str = "p",
    truth: float | None = None,
    **kwargs: Any,
) -> Axes:
    """Posterior median with its 68 % (thick) and 95 % (thin) intervals of ``name`` against
    A_f, divided by ``truth`` when given; the least-squares value ± σ beside it (grey)."""
    ax = _axes(ax)
    scale = 1.0 if truth is None else 1.0 / truth
    x = _col(rows, "free_amplitude_m") * NM
    med = _col(rows, f"{name}_median") * scale
    for lo, hi, lw in (("q025", "q975", 0.8), ("q16", "q84", 2.6)):
        ax.vlines(
            x,
            _col(rows, f"{name}_{lo}") * scale,
            _col(rows, f"{name}_{hi}") * scale,
            color="C2",
            lw=lw,
        )
    ax.plot(x, med, "o", color="C2", ms=4, label="posterior", **kwargs)
    if f"{name}_lsq" in rows[0]:
        ax.errorbar(
            x + 0.45,
            _col(rows, f"{name}_lsq") * scale,
            yerr=_col(rows, f"{name}_lsq_stderr") * scale,
            fmt="s",
            color="0.55",
            ms=3,
            capsize=2,
            lw=0.8,
            label="least squares",
        )
    if truth is not None:
        ax.axhline(1.0, color="0.5", ls="--", lw=0.8)
    ax.set_xlabel("A_f [nm]")
    ax.set_ylabel(LABELS.get(name, name) + " (posterior)")
    return ax


def plot_model_comparison(rows: Rows, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """AIC_kv − AIC_a11 and BIC_kv − BIC_a11 per curve against A_f; the band |Δ| < 2 is no
    evidence either way (positive: a11 preferred)."""
    ax = _axes(ax)
    x = _col(rows, "free_amplitude_m") * NM
    ax.axhspan(-2.0, 2.0, color="0.9")
    ax.plot(x, _col(rows, "delta_aic_kv_minus_a11"), "o-", ms=4, lw=0.8, label="ΔAIC", **kwargs)
    ax.plot(x, _col(rows, "delta_bic_kv_minus_a11"), "x:", ms=4, lw=0.8, label="ΔBIC", **kwargs)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("A_f [nm]")
    ax.set_ylabel("criterion(kv) − criterion(a11)")
    return ax


def figure_fig11_study(
    study: Rows,
    residuals: Rows,
    posteriors: Rows,
    truth: Mapping[str, float],
) -> Figure:
    """The Fig. 11 study: top, the A11 p, τN and α against A_f for each polymer; middle, the
    fit quality before/after the minimum and the residuals at the smallest and largest A_f;
    bottom (when ``posteriors`` is not empty), the posterior intervals of p and τN for
    constant parameters and the a11/kv comparison."""
    plt = pyplot()
    nrow = 3 if posteriors else 2
    fig, axes = plt.subplots(nrow, 3, figsize=(13.5, 3.3 * nrow), constrained_layout=True)
    plot_study_parameter(study, axes[0, 0], name="p", truth=truth["p"])
    plot_study_parameter(study, axes[0, 1], name="tau_n", truth=truth["tau_n"])
    plot_study_parameter(study, axes[0, 2], name="alpha")
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title("A11 fits: p = (J0F_ext/π)√(2d_c)", fontsize=9)
    axes[0, 1].set_title("τN = 1/β", fontsize=9)
    axes[0, 2].set_title("α (true: 1)", fontsize=9)
    plot_study_fit_quality(study, axes[1, 0])
    axes[1, 0].set_title("residual structure: after (—) / before (···) the minimum", fontsize=9)
    afs = sorted({float(r["free_amplitude_m"]) for r in residuals})
    plot_study_residuals(residuals, axes[1, 1], free_amplitude=afs[0])
    plot_study_residuals(residuals, axes[1, 2], free_amplitude=afs[-1])
    axes[1, 1].legend(fontsize=7)
    if posteriors:
        plot_posterior_parameter(posteriors, axes[2, 0], name="p", truth=truth["p"])
        plot_posterior_parameter(posteriors, axes[2, 1], name="tau_n", truth=truth["tau_n"])
        plot_model_comparison(posteriors, axes[2, 2])
        axes[2, 0].legend(fontsize=7)
        axes[2, 2].legend(fontsize=7)
        axes[2, 0].set_title("constant parameters: A11 posterior (68/95 %)", fontsize=9)
        axes[2, 2].set_title("model comparison per curve (a11 vs kv)", fontsize=9)
    return fig  # type: ignore[no-any-return]
