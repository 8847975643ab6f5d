"""Bruker NanoScope force files: real contact-mode files, the synthetic tapping-mode fixture,
force-volume maps read lazily, the calibration chain, and bad files."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tapgrowth.cli import main
from tapgrowth.errors import DataError
from tapgrowth.io import describe, detect_format, load, open_map
from tapgrowth.io.nanoscope import open_nanoscope, parse_header, parse_value

sys.path.insert(0, str(Path(__file__).parent))
import make_nanoscope as mk

DATA = Path(__file__).resolve().parents[1] / "data" / "bruker_nanoscope"
ICON = DATA / "BrukerReader_ForceCurve_Sapphire_TAP525.001"  # Dimension Icon, 2-byte
GEL = DATA / "20200904_Egel4-Z1.0_00025.spm"  # MultiMode 8, single curve, 4-byte
FV = DATA / "20200903_Egel2.0_00023.spm"  # MultiMode 8, 16 x 16 force volume, 4-byte


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def ac(tmp_path_factory):
    p = tmp_path_factory.mktemp("ns") / "tapping.spm"
    return p, mk.make_nanoscope(p)


@pytest.fixture(scope="module")
def acmap(tmp_path_factory):
    p = tmp_path_factory.mktemp("nsmap") / "map.spm"
    return p, mk.make_nanoscope(p, shape=(3, 4), samples=128)


# ---------------------------------------------------------------- header


def test_parse_value_soft_hard_chain():
    v = parse_value("V [Sens. Zsens] (0.004780209 V/LSB) 16.72241 V")
    assert v.kind == "V" and v.soft == "Sens. Zsens"
    assert v.hard_scale == 0.004780209 and v.hard_unit == "V"
    assert v.value == 16.72241 and v.unit == "V"
    v = parse_value("V 62.00000 nm/V")
    assert v.soft is None and v.value == 62.0 and v.unit == "nm/V"
    v = parse_value('S [DeflectionError] "Deflection Error"')
    assert v.kind == "S" and v.soft == "DeflectionError" and '"Deflection Error"' in v.text
    v = parse_value("V [Sens. Zsens] (\\Data length V/LSB) 151.4807 V")  # real, corrupt
    assert v.hard_scale is None and v.value == 151.4807
    assert parse_value("1024 1024").value == 1024.0


def test_real_headers_sections():
    secs = parse_header(ICON.read_bytes())
    names = [s.name for s in secs]
    assert names[0] == "Force file list" and names.count("Ciao force image list") == 2
    assert "Scanner list" in names and "Ciao force list" in names


# ---------------------------------------------------------------- real contact-mode files


def test_icon_file_channels_and_calibration_chain():
    with open_nanoscope(ICON) as f:
        assert f.shape == (1, 1) and f.mode == "Force" and f.version == "0x08150308"
        names = [c.name for c in f.channels]
        assert names == ["Deflection Error", "Height Sensor"]
        # the ramp: @4:Ramp size 16.72241 V x @Sens. Zsens 35.88 nm/V
        assert f.ramp_length == pytest.approx(16.72241 * 35.88e-9, rel=1e-12)
        d = f.channel_by_role("deflection")
        assert d.bytes_per_sample == 2 and d.volts_per_count == 0.000375
        assert d.si_unit == "m" and d.si_per_volt == pytest.approx(72.76923e-9, rel=1e-12)
        app, ret = f.counts(d, 0)
        a_si, r_si = f.channel("Deflection Error", 0)
        # approach stored from the turning point: reversed into acquisition order
        assert a_si[-1] == pytest.approx(app[0] * 0.000375 * 72.76923e-9, rel=1e-12)
        assert r_si[0] == pytest.approx(ret[0] * 0.000375 * 72.76923e-9, rel=1e-12)
        # the contact is at the end of the approach and the start of the retract
        assert a_si[-1] > a_si[0] and r_si[0] > r_si[-1]
        h_app, _h_ret = f.channel("Height Sensor", 0)
        # the height sensor follows the ramp: its travel equals the ramp length within 2 %
        assert np.ptp(h_app) == pytest.approx(f.ramp_length, rel=0.02)
        assert h_app[-1] > h_app[0]
        # velocity: forward vel. [V/s] x Zsens; the two sweeps take 1/scan rate
        assert f.forward_velocity == pytest.approx(34.38 * 35.88e-9, rel=1e-12)
        sweep = f.ramp_length / f.forward_velocity + f.ramp_length / f.reverse_velocity
        assert sweep == pytest.approx(1 / f.scan_rate, rel=0.01)
        assert f.spring_constant == 90.0


def test_gel_single_curve_four_byte_samples_and_trigger():
    with open_nanoscope(GEL) as f:
        d = f.channels[0]
        assert d.bytes_per_sample == 4 and d.header_bytes_per_sample == 2
        assert "4-byte samples (header says Bytes/pixel: 2)" in d.notes
        # DeflSens has no unit in this header: read as nm/V (27.39 nm/V), said so
        assert d.si_unit == "m" and any("read as nm/V" in n for n in d.notes)
        a, _r = f.channel("Deflection Error", 0)
        # relative trigger 1.2 V (header "@4:Trig Threshold Deflection ... 1.200000 V"):
        # the rise from the free approach to the turning point is that, plus the overshoot,
        # times the deflection sensitivity
        assert 1.15 * 27.39e-9 < a[-1] - a[0] < 1.35 * 27.39e-9
        assert f.ramp_length == pytest.approx(3e-6, rel=1e-6)  # "3 um ramp"
        assert f.forward_velocity == pytest.approx(6.103509e-6, rel=1e-6)  # the .uff says


def test_force_volume_four_byte_samples_in_256ths():
    with open_nanoscope(FV) as f:
        assert f.shape == (16, 16) and f.n_curves == 256 and f.mode == "Force Volume"
        d = f.channels[0]
        assert d.bytes_per_sample == 4
        assert d.volts_per_count == pytest.approx(0.000375 / 256)
        rises = []
        for k in range(f.n_curves):
            a, _r = f.channel("Deflection Error", k)
            rises.append(a[-1] - np.median(a[:100]))
        # every pixel triggered at the header's relative threshold of 1.2 V (× 27.39 nm/V)
        rises_v = np.array(rises) / 27.39e-9
        assert np.all(np.abs(rises_v - 1.2) < 0.1), (min(rises_v), max(rises_v))
        assert f.x is not None and f.x[1] == pytest.approx(2e-6 / 16)


@pytest.mark.parametrize("path", [ICON, GEL, FV])
def test_contact_file_is_listed_and_refused_for_growth(path, tmp_path):
    r = run("inspect", path)
    assert r.exit_code == 0, r.output
    assert "Deflection Error" in r.output and "@Sens. Zsens" in r.output
    assert "no amplitude channel" in r.output
    for cmd in ("rates", "fit"):
        out = tmp_path / cmd
        args = [cmd, path] + (["--out", out] if cmd == "fit" else [])
        r = run(*args)
        assert r.exit_code == 2, r.output
        lines = r.output.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in r.output
        assert f"{path}: NanoScope force file; channels: Deflection Error" in lines[0]
        assert "no amplitude channel" in lines[0]
        assert not out.exists()
    with pytest.raises(DataError, match="no amplitude channel"):
        load(path)


def test_icon_refusal_message_exact():
    with pytest.raises(DataError) as e:
        load(ICON)
    assert str(e.value).startswith(
        f"{ICON}: NanoScope force file; channels: Deflection Error, Height Sensor; "
        "no amplitude channel"
    )


def test_inspect_json_rows():
    r = run("inspect", ICON, "--json")
    d = json.loads(r.output)
    assert d["format"] == "nanoscope" and d["usable"] is False
    rows = {x["channel"]: x for x in d["channels"]}
    assert rows["Deflection Error"]["source"] == "@Sens. DeflSens"
    assert rows["Height Sensor"]["source"] == "@Sens. ZsensSens"
    assert rows["piezo (ramp)"]["source"] == "@Sens. Zsens"


# ---------------------------------------------------------------- tapping-mode fixture


def test_fixture_keeps_the_real_layout(ac):
    p, _t = ac
    raw = p.read_bytes()
    src = mk.SOURCE.read_bytes()
    with open_nanoscope(p) as f:
        assert [c.name for c in f.channels] == [
            "Deflection Error",
            "Height Sensor",
            "Amplitude",
            "Phase",
        ]
        assert f.channels[0].offset == 40960  # the real header fits its 40960 bytes
    # the real file's header lines all survive, in order, apart from the ones it changes
    real = [x for x in src[: src.index(b"\\*File list end")].split(b"\r\n") if x]
    ours = set(raw[: raw.index(b"\\*File list end")].split(b"\r\n"))
    changed = [x for x in real if x not in ours]
    assert all(x.startswith((b"\\Data offset", b"\\Data length")) for x in changed), changed


def test_amplitude_in_metres_through_ampl_sens(ac):
    p, t = ac
    cs = load(p)
    c = cs[0]
    assert detect_format(p) == "nanoscope" and c.amplitude_unit == "m"
    app, ret = c.segment("approach"), c.segment("retract")
    step = mk.AMPL_HARD * mk.AMPL_SENS  # one count [m]
    assert np.max(np.abs(app.amplitude - t.amplitude_approach[0])) <= 0.5 * step + 1e-18
    assert np.max(np.abs(ret.amplitude - t.amplitude_retract[0])) <= 0.5 * step + 1e-18
    assert c.metadata.sensitivity == pytest.approx(62e-9, rel=1e-12)
    assert "@Sens. AmplSens" in c.metadata.calibration[0]
    # piezo axis from the ramp: steps of L/n, approach increasing, retract back
    assert np.allclose(app.piezo, t.piezo_approach, rtol=0, atol=1e-15)
    assert np.allclose(ret.piezo, t.piezo_retract, rtol=0, atol=1e-15)
    # phase: Sens. Phase without unit = degrees per volt, held in radians
    dphi = np.deg2rad(0.5 * mk.PHASE_HARD)
    assert np.max(np.abs(app.phase - np.deg2rad(t.phase_approach_deg[0]))) <= dphi + 1e-15
    assert c.metadata.piezo_velocity == pytest.approx(mk.FORWARD_VEL_V * mk.ZSENS, rel=1e-12)
    # "@2:TMSetAmplitude: V [Sens. AmplSens] (...) 250.0000 mV" x 62 nm/V
    assert c.metadata.set_point == pytest.approx(0.25 * 62e-9) and c.metadata.set_point_unit == "m"
    assert app.time[1] - app.time[0] == pytest.approx(mk.RAMP / (34.38 * 35.88e-9) / 512)


def test_sensitivity_and_invert_override_the_header(ac):
    p, _t = ac
    with open_nanoscope(p) as f:
        amp = f.channel_by_role("amplitude")
        counts_app, _ = f.counts(amp, 0)
    c = load(p, sensitivity=30e-9)[0]
    a = c.segment("approach").amplitude
    assert np.allclose(a, counts_app[::-1] * 0.000375 * 30e-9, rtol=1e-12, atol=0)
    assert "--sensitivity" in c.metadata.calibration[-1]
    ci = load(p, invert=True)[0]
    assert np.allclose(ci.segment("approach").amplitude, -load(p)[0].segment("approach").amplitude)
    d = describe(p, sensitivity=30e-9)
    row = next(x for x in d["channels"] if x["channel"] == "Amplitude")
    assert row["source"] == "--sensitivity" and row["sensitivity"] == 30e-9
    r = run("inspect", p, "--sensitivity", "30nm/V")
    assert r.exit_code == 0 and "Amplitude: m, 3e-08 m/V, --sensitivity" in r.output


def test_amplitude_without_a_length_unit_stays_in_volts(ac, tmp_path):
    p, _ = ac
    raw = p.read_bytes().replace(
        b"\\@Sens. AmplSens: V 62.00000 nm/V", b"\\@Sens. AmplSens: V 62.00000     "
    )
    q = tmp_path / "volts.spm"
    q.write_bytes(raw)
    c = load(q)[0]
    assert c.amplitude_unit == "V"
    r = run("inspect", q)
    assert "amplitude stays in V" in r.output


def test_rates_on_the_fixture(ac):
    p, _ = ac
    r = run("rates", p, "--json")
    assert r.exit_code == 0, r.output
    row = json.loads(r.output)["rows"][0]
    assert row["status"] == "ok" and row["amplitude_unit"] == "m"
    # the model's retract gap: g0 + s - 30 nm (1 - exp(-s / 10 nm)), g0 = 10 nm + L/n;
    # its minimum is at s = 10 nm ln 3: g0 + 10 ln 3 - 20 nm (sampled every L/n)
    g0 = 10e-9 + mk.RAMP / 512
    a_min = g0 + 10e-9 * math.log(3) - 20e-9
    assert a_min <= row["min_amplitude"] <= a_min + mk.RAMP / 512
    assert row["amplitude_before"] == pytest.approx(g0, abs=mk.AMPL_HARD * mk.AMPL_SENS)
    # the slope d(gap)/ds goes from 1 - 30/10 = -2 at s = 0 to 0 at the minimum
    assert -2.0 <= row["slope"] <= -1.0
    assert row["piezo_velocity"] == pytest.approx(34.38 * 35.88e-9, rel=1e-12)


# ---------------------------------------------------------------- maps


def test_map_is_read_lazily_pixel_by_pixel(acmap):
    p, t = acmap
    fv = open_map(p)
    assert fv is not None
    with fv:
        assert fv.shape == (3, 4)
        c = fv.curve(2, 3)
        assert c.label == "2,3"
        step = mk.AMPL_HARD * mk.AMPL_SENS
        k = 2 * 4 + 3
        assert np.max(np.abs(c.retract.amplitude - t.amplitude_retract[k])) <= 0.5 * step + 1e-18
        assert fv._mm is not None and isinstance(fv._mm.__class__.__name__, str)
    assert open_map(mk.SOURCE) is None  # a single curve is not a map
    with pytest.raises(DataError, match="no amplitude channel"):
        open_map(FV)


def test_map_batch_rows_serial_and_pool(acmap, tmp_path):
    p, _ = acmap
    r1 = run("rates", p, "--json")
    r2 = run("rates", p, "--json", "--workers", "2")
    assert r1.exit_code == 0 and r2.exit_code == 0, r1.output + r2.output
    a, b = json.loads(r1.output), json.loads(r2.output)
    rows_a = a if isinstance(a, list) else a["rows"]
    rows_b = b if isinstance(b, list) else b["rows"]
    assert len(rows_a) == 12 and [x["curve"] for x in rows_a] == [x["curve"] for x in rows_b]
    assert rows_a[5]["y"] == 1 and rows_a[5]["x"] == 1
    ra = [x["rate"] for x in rows_a]
    rb = [x["rate"] for x in rows_b]
    assert np.allclose(ra, rb, equal_nan=True)
    r = run("rates", p, "--curve", "2,3")
    assert r.exit_code == 0 and "2,3" in r.output


# ---------------------------------------------------------------- bad files


def _bad(tmp_path, name, data):
    q = tmp_path / name
    q.write_bytes(data)
    return q


def _assert_one_line(path, tmp_path, match):
    with pytest.raises(DataError, match=match) as e:
        load(path)
    assert str(path) in str(e.value) and "\n" not in str(e.value)
    for cmd in ("inspect", "rates", "fit"):
        out = tmp_path / f"out-{cmd}"
        args = [cmd, path] + (["--out", out] if cmd == "fit" else [])
        r = run(*args)
        assert r.exit_code == 2, (cmd, r.output)
        assert len(r.output.strip().splitlines()) == 1 and "Traceback" not in r.output
        assert not out.exists()


def test_zero_length(tmp_path):
    _assert_one_line(_bad(tmp_path, "zero.spm", b""), tmp_path, "empty file")


def test_truncated_data(ac, tmp_path):
    p, _ = ac
    raw = p.read_bytes()
    _assert_one_line(_bad(tmp_path, "cut.spm", raw[: len(raw) - 100]), tmp_path, "beyond the end")


def test_truncated_header(ac, tmp_path):
    p, _ = ac
    raw = p.read_bytes()
    _assert_one_line(_bad(tmp_path, "head.spm", raw[:20000]), tmp_path, "truncated")


def test_wrong_offset(ac, tmp_path):
    p, _ = ac
    raw = p.read_bytes().replace(b"\\Data offset: 45056", b"\\Data offset: 1000", 1)
    _assert_one_line(_bad(tmp_path, "off.spm", raw), tmp_path, "inside the header")


def test_header_lies_about_length(ac, tmp_path):
    p, _ = ac
    raw = p.read_bytes().replace(b"\\Data length: 2048", b"\\Data length: 3000", 1)
    _assert_one_line(_bad(tmp_path, "len.spm", raw), tmp_path, "header's lengths are wrong")


def test_missing_z_sensitivity(ac, tmp_path):
    p, _ = ac
    raw = p.read_bytes().replace(b"\\@Sens. Zsens:", b"\\@Sens. Qsens:", 1)
    _assert_one_line(_bad(tmp_path, "zs.spm", raw), tmp_path, "Sens. Zsens")


@settings(deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzz_header_only_data_errors(tmp_path, data):
    """Mutated headers (bytes replaced, lines dropped, truncation): DataError or a result."""
    raw = bytearray(mk.SOURCE.read_bytes())
    end = raw.index(b"\\*File list end")
    n = data.draw(st.integers(0, 8))
    for _ in range(n):
        i = data.draw(st.integers(0, end - 1))
        raw[i] = data.draw(st.integers(0, 255))
    if data.draw(st.booleans()):
        raw = raw[: data.draw(st.integers(0, len(raw)))]
    q = tmp_path / "fuzz.001"
    q.write_bytes(bytes(raw))
    try:
        with open_nanoscope(q) as f:
            f.describe()
            for c in f.channels:
                f.channel(c.name, 0)
    except DataError:
        pass


@settings(deadline=None)
@given(st.binary(max_size=2000))
def test_fuzz_parse_header_random_bytes(blob):
    for prefix in (b"", b"\\*Force file list\r\n"):
        try:
            parse_header(prefix + blob, "x")
        except DataError:
            pass


@settings(deadline=None)
@given(st.text(max_size=200))
def test_fuzz_parse_value(text):
    v = parse_value(text)
    assert v.value is None or math.isfinite(v.value)


def test_zero_deflection_sensitivity_leaves_the_channel_in_volts(tmp_path):
    """`@Sens. DeflSens: V 0 nm/V` gave an all-zero deflection silently: a zero
    sensitivity calibrates nothing, so the channel stays in V and inspect says why."""
    from tapgrowth.io import describe, load

    src = DATA / "BrukerReader_ForceCurve_Sapphire_TAP525.001"
    raw = src.read_bytes()
    line = b"\\@Sens. DeflSens: V 72.76923 nm/V"
    assert line in raw
    f = tmp_path / "zero.001"
    f.write_bytes(raw.replace(line, b"\\@Sens. DeflSens: V 0.000000 nm/V"))
    rows = {r["channel"]: r for r in describe(f)["channels"]}
    defl = rows["Deflection Error"]
    assert defl["unit"] == "V" and "not a sensitivity (zero or not finite)" in defl["note"]
    ok = {r["channel"]: r for r in describe(src)["channels"]}
    assert ok["Deflection Error"]["unit"] == "m"  # the untouched file is calibrated
    with pytest.raises(DataError, match="no amplitude channel"):
        load(f)  # a contact-mode file: still refused for rates, as before
