"""Every ``plot_*`` function of :mod:`tapgrowth.plotting` (found by name in the modules'
``__all__``) draws on its own (``ax=None``: a new figure) and into a given Axes (which it
returns, creating no figure), and draws something."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from plot_samples import SAMPLES

from tapgrowth.plotting import pyplot

PLOTTING = Path(__file__).parents[2] / "src" / "tapgrowth" / "plotting"


def plot_functions() -> dict[str, Callable[..., Any]]:
    """``plot_*`` name → function, every plotting module's own (not re-exports)."""
    found: dict[str, Callable[..., Any]] = {}
    for path in sorted(PLOTTING.glob("*.py")):
        name = "tapgrowth.plotting" + ("" if path.stem == "__init__" else f".{path.stem}")
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", []):
            fn = getattr(mod, attr)
            if attr.startswith("plot_") and getattr(fn, "__module__", None) == name:
                found[attr] = fn
    return found


FUNCTIONS = plot_functions()


@pytest.fixture(autouse=True)
def _close_figures() -> Iterator[None]:
    yield
    pyplot().close("all")


def _drawn(ax: Any) -> int:
    return len(ax.lines) + len(ax.collections) + len(ax.images)


def test_every_plot_function_has_a_sample() -> None:
    """A new plot function is tested by the tests below once it has a sample input."""
    assert len(FUNCTIONS) >= 20
    missing = sorted(set(FUNCTIONS) - set(SAMPLES))
    assert not missing, f"add a sample to tests/plotting/plot_samples.py for {missing}"
    stale = sorted(set(SAMPLES) - set(FUNCTIONS))
    assert not stale, f"samples of functions that do not exist: {stale}"


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_plot_function_on_its_own(name: str) -> None:
    """``ax=None``: one new figure, whose Axes is returned with something drawn in it and its
    axes labelled."""
    from matplotlib.axes import Axes

    plt = pyplot()
    args, kwargs = SAMPLES[name]()
    before = set(plt.get_fignums())
    ax = FUNCTIONS[name](*args, **kwargs)
    assert isinstance(ax, Axes)
    new = set(plt.get_fignums()) - before
    fig: Any = ax.figure
    assert len(new) == 1 and fig.number in new
    assert _drawn(ax) > 0
    assert ax.get_xlabel() and ax.get_ylabel()


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_plot_function_into_a_given_axes(name: str) -> None:
    """A given Axes is the one drawn into and returned; no figure is created."""
    plt = pyplot()
    _fig, given = plt.subplots(1, 2)
    args, kwargs = SAMPLES[name]()
    before = set(plt.get_fignums())
    ax = FUNCTIONS[name](*args, ax=given[1], **kwargs)
    assert ax is given[1]
    assert set(plt.get_fignums()) == before
    assert _drawn(given[1]) > 0 and _drawn(given[0]) == 0
