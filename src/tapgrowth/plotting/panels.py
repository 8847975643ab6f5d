"""Panels of the ``tapgrowth reproduce`` figures: one ``plot_<thing>(data, ax=None, **kwargs) ->
Axes`` per kind of panel, shared by every figure that draws that kind.

Each draws into ``ax`` (a new figure when None, so that a panel can be drawn on its own in a
notebook), labels its axes with their units and returns the Axes; ``kwargs`` style the data
(the matplotlib call that draws it).  Data are SI (m, s, m/s, N); axes show nm, ms, nm/s, nN.
The ``figure_<id>`` functions of :mod:`tapgrowth.plotting.reproduce` only lay these panels
out (titles, limits, legends).

The model curves of Figs. 7-8 and of the continuation figure are :class:`ModelCurve` rows
(:func:`plot_model_curves`); the rates of Fig. 9 and of the adiabatic figure are
:class:`RateSeries` rows (:func:`plot_rates`); the collapse maps are one :class:`CollapseMaps`
(:func:`plot_collapse_map`, :func:`plot_collapse_boundaries`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.errors import ParameterError
from tapgrowth.plotting import pyplot

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

__all__ = [
    "VARIANT_STYLES",
    "CollapseMaps",
    "ModelCurve",
    "RateSeries",
    "plot_approach_retract_normalised",
    "plot_collapse_boundaries",
    "plot_collapse_map",
    "plot_cosine_coefficients",
    "plot_dip_depth",
    "plot_fitted_curves",
    "plot_fourier_series",
    "plot_model_curves",
    "plot_model_parameter",
    "plot_periodic_force",
    "plot_rates",
    "plot_series_convergence",
    "plot_static_force",
    "variant_style",
]

#: Line style of each model variant (keys of tapgrowth.reproduce.VARIANTS).
VARIANT_STYLES: dict[str, dict[str, Any]] = {
    "map-literal": {"color": "tab:red", "ls": ":", "lw": 1.6},
    "map-elapsed": {"color": "tab:blue", "ls": "-", "lw": 1.4},
    "map-kelvin-voigt": {"color": "tab:green", "ls": "--", "lw": 2.0},
    "kv": {"color": "black", "ls": "-", "lw": 0.8},
    "kv-exact": {"color": "tab:purple", "ls": "-.", "lw": 1.3},
    "linear": {"color": "tab:orange", "ls": (0, (5, 1, 1, 1)), "lw": 1.2},
}

NM = 1e9


def variant_style(key: str) -> dict[str, Any]:
    """A copy of the line style of variant ``key`` (grey solid for an unknown key)."""
    return dict(VARIANT_STYLES.get(key, {"color": "gray", "ls": "-", "lw": 1.0}))


def _axes(ax: Axes | None, figsize: tuple[float, float] = (6.4, 4.2)) -> Axes:
    """``ax``, or the Axes of a new figure of ``figsize`` [inch]."""
    if ax is not None:
        return ax
    _, new = pyplot().subplots(figsize=figsize, layout="constrained")
    out: Axes = new
    return out


def _legend(ax: Axes, **kw: Any) -> None:
    ax.legend(fontsize=6.5, frameon=False, **kw)


# --- model curves: amplitude or height against piezo displacement or time ---------------------

#: x axis of :func:`plot_model_curves`: factor from SI and label
_X_AXES: dict[str, tuple[float, str]] = {
    "piezo": (NM, "piezo displacement [nm]"),
    "time": (1e3, "time [ms]"),
}
#: y axis of :func:`plot_model_curves`: factor from SI and label
_Y_AXES: dict[str, tuple[float, str]] = {
    "amplitude": (NM, "amplitude [nm]"),
    "height": (NM, "protuberance height h [nm]"),
}


@dataclass(frozen=True)
class ModelCurve:
    """One model run drawn by :func:`plot_model_curves`."""

    #: abscissa: piezo displacement [m] or time [s] (the panel's ``x``)
    x: NDArray[Any]
    #: ordinate: oscillation amplitude or protuberance height [m] (the panel's ``y``)
    y: NDArray[Any]
    #: variant key, which gives the line style (:data:`VARIANT_STYLES`)
    key: str
    #: legend label (None: not in the legend)
    label: str | None = None
    #: the run collapsed (A reached d_c/2): its last point is crossed
    collapsed: bool = False
    #: matplotlib properties overriding the variant's style (ls, lw, alpha, ...)
    style: Mapping[str, Any] = field(default_factory=dict)


def plot_model_curves(
    curves: Sequence[ModelCurve],
    ax: Axes | None = None,
    *,
    x: str = "piezo",
    y: str = "amplitude",
    mark_collapse: bool = True,
    collapse_ms: float = 6.0,
    legend_keys: Sequence[tuple[str, str]] = (),
    reference: float | None = None,
    **kwargs: Any,
) -> Axes:
    """Model curves overlaid: amplitude [nm] (``y="amplitude"``) or protuberance height h [nm]
    (``"height"``) against piezo displacement [nm] (``x="piezo"``) or time [ms] (``"time"``),
    each in its variant's style; a collapsed run's last point crossed (× of ``collapse_ms``
    points) when ``mark_collapse``.

    ``legend_keys``: ``(variant key, label)`` entries added to the legend in the variants'
    styles (for curves drawn unlabelled); ``reference``: a thin grey horizontal line at that
    ordinate [m] (the free amplitude).  ``kwargs`` override every curve's style.
    """
    for name, value, allowed in (("x", x, _X_AXES), ("y", y, _Y_AXES)):
        if value not in allowed:
            raise ParameterError(f"{name}={value!r}: choose one of {sorted(allowed)}")
    ax = _axes(ax)
    xs, xlabel = _X_AXES[x]
    ys, ylabel = _Y_AXES[y]
    for c in curves:
        (line,) = ax.plot(
            c.x * xs, c.y * ys, label=c.label, **{**variant_style(c.key), **c.style, **kwargs}
        )
        if mark_collapse and c.collapsed:
            ax.plot(c.x[-1] * xs, c.y[-1] * ys, "x", color=line.get_color(), ms=collapse_ms)
    for key, label in legend_keys:
        ax.plot([], [], label=label, **variant_style(key))
    if reference is not None:
        ax.axhline(reference * ys, color="gray", lw=0.5)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return ax


# --- growth rates against the free amplitude ---------------------------------------------------


@dataclass(frozen=True)
class RateSeries:
    """One rate against A_f drawn by :func:`plot_rates`."""

    #: free amplitudes A_f [m]
    free_amplitude: NDArray[Any]
    #: growth rate at each A_f [m/s]
    rate: NDArray[Any]
    #: variant key, which gives the colour and line style (:data:`VARIANT_STYLES`)
    key: str = ""
    #: legend label (None: not in the legend)
    label: str | None = None
    #: the run at each A_f collapsed (bool, as ``rate``): those points are crossed
    collapsed: NDArray[Any] | None = None
    #: None: a line through every point; a marker: the points that did not collapse, unjoined
    marker: str | None = None
    #: matplotlib properties overriding the variant's style (line series only)
    style: Mapping[str, Any] = field(default_factory=dict)


def plot_rates(
    series: Sequence[RateSeries],
    ax: Axes | None = None,
    *,
    band: tuple[float, float, str] | None = None,
    references: Sequence[RateSeries] = (),
    marks: Sequence[tuple[float, str]] = (),
    marks_x: float | None = None,
    xlabel: str = "A_f [nm]",
    **kwargs: Any,
) -> Axes:
    """Growth rates [nm/s, log scale] against the free amplitude A_f [nm], one series per model
    (a line, or markers with ``RateSeries.marker``; collapsed runs crossed).

    Drawn under the series: ``band`` = (low, high [m/s], label), a grey band; ``references``,
    lines such as the adiabatic limits A/τ and A/T; ``marks``, horizontal dotted lines
    ``(rate [m/s], label)`` with their label at ``marks_x`` [m] (default: the largest A_f).
    ``kwargs`` override the style of every series.
    """
    ax = _axes(ax)
    if band is not None:
        ax.axhspan(band[0] * NM, band[1] * NM, color="0.9", label=band[2])
    for ref in references:
        ax.plot(ref.free_amplitude * NM, ref.rate * NM, label=ref.label, **ref.style)
    if marks:
        xt = marks_x
        if xt is None:
            xt = max(float(np.max(s.free_amplitude)) for s in (*references, *series))
        for y, lab in marks:
            ax.axhline(y * NM, color="gray", ls=":", lw=1.0)
            ax.text(xt * NM, y * NM, lab, fontsize=7, ha="right", va="bottom", color="gray")
    ax.set_yscale("log")
    for s in series:
        st = {**variant_style(s.key), **s.style, **kwargs}
        af, r = s.free_amplitude, s.rate
        col = np.zeros(af.shape, bool) if s.collapsed is None else np.asarray(s.collapsed, bool)
        if s.marker is None:
            ax.plot(af * NM, r * NM, label=s.label, **st)
        else:
            ok = ~col
            ax.plot(
                af[ok] * NM,
                r[ok] * NM,
                marker=s.marker,
                ms=3.5,
                ls="none",
                color=st["color"],
                mfc="none" if s.marker in ("o", "s") else st["color"],
                label=s.label,
            )
        if np.any(col):
            ax.plot(af[col] * NM, r[col] * NM, "x", color=st["color"], ms=4)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("rate [nm/s]")
    return ax


# --- collapse maps -------------------------------------------------------------------------------


@dataclass(frozen=True)
class CollapseMaps:
    """Where each model collapses over (A_f, J0·F_ext), for :func:`plot_collapse_map` and
    :func:`plot_collapse_boundaries`."""

    #: free amplitudes A_f of the grid's columns [m]
    free_amplitude: NDArray[Any]
    #: J0·F_ext of the grid's rows [m]
    j0_fext: NDArray[Any]
    #: variant key → collapsed (bool, shape (len(j0_fext), len(free_amplitude)))
    maps: Mapping[str, NDArray[Any]]
    #: (variant key, label) in drawing order
    variants: Sequence[tuple[str, str]]
    #: the linear avalanche line c = P/2A_f = 1: (A_f [m], J0·F_ext [m])
    reference: tuple[NDArray[Any], NDArray[Any]]
    #: marked parameter points (A_f [m], J0·F_ext [m], label); the first one's label is shown
    points: Sequence[tuple[float, float, str]] = ()

    def label(self, key: str) -> str:
        """The label of variant ``key``."""
        return dict(self.variants)[key]


def _collapse_overlay(data: CollapseMaps, ax: Axes) -> None:
    """The avalanche line, the marked points, the grid's limits and the axis labels."""
    ax.plot(
        data.reference[0] * NM,
        data.reference[1] * NM,
        color="gray",
        ls="--",
        lw=1.0,
        label="linear avalanche c = P/2A_f = 1",
    )
    for px, py, _ in data.points:
        ax.plot(px * NM, py * NM, "k.", ms=5)
    if data.points:
        first = data.points[0]
        ax.annotate(
            first[2],
            (first[0] * NM, first[1] * NM),
            fontsize=6.5,
            xytext=(3, 3),
            textcoords="offset points",
        )
    x, y = data.free_amplitude * NM, data.j0_fext * NM
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    ax.set_xlabel("A_f [nm]")
    ax.set_ylabel("J0·F_ext [nm]")


def plot_collapse_map(
    data: CollapseMaps, ax: Axes | None = None, *, key: str, **kwargs: Any
) -> Axes:
    """Where variant ``key`` collapses (red) or recovers (pale blue) over A_f [nm] and
    J0·F_ext [nm], with the linear avalanche line and the marked points.  ``kwargs`` go to
    ``pcolormesh``."""
    from matplotlib.colors import ListedColormap

    ax = _axes(ax, (4.0, 3.4))
    style = {
        "cmap": ListedColormap(["#e8f1fb", "#f4b6b6"]),
        "vmin": 0,
        "vmax": 1,
        "shading": "nearest",
        **kwargs,
    }
    ax.pcolormesh(
        data.free_amplitude * NM, data.j0_fext * NM, data.maps[key].astype(float), **style
    )
    ax.set_title(f"{data.label(key)}\n(red: collapses)", fontsize=8.5)
    _collapse_overlay(data, ax)
    return ax


def plot_collapse_boundaries(data: CollapseMaps, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """The collapse boundary (the 0.5 contour) of every variant over A_f [nm] and J0·F_ext
    [nm], in the variants' styles; a variant that collapses everywhere or nowhere is labelled
    "(all)" or "(none)".  ``kwargs`` go to ``contour``."""
    ax = _axes(ax, (4.0, 3.4))
    x, y = data.free_amplitude * NM, data.j0_fext * NM
    for key, label in data.variants:
        m = data.maps[key].astype(float)
        st = variant_style(key)
        mean = float(m.mean())
        if 0.0 < mean < 1.0:
            ax.contour(
                x,
                y,
                m,
                levels=[0.5],
                colors=[st["color"]],
                linestyles=[st["ls"]],
                linewidths=[st["lw"] + 0.4],
                **kwargs,
            )
        tag = "" if 0.0 < mean < 1.0 else (" (all)" if mean == 1.0 else " (none)")
        ax.plot([], [], label=label + tag, **st)
    ax.set_title("boundaries (collapse above each line)", fontsize=8.5)
    _collapse_overlay(data, ax)
    return ax


# --- Fig. 6: the periodic force and its Fourier series -----------------------------------------


def plot_periodic_force(d: Mapping[str, Any], ax: Axes | None = None, **kwargs: Any) -> Axes:
    """The force on the sample [nN] against t/T: Eq. 5, the rectangular pulse of height
    F_ext(0.165 nm), its static part F_ext τres/T (Eq. 7) and the exact cycle average.

    ``d``: the data of :func:`tapgrowth.reproduce.fig6.compute` (``t``, ``period``,
    ``force_exact``, ``pulse``, ``f_contact``, ``static_rect``, ``static_exact`` [SI]).
    ``kwargs`` style the Eq. 5 line.
    """
    ax = _axes(ax)
    tT = d["t"] / d["period"]
    ax.plot(
        tT,
        d["force_exact"] * NM,
        **{"color": "black", "lw": 1.2, "label": "Eq. 5 (exact)", **kwargs},
    )
    ax.plot(
        tT,
        d["pulse"] * d["f_contact"] * NM,
        color="tab:blue",
        lw=1.0,
        label="rectangular pulse, height F_ext(0.165 nm)",
    )
    for value, color, ls, lw, name in (
        (d["static_rect"], "tab:blue", "--", 1.0, "static part F_ext τres/T"),
        (d["static_exact"], "black", ":", 1.2, "exact cycle average"),
    ):
        ax.axhline(value * NM, color=color, ls=ls, lw=lw, label=f"{name} = {value * NM:.3g} nN")
    ax.set_xlabel("t / T")
    ax.set_ylabel("force on the sample [nN]")
    ax.set_ylim(top=d["f_contact"] * NM * 1.6)
    return ax


def plot_fourier_series(
    d: Mapping[str, Any], ax: Axes | None = None, *, key: str = "centred", **kwargs: Any
) -> Axes:
    """The Fourier series of the pulse (``key="centred"``, the correct coefficients) or of
    Eq. 7 as printed (``"printed"``) for the numbers of terms ``d["n_terms_shown"]``, over the
    pulse and Eq. 5, in units of F_ext [1] against t/T.  ``kwargs`` style the series."""
    if key not in ("centred", "printed"):
        raise ParameterError(f"key={key!r}: choose one of ['centred', 'printed']")
    ax = _axes(ax)
    tT = d["t"] / d["period"]
    ax.plot(tT, d["pulse"], color="tab:blue", lw=1.0, label="pulse")
    ax.plot(tT, d["force_exact"] / d["f_contact"], color="black", lw=0.9, label="Eq. 5 / F_ext")
    for n, ls in zip(d["n_terms_shown"], ("--", "-"), strict=False):
        style = {
            "ls": ls,
            "lw": 0.9,
            "color": "tab:red" if key == "printed" else "tab:green",
            "alpha": 0.6 if ls == "--" else 1.0,
            "label": f"series, N = {n}",
            **kwargs,
        }
        ax.plot(tT, d[f"series_{key}_{n}"], **style)
    ax.set_xlabel("t / T")
    ax.set_ylabel("F / F_ext")
    ax.set_ylim(-0.6, 1.5)
    return ax


def plot_series_convergence(d: Mapping[str, Any], ax: Axes | None = None, **kwargs: Any) -> Axes:
    """The rms error of both Fourier series against the pulse, relative to the pulse's rms
    [1], against the number of harmonics N (log-log).  ``kwargs`` style both lines."""
    ax = _axes(ax)
    ax.loglog(
        d["conv_n"],
        d["conv_centred"],
        **{"color": "tab:green", "label": "centred coefficients", **kwargs},
    )
    ax.loglog(
        d["conv_n"],
        d["conv_printed"],
        **{"color": "tab:red", "label": "Eq. 7 as printed", **kwargs},
    )
    ax.set_xlabel("number of harmonics N")
    ax.set_ylabel("rms(series − pulse) / rms(pulse)")
    return ax


def plot_cosine_coefficients(d: Mapping[str, Any], ax: Axes | None = None, **kwargs: Any) -> Axes:
    """The cosine coefficients [units of F_ext] against the harmonic n: the centred pulse,
    Eq. 7 as printed and Eq. 5 itself (FFT).  ``kwargs`` style the three lines."""
    ax = _axes(ax)
    n = d["coef_n"]
    for values, fmt, color, label in (
        (d["coef_centred"], "o-", "tab:green", "pulse, centred"),
        (d["coef_printed"], "s-", "tab:red", "Eq. 7 as printed"),
        (d["coef_exact"], "^-", "black", "Eq. 5 (FFT) / F_ext"),
    ):
        ax.plot(n, values, fmt, **{"ms": 3, "color": color, "label": label, **kwargs})
    ax.axhline(0, color="gray", lw=0.5)
    ax.set_xlabel("harmonic n")
    ax.set_ylabel("cosine coefficient / F_ext")
    return ax


def plot_static_force(
    runs: Mapping[str, tuple[NDArray[Any], NDArray[Any], str]],
    ax: Axes | None = None,
    **kwargs: Any,
) -> Axes:
    """The static force F_ext τres^k/T of each cycle k [nN] against time [ms] (Fig. 6(b)), one
    step line per variant (``runs[key] = (time [s], force [N], label)``).  ``kwargs`` override
    the variants' styles."""
    ax = _axes(ax)
    for key, (t, f, label) in runs.items():
        ax.step(t * 1e3, f * NM, where="post", label=label, **{**variant_style(key), **kwargs})
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("static force F_ext τres^k/T [nN]")
    return ax


# --- Figs. 10-11: fits of synthetic curves -------------------------------------------------------

#: the column of ``fig10_11.csv`` holding each parameter's value (its stderr: ``_stderr``)
_FIT_COLUMNS = {"p": "p_m1.5", "beta": "beta_per_s", "alpha": "alpha"}
#: the fit models of ``fig10_11.csv``: (column prefix, format, label)
_FIT_MODELS = (("a11", "o-", "Eq. A11 fit"), ("kv", "s--", "kv fit (d_c fixed)"))


def plot_fitted_curves(
    fits: Sequence[tuple[float, NDArray[Any], NDArray[Any], NDArray[Any]]],
    ax: Axes | None = None,
    **kwargs: Any,
) -> Axes:
    """Fig. 10: the curves (dots, one colour each) and their fits (black lines), A − A_f [nm]
    against t − t0 [ms]; ``fits`` rows are ``(A_f, t − t0 [s], amplitude [m], fitted
    amplitude [m])``.  ``kwargs`` style the fitted lines."""
    ax = _axes(ax)
    for k, (af, t, a, a_fit) in enumerate(fits):
        ax.plot(t * 1e3, a * NM - af * NM, ".", ms=1.5, color=f"C{k}")
        ax.plot(t * 1e3, a_fit * NM - af * NM, "-", **{"lw": 1, "color": "k", **kwargs})
    ax.set_xlabel("t − t0 [ms]")
    ax.set_ylabel("A − A_f [nm]")
    return ax


def plot_model_parameter(
    table: Any,
    ax: Axes | None = None,
    *,
    name: str,
    ylabel: str,
    scale: float = 1.0,
    truth: float | None = None,
    **kwargs: Any,
) -> Axes:
    """One parameter of Fig. 11 (``name``: ``p`` [m^1.5], ``beta`` [1/s] or ``alpha`` [1])
    fitted by Eq. A11 and by the kv model, against A_f [nm], error bars = stderr, multiplied
    by ``scale`` for display (``ylabel`` names the displayed unit); ``truth``: the true value
    [SI], dotted.

    ``table``: the DataFrame of ``fig10_11.csv`` (``free_amplitude_m``,
    ``{a11,kv}_{p_m1.5,beta_per_s,alpha}`` and ``{a11,kv}_{name}_stderr``).  ``kwargs`` go to
    ``errorbar``.
    """
    if name not in _FIT_COLUMNS:
        raise ParameterError(f"name={name!r}: choose one of {sorted(_FIT_COLUMNS)}")
    ax = _axes(ax, (3.6, 3.4))
    a_nm = table["free_amplitude_m"] * NM
    col = _FIT_COLUMNS[name]
    for model, fmt, label in _FIT_MODELS:
        ax.errorbar(
            a_nm,
            table[f"{model}_{col}"] * scale,
            yerr=table[f"{model}_{name}_stderr"] * scale,
            **{"fmt": fmt, "ms": 4, "capsize": 2, "lw": 0.8, "label": label, **kwargs},
        )
    if truth is not None:
        ax.axhline(truth * scale, color="0.5", ls=":", lw=1, label="true (constant)")
    ax.set_xlabel("A_f [nm]")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    return ax


# --- time-domain simulator -----------------------------------------------------------------------


def plot_approach_retract_normalised(
    result: Any,
    ax: Axes | None = None,
    *,
    free_amplitude: float,
    branches: Any = None,
    window: tuple[float, float] | None = None,
    channel: str = "amplitude",
    **kwargs: Any,
) -> Axes:
    """An approach-retract curve (:class:`~tapgrowth.dynamics.result.CurveResult`) against
    zc − A_f [nm]: A/A_f (``channel="amplitude"``) or the phase [deg] (``"phase_deg"``),
    approach solid with squares, retract dashed with circles; with ``branches`` (harmonic
    balance) the branches within ``window`` = (lo, hi) of zc [m] in black, dotted unstable."""
    if ax is None:
        _, ax = pyplot().subplots(figsize=(6, 4), layout="constrained")
    assert ax is not None
    af = free_amplitude
    tag = f"{af * NM:.0f}nm"
    for direction, st in (("approach", "-"), ("retract", "--")):
        m = result.direction == direction
        x = (result.zc[m] - af) * NM
        if channel == "phase_deg":
            ax.plot(x, result.phase_deg[m], ls=st, lw=1, label=f"A_f = {tag} {direction}", **kwargs)
        else:
            ax.plot(
                x,
                result.amplitude[m] / af,
                ls=st,
                marker="s" if st == "-" else "o",
                ms=2.5,
                mfc="none",
                label=f"A_f = {tag} {direction}",
                **kwargs,
            )
    if branches is not None and channel == "amplitude":
        lo, hi = window if window is not None else (-np.inf, np.inf)
        for zc_b, a_b, stable in branches.segments():
            keep = (zc_b >= lo) & (zc_b <= hi)
            if keep.sum() > 1:
                ax.plot(
                    (zc_b[keep] - af) * NM,
                    a_b[keep] / af,
                    color="k",
                    lw=0.8,
                    ls="-" if stable else ":",
                )
    ax.set_xlabel("zc − A_f [nm]")
    ax.set_ylabel("phase lag [deg]" if channel == "phase_deg" else "A / A_f")
    return ax


def plot_dip_depth(
    summary: Mapping[str, NDArray[Any]], ax: Axes | None = None, **kwargs: Any
) -> Axes:
    """The minimum amplitude [nm] against the free amplitude A_f [nm]: the time-domain
    simulation against the core kv (rectangular force) and map (elapsed) models.

    ``summary``: the columns of ``fig_dynamics_growth_summary.csv`` (``free_amplitude_m``,
    ``sim_min_amplitude_m``, ``kv_rectangular_min_amplitude_m``,
    ``map_elapsed_min_amplitude_m`` [m]).  ``kwargs`` style the three lines.
    """
    ax = _axes(ax)
    afs = summary["free_amplitude_m"] * NM
    for column, fmt, label in (
        ("sim_min_amplitude_m", "ko-", "time domain"),
        ("kv_rectangular_min_amplitude_m", "s--", "core kv rectangular"),
        ("map_elapsed_min_amplitude_m", "^:", "core map elapsed"),
    ):
        ax.plot(afs, summary[column] * NM, fmt, label=label, **kwargs)
    ax.set_xlabel("free amplitude A_f [nm]")
    ax.set_ylabel("minimum amplitude [nm]")
    return ax
