"""What the reproduce panels draw: the data in display units (nm, ms, nm/s), the variant
styles, collapsed runs crossed, the maps' cells, and bad choices refused."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from tapgrowth.errors import ParameterError
from tapgrowth.plotting import pyplot
from tapgrowth.plotting.panels import (
    VARIANT_STYLES,
    CollapseMaps,
    ModelCurve,
    RateSeries,
    plot_collapse_boundaries,
    plot_collapse_map,
    plot_model_curves,
    plot_model_parameter,
    plot_rates,
)


@pytest.fixture(autouse=True)
def _close_figures() -> Iterator[None]:
    yield
    pyplot().close("all")


def _x(artist: Any) -> np.ndarray:
    return np.asarray(artist.get_xdata(), dtype=np.float64)


def _y(artist: Any) -> np.ndarray:
    return np.asarray(artist.get_ydata(), dtype=np.float64)


def _crosses(ax: Any) -> list[Any]:
    return [ln for ln in ax.lines if ln.get_marker() == "x"]


@given(
    y=arrays(np.float64, st.integers(2, 30), elements=st.floats(1e-10, 5e-8)),
    collapsed=st.booleans(),
)
def test_model_curves_in_nm_and_ms_with_the_collapse_crossed(
    y: np.ndarray, collapsed: bool
) -> None:
    x = np.linspace(0.0, 3e-3, y.size)  # time [s]
    ax = plot_model_curves([ModelCurve(x, y, "kv", "run", collapsed)], x="time")
    line = ax.lines[0]
    np.testing.assert_allclose(_x(line), x * 1e3)
    np.testing.assert_allclose(_y(line), y * 1e9)
    assert line.get_label() == "run" and line.get_color() == VARIANT_STYLES["kv"]["color"]
    marks = _crosses(ax)
    assert len(marks) == int(collapsed)
    if collapsed:
        assert _x(marks[0]) == pytest.approx(x[-1] * 1e3)
        assert _y(marks[0]) == pytest.approx(y[-1] * 1e9)
        assert marks[0].get_color() == line.get_color()
    assert ax.get_xlabel() == "time [ms]" and ax.get_ylabel() == "amplitude [nm]"
    pyplot().close("all")


def test_model_curves_style_overrides_legend_entries_and_reference() -> None:
    x = np.linspace(0.0, 10e-9, 5)
    c = ModelCurve(x, x, "map-elapsed", "printed", True, style={"lw": 3.0, "alpha": 0.5})
    ax = plot_model_curves(
        [c], y="height", mark_collapse=False, legend_keys=[("kv", "KV")], reference=8e-9
    )
    drawn, proxy, ref = ax.lines
    assert drawn.get_linewidth() == 3.0 and drawn.get_alpha() == 0.5
    assert drawn.get_linestyle() == "-" and drawn.get_color() == "tab:blue"
    assert proxy.get_label() == "KV" and _x(proxy).size == 0
    assert list(_y(ref)) == [pytest.approx(8.0)] * 2
    assert not _crosses(ax)
    assert ax.get_ylabel() == "protuberance height h [nm]"
    with pytest.raises(ParameterError, match="x='piezo_nm'"):
        plot_model_curves([c], x="piezo_nm")


def test_rates_lines_markers_and_collapsed_points() -> None:
    af = np.array([5e-9, 10e-9, 20e-9, 40e-9])
    rate = np.array([4e-5, 2e-5, 1e-5, 5e-6])
    col = np.array([True, True, False, False])
    ax = plot_rates(
        [
            RateSeries(af, rate, "kv", "line", col),
            RateSeries(af, rate / 2, "map-elapsed", "points", col, marker="o"),
        ],
        band=(3e-6, 15e-6, "paper"),
        marks=[(1e-5, "10^4 nm/s")],
    )
    assert ax.get_yscale() == "log" and ax.get_xlabel() == "A_f [nm]"
    by_label = {ln.get_label(): ln for ln in ax.lines}
    # a line series joins every point, a marker series only the runs that did not collapse
    np.testing.assert_allclose(_y(by_label["line"]), rate * 1e9)
    np.testing.assert_allclose(_x(by_label["points"]), af[~col] * 1e9)
    assert by_label["points"].get_linestyle() == "None"
    assert by_label["points"].get_markerfacecolor() == "none"
    crosses = _crosses(ax)
    assert len(crosses) == 2
    for c in crosses:
        np.testing.assert_allclose(_x(c), af[col] * 1e9)
    (band,) = ax.patches
    assert band.get_label() == "paper"
    (text,) = ax.texts
    assert text.get_position() == pytest.approx((40.0, 1e4))  # at the largest A_f


def _maps() -> CollapseMaps:
    af = np.array([5e-9, 10e-9, 20e-9])
    j0f = np.array([1e-9, 10e-9])
    some = np.array([[False, False, False], [True, True, False]])
    return CollapseMaps(
        af,
        j0f,
        {"kv": some, "map-literal": np.ones((2, 3), bool), "linear": np.zeros((2, 3), bool)},
        [("kv", "KV"), ("map-literal", "literal"), ("linear", "linear")],
        (af, 2 * af),
        [(10e-9, 15e-9, "Fig. 7")],
    )


def test_collapse_map_cells_and_boundaries() -> None:
    from matplotlib.collections import QuadMesh

    data = _maps()
    ax = plot_collapse_map(data, key="kv")
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    np.testing.assert_array_equal(np.asarray(mesh.get_array()).reshape(2, 3), data.maps["kv"])
    assert ax.get_xlim() == pytest.approx((5.0, 20.0)) and ax.get_ylim() == pytest.approx((1, 10))
    assert ax.get_title().startswith("KV")
    ax = plot_collapse_boundaries(data)
    labels = [ln.get_label() for ln in ax.lines]
    assert labels[:3] == ["KV", "literal (all)", "linear (none)"]
    # one contour set: only the variant that collapses somewhere but not everywhere
    assert sum(1 for c in ax.collections if type(c).__name__.endswith("ContourSet")) == 1


def test_model_parameter_scaled_with_errors_and_truth() -> None:
    import pandas as pd

    table = pd.DataFrame(
        {
            "free_amplitude_m": [30e-9, 40e-9],
            "a11_beta_per_s": [7.0e3, 7.2e3],
            "a11_beta_stderr": [50.0, 60.0],
            "kv_beta_per_s": [6.9e3, 7.1e3],
            "kv_beta_stderr": [40.0, 40.0],
        }
    )
    ax = plot_model_parameter(table, name="beta", ylabel="β [1/ms]", scale=1e-3, truth=7e3)
    a11: Any = ax.containers[0]
    np.testing.assert_allclose(_x(a11.lines[0]), [30.0, 40.0])
    np.testing.assert_allclose(_y(a11.lines[0]), [7.0, 7.2])
    segments = a11.lines[2][0].get_segments()
    np.testing.assert_allclose([s[1, 1] - s[0, 1] for s in segments], [0.1, 0.12])  # ±stderr
    assert _y(ax.lines[-1])[0] == pytest.approx(7.0)
    with pytest.raises(ParameterError, match="name='tau'"):
        plot_model_parameter(table, name="tau", ylabel="τ")
