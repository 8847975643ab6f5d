"""Plots of growth results (amplitude against piezo displacement or time, as Figs. 7-8)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from tapgrowth.plotting import pyplot

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from tapgrowth.growth.result import GrowthResult

__all__ = ["plot_growth"]


def plot_growth(
    result: GrowthResult,
    ax: Axes | None = None,
    *,
    x: str = "piezo",
    label: str | None = None,
    **kwargs: Any,
) -> Axes:
    """Amplitude [nm] against piezo displacement [nm] (``x="piezo"``) or time [ms]
    (``x="time"``); marks a collapse with a cross."""
    if ax is None:
        _, ax = pyplot().subplots(figsize=(6, 4))
    if x == "time":
        xs, xlabel = result.time * 1e3, "time [ms]"
    else:
        xs, xlabel = result.piezo * 1e9, "piezo displacement [nm]"
    if label is None:
        opt = result.options.get("reading") or result.options.get("static_force", "")
        label = f"{result.model} {opt}".strip()
    (line,) = ax.plot(xs, result.amplitude * 1e9, label=label, **kwargs)
    if result.summary.collapsed:
        ax.plot(xs[-1], result.amplitude[-1] * 1e9, "x", color=line.get_color())
    ax.set_xlabel(xlabel)
    ax.set_ylabel("amplitude [nm]")
    return ax
