"""Asylum Research / Igor ``.ibw`` force curves through the ``igor2`` extra.

The amplitude curve is written by ``make_ibw.py`` (igor2 has no writer), so the values it
holds are known independently of the reader; the contact-mode curve is a real Asylum file
(from afmformats' tests) with no amplitude channel.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("igor2", reason="igor2 not installed (extra: pip install 'tapgrowth[igor]')")

from click.testing import CliRunner
from igor2 import binarywave
from make_ibw import (
    AC_CURVE,
    AMPLITUDE_CURVE,
    amplitude_curve,
    amplitude_curve_note,
    write_ac_curve,
    write_amplitude_curve,
    write_ibw,
)

from tapgrowth.cli import main
from tapgrowth.errors import DataError, MissingExtraError
from tapgrowth.io import detect_format, igor, load, registry
from tapgrowth.io.igor import read_ibw, read_ibw_note
from tapgrowth.io.reader import Reader

DATA = Path(__file__).parents[1] / "data"
AMP_FILE = DATA / "asylum_amplitude_curve_small.ibw"
CONTACT_FILE = DATA / "fmt-igor-fd_SiN_FD_plot.ibw"
C = AMPLITUDE_CURVE
NA, NR = C["n_approach"], C["n_retract"]


def test_fixture_is_what_the_generator_writes_and_igor2_reads_it(tmp_path):
    out = tmp_path / "a.ibw"
    ch = write_amplitude_curve(out)
    assert out.read_bytes() == AMP_FILE.read_bytes()
    w = binarywave.load(str(AMP_FILE))
    assert w["version"] == 5
    wave = w["wave"]
    assert wave["wData"].shape == (NA + NR, 4)
    assert [b.decode() for b in wave["labels"][1]] == ["", "ZSnsr", "Amp", "Phase", "Defl"]
    for k, name in enumerate(ch):
        np.testing.assert_array_equal(wave["wData"][:, k], ch[name])
    assert b"Indexes: 0,39,79" in wave["note"]


def test_amplitude_curve_channels_and_segments():
    assert detect_format(AMP_FILE) == "igor"
    cs = load(AMP_FILE)
    assert cs.format == "igor" and len(cs) == 1
    c = cs[0]
    assert c.label == "AmpCurve0001"
    assert [s.kind for s in c.segments] == ["approach", "retract"]
    app, ret = c.segments
    assert (app.n_points, ret.n_points) == (NA, NR)
    ch = amplitude_curve()
    rows_a, rows_r = slice(0, NA), slice(NA, NA + NR)
    # piezo: ZSnsr as stored (float32), monotonic, so not refitted
    np.testing.assert_array_equal(app.piezo, ch["ZSnsr"][rows_a].astype(np.float64))
    np.testing.assert_array_equal(ret.piezo, ch["ZSnsr"][rows_r].astype(np.float64))
    assert app.piezo[-1] == pytest.approx(39e-9) and ret.piezo[-1] == pytest.approx(0.0)
    assert "tapgrowth.piezo" not in c.metadata.header
    # amplitude: V x AmpInvOLS
    assert c.amplitude_unit == "m"
    np.testing.assert_allclose(
        ret.amplitude, ch["Amp"][rows_r].astype(np.float64) * C["AmpInvOLS"], rtol=1e-12
    )
    assert app.amplitude[0] == pytest.approx(20e-9) and app.amplitude[-1] == pytest.approx(
        0.91 * 20e-9, rel=1e-6
    )
    # phase deg -> rad, deflection in m, time from the row scaling (1 ms/point)
    np.testing.assert_allclose(
        app.phase, np.deg2rad(ch["Phase"][rows_a].astype(np.float64)), rtol=1e-12
    )
    assert app.phase[0] == pytest.approx(np.deg2rad(-90.0))
    np.testing.assert_array_equal(ret.deflection, ch["Defl"][rows_r].astype(np.float64))
    assert app.deflection_unit == "m"
    np.testing.assert_allclose(ret.time, np.arange(NR) * C["dt"])
    assert ret.velocity() == pytest.approx(C["z_step"] / C["dt"], rel=1e-6)


def test_amplitude_curve_metadata_and_calibration():
    md = load(AMP_FILE)[0].metadata
    assert md.format == "igor" and md.source == str(AMP_FILE)
    assert md.spring_constant == C["SpringConstant"]
    assert md.resonance_frequency == C["DriveFrequency"]
    assert md.quality_factor == C["ThermalQ"]
    assert md.piezo_velocity == C["RetractVelocity"]
    assert md.sensitivity == C["AmpInvOLS"]
    assert md.free_amplitude == pytest.approx(C["free_amplitude_V"] * C["AmpInvOLS"])
    assert md.calibration == ("x 20 nm/V (AmpInvOLS from the wave note)",)
    assert md.header["Indexes"] == "0,39,79" and md.header["ImagingMode"] == "AC Mode"


def test_user_sensitivity_replaces_amp_invols():
    c = load(AMP_FILE, sensitivity=10e-9)[0]
    assert c.metadata.sensitivity == 10e-9
    assert c.metadata.calibration == ("x 10 nm/V",)
    assert c.retract.amplitude[-1] == pytest.approx(10e-9)
    v = read_ibw(AMP_FILE, apply_amp_invols=False)[0]
    assert v.amplitude_unit == "V" and v.metadata.free_amplitude == 1.0
    inv = load(AMP_FILE, invert=True)[0]
    assert inv.retract.amplitude[-1] == pytest.approx(-20e-9)
    assert inv.metadata.calibration[-1] == "sign inverted"


def test_amplitude_already_in_metres(tmp_path):
    ch = amplitude_curve()
    data = np.stack(list(ch.values()), axis=1)
    data[:, 1] *= np.float32(C["AmpInvOLS"])
    f = tmp_path / "m.ibw"
    write_ibw(f, data, labels=list(ch), note=amplitude_curve_note())
    c = read_ibw(f)[0]
    assert c.amplitude_unit == "m" and c.metadata.calibration == ()
    np.testing.assert_array_equal(c.retract.amplitude, data[NA:, 1].astype(np.float64))
    assert c.segments[0].time is None  # no row unit: no time


def test_no_amp_invols_keeps_volts(tmp_path):
    note = amplitude_curve_note()
    del note["AmpInvOLS"]
    f = tmp_path / "v.ibw"
    write_amplitude_curve(f, note=note)
    c = load(f)[0]
    assert c.amplitude_unit == "V" and c.metadata.sensitivity is None
    assert c.metadata.free_amplitude == 1.0
    assert load(f, sensitivity=20e-9)[0].retract.amplitude[-1] == pytest.approx(20e-9)


def test_noisy_sensor_is_fitted_in_auto_mode(tmp_path):
    ch = amplitude_curve()
    rng = np.random.default_rng(1)
    ch["ZSnsr"] = (ch["ZSnsr"] + rng.normal(0, 0.8e-9, ch["ZSnsr"].size)).astype(np.float32)
    f = tmp_path / "noisy.ibw"
    write_ibw(f, np.stack(list(ch.values()), axis=1), labels=list(ch), note=amplitude_curve_note())
    c = read_ibw(f)[0]
    assert "straight-line fit of ZSnsr" in c.metadata.header["tapgrowth.piezo"]
    ret = c.retract
    assert np.all(np.diff(ret.piezo) < 0)
    assert ret.piezo[0] - ret.piezo[-1] == pytest.approx(39e-9, abs=1.5e-9)
    with pytest.raises(DataError, match=r"noisy\.ibw.*not monotonic"):
        read_ibw(f, piezo="sensor")


def test_no_direction_uses_the_sign_of_the_ramp(tmp_path):
    note = amplitude_curve_note()
    del note["Direction"]
    f = tmp_path / "nodir.ibw"
    write_amplitude_curve(f, note=note)
    assert [s.kind for s in read_ibw(f)[0].segments] == ["approach", "retract"]


def test_real_contact_mode_file_has_no_amplitude():
    # afmformats' fmt-igor-fd_SiN_FD_plot.ibw: contact-mode force curve, Raw/Defl/ZSnsr
    note = read_ibw_note(CONTACT_FILE)
    assert note["SpringConstant"] == "1.1841" and note["InvOLS"] == "4.499e-08"
    assert note["Indexes"] == "0,1008,2015" and note["Time"] == "10:47:31"
    assert detect_format(CONTACT_FILE) == "igor"
    with pytest.raises(DataError) as err:
        load(CONTACT_FILE)
    msg = str(err.value)
    assert msg == f"{CONTACT_FILE}: no amplitude channel; channels found: Raw, Defl, ZSnsr"


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda f: f.write_bytes(b""), "empty file"),
        (lambda f: f.write_bytes(AMP_FILE.read_bytes()[:1000]), "truncated file"),
        (lambda f: f.write_bytes(AMP_FILE.read_bytes()[:-5]), "truncated file"),
        (lambda f: f.write_bytes(b"\x17\x2a" + bytes(300)), "not an Igor binary wave"),
        (lambda f: write_ibw(f, np.arange(50.0)), r"1-D wave .*not a force curve"),
        (lambda f: write_ibw(f, np.ones((20, 3))), "no channel labels"),
        (
            lambda f: write_ibw(f, np.ones((20, 2)), labels=["ZSnsr", "Defl"], note={"a": 1}),
            "no amplitude channel; channels found: ZSnsr, Defl",
        ),
        (
            lambda f: write_ibw(f, np.ones((20, 2)), labels=["Amp", "Defl"]),
            "no piezo channel",
        ),
        (
            lambda f: write_ibw(f, np.ones((20, 2)) * 1e-9, labels=["Amp", "ZSnsr"], note={"x": 1}),
            "no 'Indexes'",
        ),
        (
            lambda f: write_amplitude_curve(
                f, note={**amplitude_curve_note(), "Indexes": " 0,39,120"}
            ),
            "truncated file: the note's Indexes reach row 120 but the wave has 80 rows",
        ),
    ],
    ids=[
        "empty",
        "cut-data",
        "cut-labels",
        "garbage",
        "1d",
        "no-labels",
        "no-amp",
        "no-piezo",
        "no-indexes",
        "indexes-beyond",
    ],
)
def test_bad_files(tmp_path, make, match):
    f = tmp_path / "bad.ibw"
    make(f)
    with pytest.raises(DataError, match=match) as err:
        read_ibw(f)
    assert str(err.value).startswith(f"{f}: ") and "\n" not in str(err.value)


def test_missing_igor2_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "igor2", None)
    with pytest.raises(MissingExtraError, match=r"tapgrowth\[igor\]"):
        read_ibw(AMP_FILE)


def test_cli_inspect_json():
    res = CliRunner().invoke(main, ["inspect", str(AMP_FILE), "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert d["format"] == "igor" and d["n_curves"] == 1
    c = d["curves"][0]
    assert [s["kind"] for s in c["segments"]] == ["approach", "retract"]
    assert c["segments"][1]["n_points"] == NR
    assert c["segments"][1]["channels"] == {
        "piezo": "m",
        "amplitude": "m",
        "time": "s",
        "phase": "rad",
        "deflection": "m",
    }
    assert c["metadata"]["spring_constant"] == C["SpringConstant"]
    assert c["metadata"]["calibration"] == ["x 20 nm/V (AmpInvOLS from the wave note)"]


def test_cli_inspect_no_amplitude_describes_it_then_says_why():
    # issue 18: inspect shows what was read (exit 0), as for NanoScope contact files
    res = CliRunner().invoke(main, ["inspect", str(CONTACT_FILE)])
    assert res.exit_code == 0
    assert "no amplitude channel; channels found: Raw, Defl, ZSnsr" in res.output


# ---------------------------------------------------------------- AC mode, the Reader, ARDF

A = AC_CURVE


@pytest.fixture(scope="module")
def ac_ibw(tmp_path_factory):
    path = tmp_path_factory.mktemp("ibw") / "ac.ibw"
    return path, write_ac_curve(path)


def test_ac_mode_amplitude_calibrated_by_amp_invols(ac_ibw):
    path, ch = ac_ibw
    c = igor.READER.read(path)[0]
    na = A["n_approach"]
    assert [s.kind for s in c.segments] == ["approach", "retract"]
    ret = c.retract
    assert ret.amplitude_unit == "m"
    want = ch["Amp"][na:].astype(np.float64) * A["AmpInvOLS"]
    np.testing.assert_allclose(ret.amplitude, want, rtol=1e-12)
    np.testing.assert_allclose(ret.phase, np.deg2rad(ch["Phase"][na:].astype(np.float64)))
    assert c.metadata.sensitivity == A["AmpInvOLS"]
    assert c.metadata.free_amplitude == pytest.approx(A["free_amplitude_V"] * A["AmpInvOLS"])
    assert c.metadata.piezo_velocity == A["Velocity"]
    # the noisy ZSnsr is replaced by its straight line, within the sensor noise of Raw
    assert "straight-line fit of ZSnsr" in c.metadata.header["tapgrowth.piezo"]
    np.testing.assert_allclose(ret.piezo, ch["Raw"][na:], atol=A["z_noise"])


def test_ac_mode_growth_rate_recovers_the_designed_slope(ac_ibw):
    from tapgrowth.analysis.rates import growth_rate

    path, _ = ac_ibw
    c = igor.READER.read(path)[0]
    r = growth_rate(c)
    assert r.ok
    assert r.slope == pytest.approx(-A["drop_per_m"] * A["AmpInvOLS"], rel=0.02)
    assert r.onset_travel == pytest.approx(A["onset"], abs=2 * A["z_step"])


def test_reader_sensitivity_and_invert(ac_ibw):
    path, ch = ac_ibw
    c = igor.READER.read(path, sensitivity=10e-9)[0]
    np.testing.assert_allclose(
        c.retract.amplitude, ch["Amp"][A["n_approach"] :].astype(np.float64) * 10e-9
    )
    assert c.metadata.sensitivity == 10e-9
    inv = igor.READER.read(path, invert=True)[0]
    np.testing.assert_array_equal(
        inv.retract.amplitude, -igor.READER.read(path)[0].retract.amplitude
    )


def test_igor_reader_contract_and_sniff(ac_ibw, tmp_path):
    assert isinstance(igor.READER, Reader) and igor.READER.name == "igor"
    assert igor.READER.extra == "igor"
    assert igor.READER.sniff(ac_ibw[0]) and igor.READER.sniff(AMP_FILE)
    assert igor.READER.sniff(CONTACT_FILE)
    renamed = tmp_path / "curve.dat"
    renamed.write_bytes(CONTACT_FILE.read_bytes())
    assert igor.READER.sniff(renamed)  # content, not suffix
    (tmp_path / "e.ibw").write_bytes(b"")
    (tmp_path / "z.ibw").write_bytes(b"\x05\x00" + bytes(500))  # version 5, bad checksum... zero
    bad = bytearray(CONTACT_FILE.read_bytes())
    bad[10] ^= 0xFF
    (tmp_path / "c.ibw").write_bytes(bytes(bad))
    assert not igor.READER.sniff(tmp_path / "e.ibw")
    assert not igor.READER.sniff(tmp_path / "c.ibw")
    assert not igor.READER.sniff(DATA / "fmt-jpk-fd_spot3-0192.jpk-force")
    assert not igor.READER.sniff(tmp_path / "missing.ibw")


def test_read_ibw_channels_of_a_contact_file():
    ch = igor.read_ibw_channels(CONTACT_FILE)
    assert ch.names == ("Raw", "Defl", "ZSnsr") and ch.data_unit == "m"
    assert ch.data["ZSnsr"].size == 2016 and ch.dt is not None
    assert ch.note["SpringConstant"] == "1.1841"


@pytest.mark.parametrize("path", [CONTACT_FILE, DATA / "fmt-igor-fd_U3_3_p10004.ibw"], ids=str)
def test_channels_agree_with_afmformats(path):
    # afmformats reads contact-mode .ibw only (it refuses ImagingMode "AC Mode")
    afmformats = pytest.importorskip(
        "afmformats", reason="afmformats not installed (it is in the 'test' extra)"
    )
    d = afmformats.load_data(path)[0]
    ch = igor.read_ibw_channels(path)
    k = float(ch.note["SpringConstant"])
    # afmformats multiplies the float32 column by k in float32 (its force is float32): it
    # agrees to float32 resolution; tapgrowth keeps the product in float64
    assert d["force"].dtype == np.float32
    f32 = float(np.finfo(np.float32).eps)
    np.testing.assert_allclose(ch.data["Defl"] * k, d["force"], rtol=f32, atol=0)
    np.testing.assert_allclose(-ch.data["ZSnsr"], d["height (measured)"], rtol=1e-9)
    np.testing.assert_allclose(-ch.data["Raw"], d["height (piezo)"], rtol=1e-9)
    assert d.metadata["spring constant"] == k
    assert d.metadata["sensitivity"] == float(ch.note["InvOLS"])


def _ardf_bytes() -> bytes:
    import struct as _s

    head = _s.pack("<II4sI", 0x1234ABCD, 16, b"ARDF", 0)
    ftoc = _s.pack("<II4sI", 0, 32, b"FTOC", 0) + bytes(16)
    return head + ftoc


def test_ardf_recognised_and_refused_with_advice(tmp_path):
    f = tmp_path / "map.ARDF"
    f.write_bytes(_ardf_bytes())
    ardf = registry.reader("ardf")
    assert isinstance(ardf, Reader)
    assert ardf.sniff(f)
    with pytest.raises(DataError) as err:
        ardf.read(f)
    msg = str(err.value)
    assert msg.startswith(f"{f}: an Asylum Research ARDF force map; tapgrowth does not read ARDF")
    assert detect_format(f) == "ardf"
    assert "export the curves to Igor binary waves (.ibw)" in msg and "\n" not in msg
    assert not igor.READER.sniff(f)
    other = tmp_path / "x.ARDF"
    other.write_bytes(b"nothing like it")
    assert not ardf.sniff(other) and not ardf.sniff(AMP_FILE)
    assert not ardf.sniff(tmp_path / "missing.ARDF")
    with pytest.raises(DataError, match="not an ARDF file"):
        ardf.read(other)
