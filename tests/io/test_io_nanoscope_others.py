"""NanoScope channels checked against the maintained libraries that read them (pyfmreader,
SciFiReaders; skipped with the reason when absent), and every recognised-only format refused
in one line with its channels named."""

from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tapgrowth.cli import main
from tapgrowth.errors import DataError
from tapgrowth.io import describe, detect_format, load
from tapgrowth.io.nanoscope import open_nanoscope

sys.path.insert(0, str(Path(__file__).parent))
from make_formats import write_all

DATA = Path(__file__).resolve().parents[1] / "data"
NS = DATA / "bruker_nanoscope"
ICON = NS / "BrukerReader_ForceCurve_Sapphire_TAP525.001"
GEL = NS / "20200904_Egel4-Z1.0_00025.spm"
FV = NS / "20200903_Egel2.0_00023.spm"
OTHERS = DATA / "others"
#: the real files of many formats beside the project (present on the project's machines;
#: the test that walks them is skipped elsewhere)
SHARED = Path(os.environ.get("TAPGROWTH_SHARED_DATA", "/work/shared/data"))


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _pyfm(path):
    pyfm = pytest.importorskip("pyfmreader", reason="pyfmreader not installed (optional)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return pyfm.loadfile(str(path))


# ---------------------------------------------------------------- pyfmreader


@pytest.mark.parametrize("path", [GEL, FV])
def test_deflection_and_height_agree_with_pyfmreader(path):
    """pyfmreader: deflection V = count × the trigger's hard scale, minus the last retract
    sample, both sweeps reversed to start at the far end; height = k × ramp / n."""
    u = _pyfm(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ks = [0, 1, 137] if path == FV else [0]
        curves = [(k, u.getcurve(k)) for k in ks]
    with open_nanoscope(path) as f:
        ch = f.channel_by_role("deflection")
        for k, fc in curves:
            app_seg = fc.extend_segments[0][1].segment_formated_data
            ret_seg = fc.retract_segments[0][1].segment_formated_data
            c_app, c_ret = f.counts(ch, k)
            app = c_app[::-1].astype(float)  # ours, acquisition order
            ret = c_ret.astype(float)
            base = ret[-1]
            theirs_app = np.asarray(app_seg["vDeflection"])
            theirs_ret = np.asarray(ret_seg["vDeflection"])
            n = theirs_app.size  # pyfmreader may drop leading samples of the approach
            # the same integers, at pyfmreader's scale (the header's LSB)
            assert np.allclose(theirs_app, (app[-n:] - base) * 0.000375, rtol=1e-9, atol=0)
            assert np.allclose(theirs_ret, ((ret - base) * 0.000375)[::-1], rtol=1e-9, atol=0)
            a_si, _r = f.channel(ch.name, k)
            scale = 0.000375 if path == GEL else 0.000375 / 256
            # × DeflSens 27.39 nm/V, pyfmreader's defl_sens_nmbyV (the header gives no unit)
            assert np.allclose(a_si, app * scale * 27.39e-9, rtol=1e-12, atol=0)
            z = f.piezo(c_app.size, "approach")
            assert np.allclose(np.asarray(app_seg["height"]), z[: theirs_app.size], rtol=1e-9)
            t = f.times(c_app.size, "approach")
            assert np.allclose(np.asarray(app_seg["time"]), t[: theirs_app.size], rtol=1e-9)
    meta = u.filemetadata
    with open_nanoscope(path) as f:
        assert f.ramp_length == pytest.approx(meta["ramp_size_nm"] * 1e-9, rel=1e-9)
        assert f.forward_velocity == pytest.approx(meta["speed_forward_nmbys"] * 1e-9, rel=1e-9)
        assert f.spring_constant == pytest.approx(meta["spring_const_Nbym"], rel=1e-12)


# ---------------------------------------------------------------- SciFiReaders


def test_raw_counts_agree_with_scifireaders():
    """SciFiReaders' BrukerAFMReader returns the stored integers of the Deflection Error
    channel (approach and retract blocks, both titled 'Deflection Error', labelled nm) on
    the Height Sensor integers as axis: compare integers (docs/formats-nanoscope.md)."""
    sr = pytest.importorskip("SciFiReaders", reason="SciFiReaders not installed (optional)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = sr.BrukerAFMReader(str(ICON)).read()
    with open_nanoscope(ICON) as f:
        d_app, d_ret = f.counts(f.channel_by_role("deflection"), 0)
        h_app, h_ret = f.counts(f.channel_by_role("height"), 0)
    assert np.array_equal(np.asarray(ds[0]), d_app) and np.array_equal(np.asarray(ds[1]), d_ret)
    assert np.allclose(np.asarray(ds[0]._axes[0]), h_app, rtol=1e-9, atol=0)
    assert np.allclose(np.asarray(ds[1]._axes[0]), h_ret, rtol=1e-9, atol=0)


# ---------------------------------------------------------------- recognised, refused


@pytest.fixture(scope="module")
def signatures(tmp_path_factory):
    pytest.importorskip("h5py")
    return write_all(tmp_path_factory.mktemp("sig"))


def _check_refusal(path, fmt, tmp_path, *words):
    assert detect_format(path) == fmt
    with pytest.raises(DataError) as e:
        load(path)
    msg = str(e.value)
    assert "\n" not in msg and str(path) in msg and "unknown format" not in msg
    for w in words:
        assert w in msg, (w, msg)
    r = run("inspect", path)
    assert r.exit_code == 0 and "not usable for rates/fit" in r.output, r.output
    out = tmp_path / "out"
    r = run("fit", path, "--out", out)
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1
    assert "Traceback" not in r.output and not out.exists()


@pytest.mark.parametrize(
    ("fmt", "words"),
    [
        ("ardf", ["ARDF", ".ibw"]),
        ("ntmdt-mdt", ["NT-MDT", "3 frame(s)", "text table"]),
        ("nanosurf-nid", ["Nanosurf", "Spec forward: Deflection, Z-Axis Sensor", "amplitude"]),
        ("nanosurf-nhf", ["Nanosurf .nhf", "measurement_0"]),
        ("gwyddion", ["Gwyddion", "Height, Amplitude", "1 graph(s)"]),
        ("park-tiff", ["Park Systems image"]),
        ("jpk-image", ["JPK image"]),
        ("jpk-zip", ["JPK force file", "2 segment(s)", "height, vDeflection"]),
        ("nanoscope-image", ["images: Height", "not a force curve"]),
    ],
)
def test_signature_files_refused_with_channels(signatures, tmp_path, fmt, words):
    from tapgrowth.io.registry import names

    if fmt == "jpk-zip" and "jpk" in names():
        pytest.skip("the JPK reader reads this file")
    _check_refusal(signatures[fmt], fmt, tmp_path, *words)


@pytest.mark.parametrize(
    ("name", "fmt", "words"),
    [
        (
            "20200904_Egel4-Z1.0_00025.uff",
            "uff",
            ["Universal Force File", "Approach (1024 pts)", "Displacement [m]", "no amplitude"],
        ),
        (
            "fmt-ntmdt-txt-fd_2015_01_17_gel4-0,1_mQ_adh_6B_Curve_DFL_Height_51.txt",
            "ntmdt-text",
            ["NT-MDT text export", "3 unnamed columns", "header"],
        ),
        (
            "fmt-afm-workshop-fd_single_2021-10-22_14.16.csv",
            "afmworkshop-csv",
            ["AFM Workshop", "Extend Z-Sense(nm)", "no amplitude"],
        ),
    ],
)
def test_real_text_exports_refused_with_channels(tmp_path, name, fmt, words):
    _check_refusal(OTHERS / name, fmt, tmp_path, *words)


def test_damaged_file_of_a_recognised_format(tmp_path):
    p = tmp_path / "bad.jpk-force"
    p.write_bytes(b"PK\x03\x04" + b"\x00" * 40)
    assert detect_format(p) in ("tabular", "jpk-zip", "jpk")
    with pytest.raises(DataError):
        load(p)


@pytest.mark.skipif(not (SHARED / "readers").is_dir(), reason=f"{SHARED}/readers not present")
def test_no_afm_file_gets_unknown_format():
    files = [
        p
        for p in sorted((SHARED).rglob("*"))
        if p.is_file()
        and not p.name.startswith(("LICENSE", "README", "SHA256", "preview"))
        and p.parent.name != "gmaxwell_pib"  # simulation tables, not instrument files
    ]
    assert len(files) >= 15
    for p in files:
        try:
            load(p)
        except DataError as e:
            assert "unknown format" not in str(e), str(e)
            assert "\n" not in str(e)
        d = None
        try:
            d = describe(p)
        except DataError as e:  # readers without a description refuse in one line
            assert "unknown format" not in str(e)
        if d is not None:
            assert d["format"] != "tabular" or p.suffix in (".csv", ".txt", ".dat")
