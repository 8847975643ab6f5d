"""Pause and modulation segments (dwells): kept in the curve against time, ignored by the
growth rates and fits, listed by ``inspect``, drawn against time, coded in the netCDF map.

The JPK files are written by ``make_jpk.py`` from the real ``fmt-jpk-cc_pr14`` force file
(extend, a 3 s ``constant-force-pause`` of 3000 points, retract); in the synthetic pause the
amplitude falls as ``A0 − pause_rate·t``, so the time axis JPK defines
(``t_i = i·duration/num-points``) can be checked against the designed values.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner
from make_jpk import AC, AcDesign, write_ac_force_file

from tapgrowth.analysis.rates import growth_rate, rate_row, segment_growth_rate
from tapgrowth.cli import main
from tapgrowth.errors import DataError
from tapgrowth.io import load
from tapgrowth.io.curves import DWELL_KINDS, SEGMENT_KINDS, Curve, CurveMetadata, Segment
from tapgrowth.io.jpk import open_jpk

DESIGN = AcDesign(pause_rate=0.1)  # V/s: 1.5 V → 1.2 V over the 3 s pause
PAUSE_POINTS, PAUSE_DURATION = 3000, 3.0  # segments/1/segment-header.properties of PR14


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    d = tmp_path_factory.mktemp("dwell")
    with_pause, without = d / "pause.jpk-force", d / "nopause.jpk-force"
    return {
        "pause": with_pause,
        "nopause": without,
        "written": write_ac_force_file(with_pause, design=DESIGN),
        "written_nopause": write_ac_force_file(without, design=DESIGN, drop_pause=True),
        "dir": d,
    }


def _restyle(style: str, type_: str, which: tuple[str, ...] = ("pause",)) -> Any:
    """A member hook that rewrites the segments of the styles ``which`` to ``style``."""

    def hook(name: str, data: bytes) -> bytes:
        if not name.endswith("segment-header.properties"):
            return data
        text = data.decode("latin-1")
        for old in which:
            for key in (
                "force-segment-header.settings.style",
                "force-segment-header.settings.segment-settings.style",
            ):
                text = text.replace(f"{key}={old}\n", f"{key}={style}\n")
            if f"settings.style={style}\n" in text:
                lines = [
                    f"force-segment-header.settings.segment-settings.type={type_}"
                    if ln.startswith("force-segment-header.settings.segment-settings.type=")
                    else ln
                    for ln in text.split("\n")
                ]
                text = "\n".join(lines)
        return text.encode("latin-1")

    return hook


def test_pause_is_kept_with_its_time_axis(files: dict[str, Any]) -> None:
    c = load(files["pause"])[0]
    c.validate()
    assert [s.kind for s in c.segments] == ["approach", "pause", "retract"]
    pause = c.segments[1]
    assert pause.metadata == {
        "jpk.segment": "1",
        "jpk.style": "pause",
        "jpk.type": "constant-force-pause",
    }
    assert not pause.is_sweep and pause.n_points == PAUSE_POINTS
    # JPK's raster time: i·duration/num-points from the start of the segment
    assert pause.time is not None
    np.testing.assert_array_equal(
        pause.time, np.arange(PAUSE_POINTS) * (PAUSE_DURATION / PAUSE_POINTS)
    )
    # the designed amplitude against that time, to the encoder's half count
    want = (DESIGN.a0 - DESIGN.pause_rate * pause.time) * DESIGN.sensitivity
    np.testing.assert_allclose(
        pause.amplitude, want, rtol=0, atol=DESIGN.amp_multiplier * DESIGN.sensitivity
    )
    np.testing.assert_allclose(pause.time, files["written"][1]["time"], rtol=0, atol=0)
    # every channel kept; the piezo as recorded: the constant-force feedback moves it by
    # 0.6 µm, not on a straight line (which the sweeps get where not monotonic), starting
    # where the extend ended
    assert set(pause.channels()) == {"piezo", "amplitude", "time", "phase", "deflection"}
    with open_jpk(files["pause"]) as f:
        seg = f.segments()[1]
        height, unit, _ = f.channel(0, seg, "height")
    assert unit == "m"
    np.testing.assert_array_equal(pause.piezo, height)
    i = np.arange(height.size)
    line = np.polyval(np.polyfit(i, height, 1), i)
    assert np.max(np.abs(height - line)) > 10e-9
    assert abs(pause.piezo[0] - c.segment("approach").piezo[-1]) < 50e-9


def test_rates_and_fit_ignore_the_pause(files: dict[str, Any]) -> None:
    from tapgrowth.analysis.fitting import fit_curve

    with_pause = load(files["pause"])[0]
    without = load(files["nopause"])[0]
    assert [s.kind for s in without.segments] == ["approach", "retract"]
    np.testing.assert_array_equal(with_pause.retract.amplitude, without.retract.amplitude)
    r1, r2 = growth_rate(with_pause).to_dict(), growth_rate(without).to_dict()
    assert r1.keys() == r2.keys()
    for k in r1:
        same = r1[k] == r2[k] or (
            isinstance(r1[k], float) and math.isnan(r1[k]) and math.isnan(r2[k])
        )
        assert same, k
    assert r1["status"] == "ok"
    assert r1["slope"] == pytest.approx(-AC.slope * AC.sensitivity, rel=1e-3)
    f1 = fit_curve(with_pause, "a11", free_amplitude=AC.a0 * AC.sensitivity)
    f2 = fit_curve(without, "a11", free_amplitude=AC.a0 * AC.sensitivity)
    assert f1.parameters == f2.parameters


def test_a_dwell_is_not_a_growth_curve() -> None:
    t = np.linspace(0.0, 1.0, 20)
    md = CurveMetadata(source="only-pauses")
    pause = Segment("pause", np.full(20, 1e-6), np.linspace(2e-8, 1e-8, 20), time=t)
    c = Curve(0, (pause, pause), md)
    c.validate()
    with pytest.raises(DataError, match=r"holds only pause, pause segments.*no approach or"):
        growth_rate(c)
    with pytest.raises(DataError, match="pause segment is not a sweep"):
        segment_growth_rate(pause)
    row = rate_row(c)
    assert row["status"] == "failed" and "holds only pause" in row["reason"]


def test_file_of_pauses_only_says_so(files: dict[str, Any]) -> None:
    path = files["dir"] / "only-pauses.jpk-force"
    write_ac_force_file(
        path,
        design=DESIGN,
        member_hook=_restyle("pause", "constant-height-pause", ("extend", "retract")),
    )
    c = load(path)[0]
    assert [s.kind for s in c.segments] == ["pause"] * 3
    res = CliRunner().invoke(main, ["rates", str(path)])
    assert res.exit_code == 2
    last = res.output.strip().splitlines()[-1]
    assert last.startswith("error: no curve could be analysed"), res.output
    assert "holds only pause, pause, pause segments (no approach or retract sweep)" in last


def test_modulation_segment(files: dict[str, Any]) -> None:
    path = files["dir"] / "modulation.jpk-force"
    write_ac_force_file(path, design=DESIGN, member_hook=_restyle("modulation", "z-modulation"))
    c = load(path)[0]
    assert [s.kind for s in c.segments] == ["approach", "modulation", "retract"]
    assert c.segments[1].metadata["jpk.type"] == "z-modulation"
    assert growth_rate(c).slope == growth_rate(load(files["nopause"])[0]).slope


def test_inspect_lists_the_pause(files: dict[str, Any]) -> None:
    res = CliRunner().invoke(main, ["inspect", str(files["pause"]), "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    segs = d["curves"][0]["segments"]
    assert [s["kind"] for s in segs] == ["approach", "pause", "retract"]
    p = segs[1]
    assert p["type"] == "constant-force-pause" and p["n_points"] == PAUSE_POINTS
    assert p["duration_s"] == pytest.approx(PAUSE_DURATION * (1 - 1 / PAUSE_POINTS), rel=1e-12)
    assert set(p["channels"]) == {"piezo", "amplitude", "time", "phase", "deflection"}
    assert [s["kind"] for s in d["segments"]] == ["approach", "pause", "retract"]
    assert d["segments"][1]["duration_s"] == PAUSE_DURATION
    text = CliRunner().invoke(main, ["inspect", str(files["pause"])]).output
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("pause"))
    assert "duration 2.999 s (constant-force-pause)" in line and "amplitude" in line


def test_plot_draws_the_pause_against_time(files: dict[str, Any]) -> None:
    from tapgrowth.plotting.curves import figure_measured_curve, plot_measured_curve

    c = load(files["pause"])[0]
    fig = figure_measured_curve(c)
    ax, axd = fig.axes
    assert "time" in axd.get_xlabel()
    (line,) = axd.get_lines()
    pause = c.segments[1]
    assert pause.time is not None
    np.testing.assert_array_equal(np.asarray(line.get_xdata(), float), pause.time)
    np.testing.assert_allclose(np.asarray(line.get_ydata(), float), pause.amplitude * 1e9)
    # the piezo panel: the sweeps only
    assert [ln.get_label() for ln in ax.get_lines()] == ["approach", "retract"]
    no_dwell = load(files["nopause"])[0]
    assert len(figure_measured_curve(no_dwell).axes) == 1
    assert len(plot_measured_curve(c).get_lines()) == 2


def test_app_curve_list_shows_the_pause(files: dict[str, Any]) -> None:
    from tapgrowth.app.data import segment_rows

    rows = segment_rows(load(files["pause"])[0])
    assert [r["segment"] for r in rows] == ["approach", "pause", "retract"]
    assert rows[1]["piezo"].startswith("held 2.999 s (constant-force-pause)")
    assert rows[1]["points"] == PAUSE_POINTS


def test_dwell_needs_time_and_increasing_time() -> None:
    with pytest.raises(DataError, match="pause segment without a time axis"):
        Segment("pause", np.zeros(10), np.ones(10))
    s = Segment("modulation", np.zeros(10), np.ones(10), time=np.r_[0.0, 1, 2, 2, 4, 5, 6, 7, 8, 9])
    with pytest.raises(DataError, match="time does not increase at point 3"):
        s.validate()
    # a sweep keeps its monotonic rule
    with pytest.raises(DataError, match="not monotonic"):
        Segment("retract", np.r_[0.0, 1, 2, 1, 4, 5, 6, 7, 8, 9], np.ones(10)).validate()
    assert set(DWELL_KINDS) < set(SEGMENT_KINDS)


def test_netcdf_codes_cover_every_kind(tmp_path: Path) -> None:
    pytest.importorskip("h5netcdf")
    from tapgrowth.errors import ParameterError
    from tapgrowth.io.forcevolume import SEGMENT_CODES, load_force_volume, write_force_volume

    assert sorted(SEGMENT_CODES.values()) == sorted(SEGMENT_KINDS)
    n = 30
    kinds = ["approach"] * 10 + ["pause"] * 10 + ["retract"] * 10
    piezo = np.r_[np.linspace(0, 9e-9, 10), np.full(10, 9e-9), np.linspace(9e-9, 0, 10)]
    time = np.arange(n) * 1e-3
    amp = np.full((2, 2, n), 1e-8)
    p = write_force_volume(tmp_path / "m.nc", amp, piezo=piezo, time=time, segment=kinds)
    with load_force_volume(p) as fv:
        c = fv.curve(1, 0)
    assert [s.kind for s in c.segments] == ["approach", "pause", "retract"]
    assert c.segments[1].time is not None
    np.testing.assert_allclose(c.segments[1].time, np.arange(10) * 1e-3, atol=1e-15)
    with pytest.raises(ParameterError, match="needs time"):
        write_force_volume(tmp_path / "bad.nc", amp, piezo=piezo, segment=kinds)
    with pytest.raises(ParameterError, match="segment codes \\[7\\]"):
        write_force_volume(tmp_path / "bad.nc", amp, piezo=piezo, segment=np.full(n, 7))
    assert not (tmp_path / "bad.nc").exists()
