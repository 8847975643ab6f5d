"""Plots of experimental curves, growth-rate windows, fits and batch maps.

Every ``plot_*`` function takes the analysis object and an optional Axes and returns the Axes
it drew on (the convention of :mod:`tapgrowth.plotting`); ``figure_*`` functions compose them
into a multi-panel Figure.  Nothing is written here: render with
:func:`tapgrowth.plotting.render_png` or :func:`tapgrowth.plotting.save_figure`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from tapgrowth.plotting import pyplot

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from tapgrowth.analysis.fitting import FitResult
    from tapgrowth.analysis.rates import GrowthRate
    from tapgrowth.io.curves import Curve

__all__ = [
    "figure_fit",
    "figure_fit_parameters",
    "figure_measured_curve",
    "plot_batch_map",
    "plot_dwells",
    "plot_fit",
    "plot_fit_parameter",
    "plot_fit_residuals",
    "plot_measured_curve",
]

NM = 1e9


def _axes(ax: Axes | None, figsize: tuple[float, float] = (6.4, 4.2)) -> Axes:
    if ax is not None:
        return ax
    _, new = pyplot().subplots(figsize=figsize, layout="constrained")
    return new  # type: ignore[no-any-return]


def plot_measured_curve(
    curve: Curve, ax: Axes | None = None, *, rate: GrowthRate | None = None, **kwargs: Any
) -> Axes:
    """Amplitude [nm, or V uncalibrated] against piezo displacement [nm] for every sweep
    (approach, retract); the growth-rate window of ``rate`` (Fig. 4) drawn over the retract
    if given.  Dwells (pause, modulation: the piezo held) are not drawn here: their x axis is
    time (:func:`plot_dwells`, :func:`figure_measured_curve`)."""
    ax = _axes(ax)
    unit = curve.amplitude_unit
    ys = NM if unit == "m" else 1.0
    style = {"marker": ".", "ls": "none", "ms": 2.5, **kwargs}
    for s in curve.sweeps:
        ax.plot(s.piezo * NM, s.amplitude * ys, label=s.kind, **style)
    if rate is not None and rate.ok:
        seg = curve.retract
        x = seg.travel()
        sel = (x >= rate.window_start) & (x <= rate.window_end)
        ax.plot(
            seg.piezo[sel] * NM,
            seg.amplitude[sel] * ys,
            "k-",
            lw=2,
            label=f"rate window ({rate.n_window} pts)",
        )
    ax.set_xlabel("piezo displacement [nm]")
    ax.set_ylabel(f"amplitude [{'nm' if unit == 'm' else unit}]")
    ax.set_title(f"{Path(curve.metadata.source).name} curve {curve.label}", fontsize=9)
    ax.legend(fontsize=8)
    return ax


def plot_dwells(curve: Curve, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """Amplitude [nm, or V uncalibrated] against time [s] from the start of each dwell
    (pause, modulation) of ``curve``: the x axis of a segment in which the piezo is held."""
    ax = _axes(ax)
    unit = curve.amplitude_unit
    ys = NM if unit == "m" else 1.0
    style = {"marker": ".", "ls": "none", "ms": 2.5, **kwargs}
    for s in curve.segments:
        if s.is_sweep or s.time is None:
            continue
        what = s.metadata.get("jpk.type") or s.kind
        number = s.metadata.get("jpk.segment")
        label = f"{s.kind} ({what})" + (f", segment {number}" if number else "")
        ax.plot(s.time - s.time[0], s.amplitude * ys, label=label, **style)
    ax.set_xlabel("time since the start of the dwell [s]")
    ax.set_ylabel(f"amplitude [{'nm' if unit == 'm' else unit}]")
    ax.legend(fontsize=8)
    return ax


def figure_measured_curve(curve: Curve, *, rate: GrowthRate | None = None) -> Figure:
    """:func:`plot_measured_curve` (the sweeps against the piezo), and beside it
    :func:`plot_dwells` (the pauses and modulations against time) when the curve has any."""
    has_dwell = any(not s.is_sweep for s in curve.segments)
    if not has_dwell:
        return plot_measured_curve(curve, rate=rate).figure  # type: ignore[return-value]
    fig, (ax, axd) = pyplot().subplots(1, 2, figsize=(10.4, 4.2), layout="constrained")
    plot_measured_curve(curve, ax, rate=rate)
    plot_dwells(curve, axd)
    return fig  # type: ignore[no-any-return]


def plot_fit(fit: FitResult, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """Data (dots) and the fitted model (line): amplitude A = A_f − z [nm] against t − t0 [ms];
    the parameters and the reduced χ² in the title.  ``kwargs`` style the model line."""
    ax = _axes(ax)
    t_ms = fit.time * 1e3
    ax.plot(t_ms, fit.amplitude * NM, ".", ms=3, color="0.4", label="data")
    style = {"color": "C3", "lw": 1.5, "label": f"{fit.model} fit", **kwargs}
    ax.plot(t_ms, fit.amplitude_fit * NM, "-", **style)
    ax.set_ylabel("amplitude A = A_f − z [nm]")
    ax.set_xlabel("t − t0 [ms]")
    txt = ", ".join(
        f"{k} = {v['value']:.4g}" + (f" ± {v['stderr']:.2g}" if v["stderr"] else "")
        for k, v in fit.parameters.items()
    )
    ax.set_title(
        f"{fit.model}: {txt}\nreduced χ² = {fit.reduced_chi2:.3g}, "
        f"A_f = {fit.free_amplitude * NM:.4g} nm",
        fontsize=8,
    )
    ax.legend(fontsize=8)
    return ax


def plot_fit_residuals(fit: FitResult, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """Residuals z − z_fit [nm] against t − t0 [ms]."""
    ax = _axes(ax, (6.4, 1.8))
    ax.axhline(0.0, color="0.6", lw=0.8)
    style = {"marker": ".", "ls": "none", "ms": 2.5, "color": "C0", **kwargs}
    ax.plot(fit.time * 1e3, fit.residuals * NM, **style)
    ax.set_xlabel("t − t0 [ms]")
    ax.set_ylabel("residual [nm]")
    return ax


def figure_fit(fit: FitResult) -> Figure:
    """:func:`plot_fit` over :func:`plot_fit_residuals` (shared time axis)."""
    fig, (ax, axr) = pyplot().subplots(
        2,
        1,
        sharex=True,
        figsize=(6.4, 5.2),
        gridspec_kw={"height_ratios": [3, 1]},
        layout="constrained",
    )
    plot_fit(fit, ax)
    ax.set_xlabel("")
    plot_fit_residuals(fit, axr)
    return fig  # type: ignore[no-any-return]


def plot_fit_parameter(
    table: Any,
    ax: Axes | None = None,
    *,
    name: str,
    x: str = "free_amplitude",
    label: str | None = None,
    groups: str | None = None,
    truth: float | None = None,
    **kwargs: Any,
) -> Axes:
    """One fitted parameter ``name`` against A_f [nm] (a panel of Fig. 11); error bars = its
    stderr.

    ``table``: a DataFrame of fit rows (:func:`~tapgrowth.analysis.fitting.fit_batch`; failed
    rows are skipped).  ``groups``: a column whose values are plotted as separate series.
    ``truth``: a horizontal line at the true value.
    """
    ax = _axes(ax, (3.6, 3.4))
    ok = table[table["status"] == "ok"] if "status" in table else table
    series = [(None, ok)] if groups is None else list(ok.groupby(groups, sort=False))
    for k, (g, sub) in enumerate(series):
        err = sub.get(f"{name}_stderr")
        yerr = None if err is None else np.asarray(err, dtype=float)
        style = {
            "fmt": "os^v"[k % 4] + "-",
            "ms": 4,
            "capsize": 2,
            "lw": 0.8,
            "label": str(g) if g is not None else None,
            **kwargs,
        }
        ax.errorbar(
            np.asarray(sub[x], dtype=float) * NM,
            np.asarray(sub[name], dtype=float),
            yerr=yerr,
            **style,
        )
    if truth is not None:
        ax.axhline(truth, color="0.5", ls="--", lw=0.8, label="true value")
    ax.set_xlabel("A_f [nm]")
    ax.set_ylabel(label or name)
    if groups is not None or truth is not None:
        ax.legend(fontsize=7)
    return ax


def figure_fit_parameters(
    table: Any,
    params: Sequence[str] = ("p", "beta", "alpha"),
    *,
    x: str = "free_amplitude",
    labels: dict[str, str] | None = None,
    groups: str | None = None,
    truth: dict[str, float] | None = None,
) -> Figure:
    """Fig. 11: one :func:`plot_fit_parameter` panel per parameter, side by side."""
    fig, axes = pyplot().subplots(
        1, len(params), figsize=(3.6 * len(params), 3.4), squeeze=False, layout="constrained"
    )
    for ax, name in zip(axes[0], params, strict=True):
        plot_fit_parameter(
            table,
            ax,
            name=name,
            x=x,
            label=(labels or {}).get(name),
            groups=groups,
            truth=(truth or {}).get(name),
        )
    return fig  # type: ignore[no-any-return]


def plot_batch_map(
    ds: Any, ax: Axes | None = None, *, quantity: str, title: str | None = None, **kwargs: Any
) -> Axes:
    """A 2-D image of ``quantity`` of a batch map Dataset over (y, x), failed pixels blank,
    with a colour bar.

    ``ds``: :func:`tapgrowth.analysis.batch.map_dataset` (fitted parameters or rates per
    pixel).  Axes are the pixel positions [nm] when the Dataset has them, else the indices.
    ``kwargs`` go to ``imshow``.
    """
    ax = _axes(ax, (5.2, 4.2))
    da = ds[quantity]
    values = np.asarray(da.values, dtype=float)
    extent = None
    xlabel, ylabel = "x [pixel]", "y [pixel]"
    if "x" in ds.coords and "y" in ds.coords and ds.sizes["x"] > 1 and ds.sizes["y"] > 1:
        x = np.asarray(ds["x"].values, dtype=float) * NM
        y = np.asarray(ds["y"].values, dtype=float) * NM
        dx, dy = (x[1] - x[0]) / 2, (y[1] - y[0]) / 2
        extent = (x[0] - dx, x[-1] + dx, y[-1] + dy, y[0] - dy)
        xlabel, ylabel = "x [nm]", "y [nm]"
    style = {"origin": "upper", "interpolation": "nearest", **kwargs}
    im = ax.imshow(np.ma.masked_invalid(values), extent=extent, **style)
    unit = str(da.attrs.get("units", ""))
    ax.figure.colorbar(
        im, ax=ax, label=f"{quantity} [{unit}]" if unit and unit != "1" else quantity
    )
    n_bad = int(np.count_nonzero(~np.isfinite(values)))
    ax.set_title(
        title
        or f"{quantity}" + (f" ({n_bad} pixel{'s' if n_bad != 1 else ''} blank)" if n_bad else ""),
        fontsize=9,
    )
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return ax
