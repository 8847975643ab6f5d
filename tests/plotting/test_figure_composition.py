"""The multi-panel ``figure_*`` functions lay panels out and draw no data themselves: read from
their source (``ast``), a figure function (and any private helper of its module it calls)
makes no drawing call (``ax.plot(``, ``ax.semilogy(``, ``pcolormesh``, ...) and calls at least
one ``plot_*`` panel; those of ``plotting/reproduce.py`` also make their own axes.  Titles,
limits, legends and text are layout and allowed."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PLOTTING = Path(__file__).parents[2] / "src" / "tapgrowth" / "plotting"

#: the matplotlib calls that draw data (a figure function must leave them to its panels)
DRAWING = frozenset(
    {
        "plot",
        "semilogx",
        "semilogy",
        "loglog",
        "step",
        "stairs",
        "errorbar",
        "scatter",
        "bar",
        "barh",
        "hist",
        "hist2d",
        "fill",
        "fill_between",
        "fill_betweenx",
        "pcolor",
        "pcolormesh",
        "pcolorfast",
        "contour",
        "contourf",
        "tricontour",
        "tricontourf",
        "imshow",
        "matshow",
        "axhline",
        "axvline",
        "axhspan",
        "axvspan",
        "axline",
        "stem",
        "quiver",
        "streamplot",
        "hexbin",
        "boxplot",
        "violinplot",
    }
)

#: figure functions outside reproduce.py that are not built of panels, with the reason
EXCEPTIONS = {
    # a corner plot is one grid of histogram and scatter cells of the same samples, drawn
    # together (shared medians, thinned draws), not a composition of reusable panels
    "inference.figure_corner",
}


def _calls(node: ast.AST) -> list[ast.Call]:
    return [n for n in ast.walk(node) if isinstance(n, ast.Call)]


def _callee(call: ast.Call) -> str | None:
    f = call.func
    if isinstance(f, ast.Name):
        return f.id
    if isinstance(f, ast.Attribute):
        return f.attr
    return None


#: the calls that make the axes of a figure
MAKES_AXES = frozenset({"subplots", "subplot_mosaic", "add_subplot", "add_axes"})


def violations(source: str, module: str = "m", *, makes_axes: bool = False) -> dict[str, list[str]]:
    """``figure_*`` name → what is wrong with it in ``source``: drawing calls, no panel, and
    with ``makes_axes`` no axes made (by itself or a private helper it calls)."""
    tree = ast.parse(source)
    functions = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    out: dict[str, list[str]] = {}
    for name, fn in functions.items():
        if not name.startswith("figure_"):
            continue
        bad: list[str] = []
        panels = 0
        axes = False
        todo, seen = [fn], {name}
        while todo:
            node = todo.pop()
            for call in _calls(node):
                callee = _callee(call)
                if callee is None:
                    continue
                if isinstance(call.func, ast.Attribute) and callee in DRAWING:
                    bad.append(f"{module}:{call.lineno}: {node.name} calls .{callee}(")
                if callee.startswith("plot_"):
                    panels += 1
                axes = axes or callee in MAKES_AXES
                if (
                    isinstance(call.func, ast.Name)
                    and callee.startswith("_")
                    and callee in functions
                    and callee not in seen
                ):
                    seen.add(callee)
                    todo.append(functions[callee])
        if not panels:
            bad.append(f"{module}: {name} calls no plot_* panel")
        if makes_axes and not axes:
            bad.append(f"{module}: {name} makes no axes")
        if bad:
            out[name] = bad
    return out


def test_the_check_finds_drawing_in_a_figure_and_in_its_helpers() -> None:
    src = """
def _draw(ax):
    ax.semilogy([1], [2])

def figure_direct(ax):
    plot_thing(ax)
    ax.plot([1], [2])

def figure_helper(ax):
    plot_thing(ax)
    _draw(ax)

def figure_no_panel(fig, ax):
    ax.set_title("t")

def figure_borrowed_axes(axes):
    plot_thing(axes[0])

def _layout():
    return pyplot().subplots(1, 2)

def figure_ok():
    fig, axes = _layout()
    a = plot_thing(axes[0])
    a.set_title("(a)")
    a.legend()
    mod.plot_other(axes[1])
    fig.text(0.5, 0.0, "footer")
"""
    v = violations(src)
    assert sorted(v) == ["figure_direct", "figure_helper", "figure_no_panel"]
    assert ".plot(" in v["figure_direct"][0] and ".semilogy(" in v["figure_helper"][0]
    v = violations(src, makes_axes=True)
    assert "makes no axes" in v["figure_borrowed_axes"][0] and "figure_ok" not in v


def test_reproduce_figures_are_composed_of_panels() -> None:
    source = (PLOTTING / "reproduce.py").read_text(encoding="utf-8")
    n_figures = source.count("\ndef figure_")
    assert n_figures >= 9
    v = violations(source, "reproduce.py", makes_axes=True)
    assert not v, "\n".join(line for lines in v.values() for line in lines)


@pytest.mark.parametrize(
    "path",
    sorted(p for p in PLOTTING.glob("*.py") if p.name != "reproduce.py"),
    ids=lambda p: p.name,
)
def test_other_figures_are_composed_of_panels(path: Path) -> None:
    v = violations(path.read_text(encoding="utf-8"), path.name)
    v = {k: x for k, x in v.items() if f"{path.stem}.{k}" not in EXCEPTIONS}
    assert not v, "\n".join(line for lines in v.values() for line in lines)
