"""Figures of ``tapgrowth reproduce``: one ``figure_<id>`` per multi-panel figure, each taking
plain arrays (SI) and returning the matplotlib Figure; the figure modules render it with
:func:`tapgrowth.plotting.render_png` (deterministic bytes: no software tag, no date).

A ``figure_<id>`` only lays out: it makes the axes, draws each panel with a ``plot_*`` function
of :mod:`tapgrowth.plotting.panels` (or of another plotting module), and sets the titles, limits
and legends of the composition.  It draws no data itself (a test reads the source).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, cast

from numpy.typing import NDArray

from tapgrowth.plotting import pyplot
from tapgrowth.plotting.panels import (
    VARIANT_STYLES,
    CollapseMaps,
    ModelCurve,
    RateSeries,
    plot_approach_retract_normalised,
    plot_collapse_boundaries,
    plot_collapse_map,
    plot_cosine_coefficients,
    plot_dip_depth,
    plot_fitted_curves,
    plot_fourier_series,
    plot_model_curves,
    plot_model_parameter,
    plot_periodic_force,
    plot_rates,
    plot_series_convergence,
    plot_static_force,
    variant_style,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = [
    "VARIANT_STYLES",
    "figure_adiabatic",
    "figure_collapse",
    "figure_continuation",
    "figure_fig6",
    "figure_fig7",
    "figure_fig8",
    "figure_fig9",
    "figure_fig10_11",
    "figure_fig_dynamics",
]

NM = 1e9


def _figure(
    nrows: int, ncols: int, width: float, height: float, title: str, footer: str
) -> tuple[Figure, NDArray[Any]]:
    plt = pyplot()
    fig: Figure
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(width, height), squeeze=False, layout="constrained"
    )
    fig.suptitle(title, fontsize=11)
    if footer:
        engine = fig.get_layout_engine()
        assert engine is not None  # layout="constrained"
        engine.set(rect=(0, 0.045, 1, 0.955))  # type: ignore[call-arg]
        fig.text(0.5, 0.008, footer, ha="center", va="bottom", fontsize=7.5, wrap=True)
    return fig, axes


def _legend(ax: Any, **kw: Any) -> None:
    ax.legend(fontsize=6.5, frameon=False, **kw)


def _model_curve(
    run: tuple[NDArray[Any], NDArray[Any], bool], key: str, label: str | None, **kw: Any
) -> ModelCurve:
    """A ``(x, y, collapsed)`` run of variant ``key`` as a :class:`ModelCurve`."""
    x, y, collapsed = run
    return ModelCurve(x, y, key, label, bool(collapsed), **kw)


def _fig_legend(fig: Any, axes: NDArray[Any]) -> None:
    """One legend for the figure, outside on the right, labels of all axes deduplicated."""
    handles: dict[str, Any] = {}
    for a in axes.ravel():
        for h, lab in zip(*a.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    fig.legend(
        list(handles.values()), list(handles), loc="outside right upper", fontsize=7, frameon=False
    )


# --- Fig. 6 -------------------------------------------------------------------------------


def figure_fig6(d: Mapping[str, Any], title: str, footer: str) -> Figure:
    """Fig. 6: the force of Eq. 5, the rectangular pulse, the Fourier series (centred and as
    printed), their convergence, the spectra, and the time-varying static part
    (``d``: :func:`tapgrowth.reproduce.fig6.compute`)."""
    fig, ax = _figure(2, 3, 13.5, 7.6, title, footer)
    a = plot_periodic_force(d, ax[0, 0])
    a.set_title("(a) periodic force and its static part", fontsize=9)
    _legend(a, loc="upper center", ncols=2)
    for a, key, name in (
        (ax[0, 1], "centred", "centred pulse (correct)"),
        (ax[0, 2], "printed", "Eq. 7 as printed"),
    ):
        plot_fourier_series(d, a, key=key)
        a.set_title(f"({'b' if key == 'centred' else 'c'}) Fourier series: {name}", fontsize=9)
        _legend(a, loc="upper right")
    a = plot_series_convergence(d, ax[1, 0])
    a.set_title("(d) convergence to the pulse", fontsize=9)
    _legend(a)
    a = plot_cosine_coefficients(d, ax[1, 1])
    a.set_title("(e) cosine coefficients", fontsize=9)
    _legend(a)
    a = plot_static_force(d["static_runs"], ax[1, 2])
    a.set_title("(f) the step force varying with time (Fig. 6(b))", fontsize=9)
    _legend(a)
    return fig


# --- Fig. 7 -------------------------------------------------------------------------------


def figure_fig7(
    curves: Mapping[tuple[str, float], tuple[NDArray[Any], NDArray[Any], bool]],
    amplitudes: Sequence[float],
    variants: Sequence[tuple[str, str]],
    xmax: float,
    title: str,
    footer: str,
) -> Figure:
    """Fig. 7: one :func:`~tapgrowth.plotting.panels.plot_model_curves` panel per A_f with
    every variant overlaid, and the family of curves for the map (elapsed) and the continuous
    model.  ``curves[(key, A_f)] = (piezo, amplitude, collapsed)``."""
    fig, ax = _figure(2, 4, 14.5, 7.2, title, footer)
    flat = ax.ravel()
    for i, af in enumerate(amplitudes):
        a = plot_model_curves(
            [_model_curve(curves[(key, af)], key, label) for key, label in variants],
            flat[i],
        )
        a.set_xlim(0, xmax * NM)
        a.set_ylim(0, af * NM * 1.08)
        a.set_title(f"A_f = {af * NM:g} nm", fontsize=9)
    _legend(flat[0], loc="lower right")
    a = plot_model_curves(
        [
            _model_curve(curves[(key, af)], key, None)
            for key in ("map-elapsed", "kv")
            for af in amplitudes
        ],
        flat[7],
        collapse_ms=5,
        legend_keys=[("map-elapsed", "map, elapsed"), ("kv", "continuous KV")],
    )
    a.set_xlim(0, xmax * NM)
    a.set_title("as in the paper: all A_f (× = collapse)", fontsize=9)
    _legend(a, loc="lower right")
    return fig


def figure_continuation(
    curves: Mapping[tuple[str, str], tuple[NDArray[Any], NDArray[Any], NDArray[Any]]],
    variants: Sequence[tuple[str, str]],
    free_amplitude: float,
    title: str,
    footer: str,
) -> Figure:
    """Physical against printed continuation: amplitude and height against piezo
    displacement (two :func:`~tapgrowth.plotting.panels.plot_model_curves` panels; printed
    continuation thick and pale).  ``curves[(key, continuation)] = (piezo, amplitude,
    height)``."""
    fig, ax = _figure(1, 2, 12.5, 4.6, title, footer)
    amplitude, height = [], []
    for key, label in variants:
        for cont, alpha in (("physical", 1.0), ("printed", 0.55)):
            if (key, cont) not in curves:
                continue
            x, amp, h = curves[(key, cont)]
            style: dict[str, Any] = {"alpha": alpha}
            if cont == "printed":
                style["lw"] = variant_style(key)["lw"] + 1.2
            lab = f"{label}, {cont}"
            amplitude.append(ModelCurve(x, amp, key, lab, style=style))
            height.append(ModelCurve(x, h, key, lab, style=style))
    plot_model_curves(amplitude, ax[0, 0], reference=free_amplitude)
    plot_model_curves(height, ax[0, 1], y="height")
    ax[0, 0].set_title("(a) amplitude (printed: A = A_f − z > A_f once z < 0)", fontsize=9)
    ax[0, 1].set_title("(b) height: relaxes (physical) or stays (printed)", fontsize=9)
    _legend(ax[0, 1], loc="upper right")
    return fig


# --- Fig. 8 -------------------------------------------------------------------------------


def figure_fig8(
    curves: Mapping[tuple[str, float], tuple[NDArray[Any], NDArray[Any], bool]],
    velocities: Sequence[float],
    variants: Sequence[tuple[str, str]],
    tmax: float,
    title: str,
    footer: str,
) -> Figure:
    """Fig. 8: amplitude against time for the two velocities, one
    :func:`~tapgrowth.plotting.panels.plot_model_curves` panel per variant, then all variants
    overlaid per velocity.  ``curves[(key, v_p)] = (time, amplitude, collapsed)``."""
    fig, ax = _figure(2, 4, 14.5, 7.0, title, footer)
    flat = ax.ravel()
    ls_v = {velocities[0]: "-", velocities[1]: "--"}
    for i, (key, label) in enumerate(variants):
        a = plot_model_curves(
            [
                _model_curve(
                    curves[(key, vp)], key, f"v_p = {vp * NM:g} nm/s", style={"ls": ls_v[vp]}
                )
                for vp in velocities
            ],
            flat[i],
            x="time",
        )
        a.set_title(label, fontsize=9)
        _legend(a, loc="lower right")
    for j, vp in enumerate(velocities):
        a = plot_model_curves(
            [_model_curve(curves[(key, vp)], key, label) for key, label in variants],
            flat[6 + j],
            x="time",
            mark_collapse=False,
        )
        a.set_title(f"all models, v_p = {vp * NM:g} nm/s", fontsize=9)
        _legend(a, loc="lower right")
    for a in flat:
        a.set_xlim(0, tmax * 1e3)
    return fig


# --- Fig. 9 -------------------------------------------------------------------------------


def figure_fig9(
    rates: Mapping[tuple[str, str, str], tuple[NDArray[Any], NDArray[Any], NDArray[Any]]],
    sets: Sequence[tuple[str, str]],
    definitions: Sequence[tuple[str, str]],
    variants: Sequence[tuple[str, str]],
    paper_range: tuple[float, float],
    title: str,
    footer: str,
) -> Figure:
    """Fig. 9: growth rate against A_f (:func:`~tapgrowth.plotting.panels.plot_rates`), one
    row per parameter set, one column per rate definition, variants overlaid, collapsed runs
    marked ×, the paper's range shaded.  ``rates[(set, definition, key)] = (A_f, rate,
    collapsed)``."""
    fig, ax = _figure(len(sets), len(definitions), 14.0, 8.0, title, footer)
    band = (*paper_range, "paper, Sec. V: 3000–15000 nm/s")
    for i, (skey, slabel) in enumerate(sets):
        for j, (dkey, dlabel) in enumerate(definitions):
            series = []
            for key, label in variants:
                af, r, col = rates[(skey, dkey, key)]
                series.append(RateSeries(af, r, key, label, col))
            a = plot_rates(series, ax[i, j], band=band)
            a.set_title(f"{slabel}\n{dlabel}", fontsize=8.5)
    _fig_legend(fig, ax)
    return fig


# --- Sec. III.A ---------------------------------------------------------------------------


def figure_adiabatic(
    amplitudes: NDArray[Any],
    limit_tau: NDArray[Any],
    limit_period: NDArray[Any],
    series: Sequence[tuple[str, int, NDArray[Any], NDArray[Any], NDArray[Any], str, str]],
    marks: Sequence[tuple[float, str]],
    panel_titles: Sequence[str],
    title: str,
    footer: str,
) -> Figure:
    """Sec. III.A: A_f/τ and A_f/T against the model's rates, one
    :func:`~tapgrowth.plotting.panels.plot_rates` panel per entry of ``panel_titles``.
    ``series`` rows are ``(label, panel, A_f, rate, collapsed, variant key, marker)``;
    ``marks`` horizontal lines ``(rate, label)``."""
    fig, ax = _figure(1, len(panel_titles), 13.0, 5.4, title, footer)
    references = (
        RateSeries(
            amplitudes,
            limit_tau,
            label="A/τ, τ = 2Q/ω_r (Eq. 3)",
            style={"color": "black", "lw": 1.6},
        ),
        RateSeries(
            amplitudes,
            limit_period,
            label="A/T, T = 1/ν (nonlinear)",
            style={"color": "black", "ls": "--", "lw": 1.6},
        ),
    )
    for j, a in enumerate(ax[0]):
        plot_rates(
            [
                RateSeries(af, r, key, label, col, marker)
                for label, panel, af, r, col, key, marker in series
                if panel == j
            ],
            a,
            references=references,
            marks=marks,
            marks_x=float(amplitudes[-1]),
            xlabel="A = A_f [nm]",
        )
        a.set_title(panel_titles[j], fontsize=9)
    _fig_legend(fig, ax)
    return fig


# --- collapse -----------------------------------------------------------------------------


def figure_collapse(
    af: NDArray[Any],
    j0f: NDArray[Any],
    maps: Mapping[str, NDArray[Any]],
    variants: Sequence[tuple[str, str]],
    reference: tuple[NDArray[Any], NDArray[Any]],
    points: Sequence[tuple[float, float, str]],
    title: str,
    footer: str,
) -> Figure:
    """Collapse maps over (A_f, J0·F_ext), one
    :func:`~tapgrowth.plotting.panels.plot_collapse_map` panel per variant (``maps[key]``
    boolean, shape (len(j0f), len(af))), the boundaries of all variants overlaid in the next
    (:func:`~tapgrowth.plotting.panels.plot_collapse_boundaries`), the legend in the last."""
    data = CollapseMaps(af, j0f, maps, variants, reference, points)
    n = len(variants) + 1
    ncols = 4
    nrows = (n + ncols - 1) // ncols
    fig, ax = _figure(nrows, ncols, 14.5, 3.6 * nrows + 0.6, title, footer)
    flat = ax.ravel()
    for i, (key, _) in enumerate(variants):
        plot_collapse_map(data, flat[i], key=key)
    last = plot_collapse_boundaries(data, flat[len(variants)])
    for a in flat[len(variants) + 1 :]:
        a.set_axis_off()
    spare = flat[-1] if len(flat) > len(variants) + 1 else last
    h, lab = last.get_legend_handles_labels()
    spare.legend(h, lab, loc="center", fontsize=7.5, frameon=False)
    return fig


# --- Figs. 10-11 --------------------------------------------------------------------------


def figure_fig10_11(
    fits: Sequence[tuple[float, NDArray[Any], NDArray[Any], NDArray[Any]]],
    table: Any,
    truth: Mapping[str, float],
) -> Figure:
    """Fig. 10 (the fitted curves, A − A_f against t − t0:
    :func:`~tapgrowth.plotting.panels.plot_fitted_curves`) and Fig. 11 (the fitted p, β, α
    against A_f for the A11 and kv fits, true values dotted:
    :func:`~tapgrowth.plotting.panels.plot_model_parameter`).

    ``fits``: ``(A_f, time, amplitude, amplitude_fit)`` per curve [SI]; ``table``: the
    DataFrame of ``fig10_11.csv`` (columns ``{a11,kv}_{p_m1.5,beta_per_s,alpha}`` and their
    ``_stderr``); ``truth``: the true ``p``, ``beta``, ``alpha``.
    """
    plt = pyplot()
    fig: Figure
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.9), layout="constrained")
    plot_fitted_curves(fits, axes[0])
    axes[0].set_title("Fig. 10: kv 'experiments' (dots), Eq. A11 fits", fontsize=9)
    for ax, key, label, scale in (
        (axes[1], "p", "(J0F_ext/π)√(2d_c) [1e-13 m^1.5]", 1e13),
        (axes[2], "beta", "β = 1/τN [1/ms]", 1e-3),
        (axes[3], "alpha", "α", 1.0),
    ):
        plot_model_parameter(table, ax, name=key, ylabel=label, scale=scale, truth=truth[key])
    axes[1].set_title("Fig. 11(a)", fontsize=9)
    axes[2].set_title("Fig. 11(b)", fontsize=9)
    axes[3].set_title("α (paper: constant)", fontsize=9)
    return cast("Figure", fig)


# --- time-domain simulator ------------------------------------------------------------------


def figure_fig_dynamics(
    curves: Sequence[tuple[float, Any, Any, float, float]],
    comparison: Any,
    summary: Mapping[str, NDArray[Any]],
) -> Figure:
    """The time-domain figure: (a, b)
    :func:`~tapgrowth.plotting.panels.plot_approach_retract_normalised` of each
    ``(A_f, CurveResult, Branches, zc_lo, zc_hi)``; (c) the growth comparison
    (:func:`tapgrowth.plotting.dynamics.plot_growth_comparison`); (d) the minimum amplitude
    against A_f (:func:`~tapgrowth.plotting.panels.plot_dip_depth`) from ``summary``
    (columns of ``fig_dynamics_growth_summary.csv``, SI)."""
    from tapgrowth.plotting.dynamics import plot_growth_comparison

    fig: Figure
    fig, axes = pyplot().subplots(2, 2, figsize=(11, 8), layout="constrained")
    for af, result, branches, lo, hi in curves:
        plot_approach_retract_normalised(
            result, axes[0, 0], free_amplitude=af, branches=branches, window=(lo, hi)
        )
        plot_approach_retract_normalised(result, axes[0, 1], free_amplitude=af, channel="phase_deg")
    axes[0, 0].set_title("(a) amplitude; black: harmonic balance (dotted unstable)", fontsize=9)
    axes[0, 0].legend(fontsize=7)
    axes[0, 1].set_title("(b) phase", fontsize=9)
    plot_growth_comparison(comparison, axes[1, 0])
    axes[1, 0].legend(fontsize=7)
    axes[1, 0].set_title("(c) Fig. 7 set, A_f = 10 nm: time domain vs core models", fontsize=9)
    ax = plot_dip_depth(summary, axes[1, 1])
    ax.set_title("(d) depth of the dip against A_f", fontsize=9)
    ax.legend(fontsize=7)
    return cast("Figure", fig)
