"""The figures are produced, non-empty, deterministic; the registry and the report."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tapgrowth.reproduce import (
    FIGURE_MODULES,
    OPTIONAL_MODULES,
    ReproduceReport,
    figure_ids,
    figure_modules,
    thin_indices,
)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
OWN_IDS = ["fig6", "fig7", "continuation", "fig8", "fig9", "adiabatic", "collapse"]


def test_registry_order_and_contract() -> None:
    ids = figure_ids()
    assert [i for i in ids if i in OWN_IDS] == OWN_IDS
    for fid, mod in figure_modules().items():
        assert mod.ID == fid
        assert isinstance(mod.TITLE, str) and mod.TITLE
        assert callable(mod.run)


def test_optional_modules_skipped_when_absent(monkeypatch: pytest.MonkeyPatch) -> None:
    import tapgrowth.reproduce as rep

    assert {"fig_fits", "fig_dynamics"} == OPTIONAL_MODULES <= set(FIGURE_MODULES)
    # a None entry in sys.modules makes the import raise ModuleNotFoundError, as a missing
    # file would
    for name in OPTIONAL_MODULES:
        monkeypatch.setitem(sys.modules, f"tapgrowth.reproduce.{name}", None)
    mods = rep.figure_modules()
    assert list(mods) == OWN_IDS


def test_missing_own_module_is_an_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import tapgrowth.reproduce as rep

    monkeypatch.setitem(sys.modules, "tapgrowth.reproduce.fig8", None)
    with pytest.raises(ModuleNotFoundError):
        rep.figure_modules()


def test_every_figure_written(full_report: ReproduceReport) -> None:
    assert [f.id for f in full_report.figures] == figure_ids()
    for fig in full_report.figures:
        png = Path(fig.png)
        assert png.is_file() and png.stat().st_size > 10_000, fig.id
        assert png.read_bytes()[:8] == PNG_MAGIC
        assert fig.caption and fig.title
        if fig.id in OWN_IDS:
            assert fig.data, f"{fig.id}: no CSV data beside the PNG"
            assert fig.parameters, f"{fig.id}: no parameters for the caption"
        for data in fig.data:
            with Path(data).open(encoding="utf-8") as fh:
                rows = list(csv.reader(fh))
            assert len(rows) >= 2, data
            assert len({len(r) for r in rows}) == 1, f"{data}: ragged rows"
    assert full_report.index.is_file()
    assert full_report.checks_csv.is_file()
    leftovers = [p.name for p in full_report.outdir.iterdir() if p.name.endswith(".part")]
    assert leftovers == []


def test_fig7_csv_has_every_variant_and_amplitude(full_report: ReproduceReport) -> None:
    with (full_report.outdir / "fig7.csv").open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    pairs = {(r["variant"], round(float(r["free_amplitude_m"]) * 1e9)) for r in rows}
    variants = {"map-literal", "map-elapsed", "map-kelvin-voigt", "kv", "kv-exact", "linear"}
    assert pairs == {(v, a) for v in variants for a in (8, 10, 12, 15, 18, 22, 30)}


def test_fig7_caption_states_the_paper_parameters(full_report: ReproduceReport) -> None:
    fig = next(f for f in full_report.figures if f.id == "fig7")
    for text in ("J0·F_ext = 15 nm", "τN = 143 µs", "d_c = 3 nm", "8, 10, 12, 15, 18, 22 and 30"):
        assert text in fig.caption


def test_fig9_states_rate_definitions(full_report: ReproduceReport) -> None:
    fig = next(f for f in full_report.figures if f.id == "fig9")
    for text in ("dh/dt at t = 0⁺", "10–90 %", "(A_f − A_min)/t_min", "3000–15000 nm/s"):
        assert text in fig.caption
    header = (full_report.outdir / "fig9.csv").read_text(encoding="utf-8").splitlines()[0]
    for col in ("initial_growth_rate_m_per_s", "slope_10_90_m_per_s", "mean_rate_to_min_m_per_s"):
        assert col in header


def test_index_html_is_self_contained(full_report: ReproduceReport) -> None:
    text = full_report.index.read_text(encoding="utf-8")
    assert text.count("data:image/png;base64,") == len(full_report.figures)
    assert "http://" not in text and "https://" not in text
    assert "id='checks-table'" in text
    assert "class='disagree'" in text
    from tapgrowth import __version__

    assert __version__ in text and "tapgrowth reproduce --out" in text


def _png_pixels(path: Path) -> np.ndarray:
    import matplotlib.image

    return np.asarray(matplotlib.image.imread(path), dtype=np.float64)


#: the PNGs of two runs may differ in this many pixels, by one level of 255 at most: Agg's
#: antialiasing of the collapse figure's overlapping contour lines came out one level off in
#: 25 of its 1.1 million pixels in about one full run in thirty (never in 72 runs of that
#: figure alone, from identical data), so its cause lies in the renderer, not in a number
_PNG_PIXELS = 200


def test_two_runs_are_byte_identical(full_report: ReproduceReport, tmp_path: Path) -> None:
    """A second run in a fresh process (the CLI) gives identical CSVs, byte for byte, and the
    same PNGs: byte-identical, or (matplotlib's Agg, see ``_PNG_PIXELS``) the same size with at
    most that many pixels one level apart."""
    out = tmp_path / "again"
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            "from tapgrowth.cli import main; main()",
            "reproduce",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=240,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    first = full_report.outdir
    names = sorted(p.name for p in first.iterdir() if p.suffix in (".csv", ".png"))
    assert names == sorted(p.name for p in out.iterdir() if p.suffix in (".csv", ".png"))
    for name in names:
        if (first / name).read_bytes() == (out / name).read_bytes():
            continue
        assert name.endswith(".png"), f"{name} differs between two runs"
        a, b = _png_pixels(first / name), _png_pixels(out / name)
        assert a.shape == b.shape, f"{name}: {a.shape} against {b.shape}"
        off = np.abs(a - b).max(axis=-1) * 255.0  # levels (imread's float32 of k/255)
        assert off.max() <= 1.001, f"{name}: a pixel {off.max():.1f} levels off"
        assert np.count_nonzero(off) <= _PNG_PIXELS, f"{name}: {np.count_nonzero(off)} pixels off"


def test_thin_indices_keeps_ends_and_extra() -> None:
    idx = thin_indices(1000, 10, keep=[537])
    assert idx[0] == 0 and idx[-1] == 999 and 537 in idx
    assert len(idx) <= 13
    assert list(thin_indices(5, 10)) == [0, 1, 2, 3, 4]
    assert list(thin_indices(0, 10)) == []
