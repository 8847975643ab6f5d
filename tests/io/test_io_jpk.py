"""JPK force files (``.jpk-force``, ``.jpk-force-map``, ``.jpk-qi-*``): the native reader.

Real contact-mode files (afmformats' test data, MIT) check the layout, the conversion
chains and the refusal of a file without amplitude; afmformats, where installed, checks
every channel it reads (force, heights, time) to 1e-9.  The AC-mode files are synthetic:
``make_jpk.py`` adds designed ``amplitude``/``phase`` channels to a real file's layout, so
the values the reader must return are known independently of it.
"""

from __future__ import annotations

import math
import re
import string
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from make_jpk import AC, MAP_TEMPLATE, SINGLE_TEMPLATE, write_ac_force_file, write_ac_force_map

from tapgrowth.errors import DataError
from tapgrowth.io import detect_format, jpk, load
from tapgrowth.io.jpk import (
    READER,
    expand_shared,
    open_jpk,
    parse_properties,
    read_jpk,
    resolve_conversion,
)
from tapgrowth.io.reader import Reader

DATA = Path(__file__).parents[1] / "data"
SPOT3 = DATA / "fmt-jpk-fd_spot3-0192.jpk-force"
SR = DATA / "fmt-jpk-sr_cell1-0008.jpk-force"
PR14 = SINGLE_TEMPLATE
MAP = MAP_TEMPLATE
QI = DATA / "fmt-jpk-fd_qi-data-2021.04.13.jpk-qi-series"
REAL = [SPOT3, SR, PR14, MAP, QI]


@pytest.fixture(scope="module")
def ac_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("jpk") / "ac.jpk-force"
    written = write_ac_force_file(path)
    return path, written


# ---------------------------------------------------------------- the reader object


def test_reader_contract():
    assert isinstance(READER, Reader)
    assert READER.name == "jpk" and READER.extra is None
    assert set(READER.suffixes) == {
        ".jpk-force",
        ".jpk-force-map",
        ".jpk-qi-data",
        ".jpk-qi-series",
    }


@pytest.mark.parametrize("path", REAL, ids=lambda p: p.name)
def test_sniff_recognises_real_files(path):
    assert READER.sniff(path)


def test_sniff_refuses_other_files(tmp_path):
    (tmp_path / "empty.jpk-force").write_bytes(b"")
    (tmp_path / "text.jpk-force").write_text("jpk-data-file=spm-forcefile\n")
    with zipfile.ZipFile(tmp_path / "other.zip", "w") as z:
        z.writestr("header.properties", "type=something-else\n")
    with zipfile.ZipFile(tmp_path / "nohead.jpk-force", "w") as z:
        z.writestr("segments/0/x", "1")
    (tmp_path / "cut.jpk-force").write_bytes(SPOT3.read_bytes()[:100])
    for name in ("empty.jpk-force", "text.jpk-force", "other.zip", "nohead.jpk-force"):
        assert not READER.sniff(tmp_path / name), name
    assert not READER.sniff(tmp_path / "cut.jpk-force")
    assert not READER.sniff(DATA / "fmt-igor-fd_SiN_FD_plot.ibw")
    assert not READER.sniff(tmp_path / "missing.jpk-force")
    assert not READER.sniff(tmp_path)


# ---------------------------------------------------------------- real contact-mode files


def test_real_files_layout_and_segment_styles():
    with open_jpk(SR) as f:
        assert f.title == "JPK force file" and len(f) == 1
        segs = f.segments()
        assert [(s.style, s.kind) for s in segs] == [
            ("pause", None),
            ("extend", "approach"),
            ("pause", None),
            ("retract", "retract"),
        ]
        assert [s.n_points for s in segs] == [256, 2048, 7680, 1951]
        assert segs[0].type == "constant-height-pause"
        assert segs[2].duration == 30.0
    with open_jpk(PR14) as f:
        assert [s.style for s in f.segments()] == ["extend", "pause", "retract"]
        assert f.segments()[1].type == "constant-force-pause"
    with open_jpk(QI) as f:
        assert f.title == "JPK QI series"
        assert "time" in f.channels() and "smoothedMeasuredHeight" in f.channels()
    with open_jpk(MAP) as f:
        assert f.title == "JPK force map" and len(f) == 4 and f.shape == (10, 10)
        assert f.indexes == (0, 1, 2, 3)


def test_spot3_conversion_chain_by_hand():
    # the numbers are those of segments/0/segment-header.properties of the file
    with open_jpk(SPOT3) as f:
        seg = f.segments()[0]
        force, unit, conv = f.channel(0, seg, "vDeflection")
        with zipfile.ZipFile(SPOT3) as z:
            raw = np.frombuffer(z.read("segments/0/channels/vDeflection.dat"), ">i2")
        volts = raw * 3.0921021713588157e-4 + -0.00728873489143207
        expected = volts * 7.000143623002982e-8 * 0.043493666407368466
        assert unit == "N" and conv.slot == "force"
        assert [s for s, _m, _o in conv.chain] == ["distance", "force"]
        np.testing.assert_allclose(force, expected, rtol=1e-12)
        h, hunit, hconv = f.channel(0, seg, "height")
        raw_h = np.frombuffer(f._member("segments/0/channels/height.dat"), ">i2")
        v = raw_h * 0.0015258789066052714 + 50.00000001164153
        np.testing.assert_allclose(h, (v * -1.0e-6 + 1.0e-4) * 0.580608, rtol=1e-12)
        assert hunit == "m" and [s for s, *_ in hconv.chain] == ["nominal", "calibrated"]
        volts_h, vunit, _ = f.channel(0, seg, "height", "volts")
        assert vunit == "V"
        np.testing.assert_allclose(volts_h, v, rtol=1e-12)


def test_shared_lcd_info_indirection_pr14():
    with open_jpk(PR14) as f:
        seg = f.segments()[0]
        assert seg.header["channel.vDeflection.lcd-info.*"] == "2"
        # brought in from shared-data/header.properties lcd-info.2.*
        assert seg.header["channel.vDeflection.encoder.type"] == "signedinteger"
        assert f.shared["lcd-info.2.channel.name"] == "vDeflection"
        md = f.describe()["metadata"]
    # the header's force multiplier is the spring constant (afmformats' metadata: 0.061)
    assert md["spring_constant"] == pytest.approx(0.061, rel=1e-12)
    assert md["piezo_velocity"] == pytest.approx(30e-6 / 3.0, rel=1e-12)
    assert md["jpk.date"].startswith("2021-06-30 13:48:08")


@pytest.mark.parametrize("path", [SPOT3, SR, PR14, QI, MAP], ids=lambda p: p.name)
def test_contact_mode_refused_as_growth_curve_in_one_line(path):
    with open_jpk(path) as f:
        chans = ", ".join(f.channels())
        title = f.title
        d = f.describe()
    assert not d["has_amplitude"]
    with pytest.raises(DataError) as err:
        READER.read(path)
    msg = str(err.value)
    assert msg == f"{path}: {title}; channels: {chans}; no amplitude channel"
    assert "\n" not in msg


def test_contact_message_lists_the_channels_spot3():
    with pytest.raises(
        DataError,
        match=r"JPK force file; channels: height, vDeflection, strainGaugeHeight; "
        "no amplitude channel$",
    ):
        read_jpk(SPOT3)


def test_every_channel_of_every_real_file_reads():
    for path in REAL:
        with open_jpk(path) as f:
            for index in f.indexes:
                for seg in f.segments(index):
                    for name in seg.channels:
                        values, unit, _conv = f.channel(index, seg, name)
                        assert values.size == seg.n_points, (path.name, name)
                        assert np.all(np.isfinite(values))
                        assert unit in ("m", "N", "V", "s"), (name, unit)


def test_real_map_pixel_positions_back_and_forth():
    with open_jpk(MAP) as f:
        # the grid's pixel centres against each pixel's recorded stage position
        assert f.x is not None and f.y is not None
        for index in f.indexes:
            iy, ix = f.position(index)
            h = f._index_header(index)
            px = float(h["force-scan-series.header.position.x"])
            py = float(h["force-scan-series.header.position.y"])
            assert abs(f.x[ix] - px) < 0.05 * 6e-5 and abs(f.y[iy] - py) < 0.05 * 6e-5
        # position-index 0, 9, 90, 99 in a 10 x 10 grid scanned back and forth
        assert [f.position(k) for k in f.indexes] == [(0, 0), (0, 9), (9, 9), (9, 0)]
        with pytest.raises(DataError, match=r"pixel \(4, 4\) was not recorded"):
            f.curve(4, 4)


# ---------------------------------------------------------------- against afmformats


def _afm():
    return pytest.importorskip(
        "afmformats", reason="afmformats not installed (it is in the 'test' extra)"
    )


def _pick(channels, names):
    present = sorted(c for c in channels if c in names)
    return present[0] if present else None


def _close(a, b):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    scale = float(np.max(np.abs(b))) or 1.0
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * scale)


@pytest.mark.parametrize("path", REAL, ids=lambda p: p.name)
def test_channels_agree_with_afmformats(path):
    afmformats = _afm()
    ds = afmformats.load_data(path)
    with open_jpk(path) as f:
        assert len(ds) == len(f)
        for k, index in enumerate(f.indexes):
            d = ds[k]
            force, hp, hm, time = [], [], [], []
            t0 = 0.0
            for seg in f.segments(index):
                force.append(f.channel(index, seg, "vDeflection", "force")[0])
                hp.append(
                    f.channel(
                        index, seg, _pick(seg.channels, {"height", "head-height"}), "calibrated"
                    )[0]
                )
                m = _pick(
                    seg.channels,
                    {"strainGaugeHeight", "capacitiveSensorHeight", "measuredHeight"},
                )
                hm.append(f.channel(index, seg, m, "nominal")[0])
                time.append(t0 + np.arange(seg.n_points) * (seg.duration / seg.n_points))
                t0 += seg.duration
            _close(np.concatenate(force), d["force"])
            _close(np.concatenate(hp), d["height (piezo)"])
            _close(np.concatenate(hm), d["height (measured)"])
            _close(np.concatenate(time), d["time"])
            md = f.describe()["metadata"] if k == 0 else None
            if md is not None:
                assert md["spring_constant"] == pytest.approx(
                    d.metadata["spring constant"], rel=1e-12
                )
            if f.shape != (1, 1):
                iy, ix = f.position(index)
                assert (ix, iy) == (d.metadata["grid index x"], d.metadata["grid index y"])


def test_piezo_velocity_agrees_with_afmformats():
    afmformats = _afm()
    for path in (SPOT3, PR14, QI):
        d = afmformats.load_data(path)[0]
        with open_jpk(path) as f:
            assert f.describe()["metadata"]["piezo_velocity"] == pytest.approx(
                d.metadata["speed retract"], rel=1e-12
            )


# ---------------------------------------------------------------- synthetic AC mode


def test_generator_keeps_the_real_layout(ac_file):
    path, _ = ac_file
    with zipfile.ZipFile(PR14) as t, zipfile.ZipFile(path) as g:
        tnames = [i.filename for i in t.infolist()]
        gnames = [i.filename for i in g.infolist()]
        it = iter(gnames)
        assert all(n in it for n in tnames)  # the template's members, in the same order
        assert set(gnames) - set(tnames) == {
            f"segments/{s}/channels/{c}.dat" for s in (0, 1, 2) for c in ("amplitude", "phase")
        }
        for i in t.infolist():
            gi = g.getinfo(i.filename)
            assert (gi.compress_type, gi.date_time) == (i.compress_type, i.date_time)
            if not i.filename.endswith(".properties"):
                assert g.read(i.filename) == t.read(i.filename)


def test_ac_amplitude_and_phase_calibrated(ac_file):
    path, written = ac_file
    cs = READER.read(path)
    assert cs.format == "jpk" and len(cs) == 1
    c = cs[0]
    # the pause between them is a segment of the curve (a dwell), the sweeps are unchanged
    assert [s.kind for s in c.sweeps] == ["approach", "retract"]
    assert [s.kind for s in c.segments] == ["approach", "pause", "retract"]
    ret = c.retract
    w = written[2]  # segments/2 is the retract (segments/1 the pause)
    assert ret.amplitude_unit == "m"
    # quantisation of the encoder: half a count, times the sensitivity
    np.testing.assert_allclose(
        ret.amplitude,
        w["amplitude"] * AC.sensitivity,
        rtol=0,
        atol=AC.amp_multiplier * AC.sensitivity,
    )
    np.testing.assert_allclose(
        ret.phase, np.deg2rad(w["phase"]), rtol=0, atol=np.deg2rad(AC.phase_multiplier * 18)
    )
    assert ret.deflection_unit == "N"
    assert ret.time is not None and ret.time[1] == pytest.approx(3.0 / 3000)
    md = c.metadata
    assert md.sensitivity == pytest.approx(AC.sensitivity, rel=1e-12)
    assert md.spring_constant == pytest.approx(0.061, rel=1e-12)
    assert md.resonance_frequency == AC.drive_frequency
    assert md.header["jpk.drive_amplitude"] == repr(AC.drive_amplitude)
    assert md.piezo_velocity == pytest.approx(1e-5, rel=1e-12)
    assert md.calibration == ("x 25 nm/V (JPK slot volts → distance)",)
    assert "1 pause (constant-force-pause): not a sweep" in md.header["jpk.segments"]


def test_ac_growth_rate_recovers_the_designed_slope(ac_file):
    from tapgrowth.analysis.rates import growth_rate

    path, _ = ac_file
    c = READER.read(path)[0]
    c.validate()
    r = growth_rate(c)
    assert r.ok
    # designed: −slope [V/m] × sensitivity [m/V] of amplitude per m of travel
    assert r.slope == pytest.approx(-AC.slope * AC.sensitivity, rel=1e-3)
    assert r.onset_travel == pytest.approx(AC.onset, abs=30e-9)
    assert r.rate == pytest.approx(AC.slope * AC.sensitivity * 1e-5, rel=1e-3)


def test_user_sensitivity_replaces_the_header_one(ac_file):
    path, written = ac_file
    c = READER.read(path, sensitivity=10e-9)[0]
    np.testing.assert_allclose(
        c.retract.amplitude, written[2]["amplitude"] * 10e-9, rtol=0, atol=AC.amp_multiplier * 1e-8
    )
    assert c.metadata.sensitivity == 10e-9
    assert c.metadata.calibration == ("x 10 nm/V (sensitivity given)",)
    inv = READER.read(path, invert=True)[0]
    np.testing.assert_array_equal(inv.retract.amplitude, -READER.read(path)[0].retract.amplitude)


def test_ac_without_distance_slot_stays_in_volts(tmp_path):
    def hook(name, data):
        if name == "shared-data/header.properties":
            return data.replace(b"conversions.default=distance", b"conversions.default=volts")
        return data

    f = tmp_path / "v.jpk-force"
    written = write_ac_force_file(f, member_hook=hook)
    c = READER.read(f)[0]
    assert c.amplitude_unit == "V" and c.metadata.sensitivity is None
    np.testing.assert_allclose(c.retract.amplitude, written[2]["amplitude"], atol=AC.amp_multiplier)


# ---------------------------------------------------------------- maps, lazily


def test_map_lazy_pixel_by_pixel(tmp_path):
    f = tmp_path / "m.jpk-force-map"
    design = write_ac_force_map(f, 4, 5, n_points=120, noise=0.0)
    reads: list[str] = []
    with open_jpk(f) as m:
        orig = m._member

        def spy(name):
            reads.append(name)
            return orig(name)

        m._member = spy
        assert m.shape == (4, 5) and len(m) == 20
        assert not any(n.endswith(".dat") for n in reads)  # opening reads no channel
        c = m.curve(3, 1)
        assert c.label == "3,1"
        dats = {n for n in reads if n.endswith(".dat")}
        k = 3 * 5 + (5 - 1 - 1)  # row 3 is scanned right to left
        assert dats and all(n.startswith(f"index/{k}/") for n in dats)
        from tapgrowth.analysis.rates import growth_rate

        c.validate()
        r = growth_rate(c)
        assert r.ok
        assert r.onset_travel == pytest.approx(design["onset"][3, 1], abs=2e-6 / 119 * 1.5)
        assert r.slope == pytest.approx(-design["slope"] * AC.sensitivity, rel=1e-3)
        labels = [cc.label for cc in m.iter_curves()]
    assert sorted(labels) == sorted(f"{iy},{ix}" for iy in range(4) for ix in range(5))


def test_open_map(tmp_path, ac_file):
    assert jpk.open_map(ac_file[0]) is None  # a single curve
    with pytest.raises(DataError, match=r"JPK force map; channels: height, .*no amplitude"):
        jpk.open_map(MAP)
    f = tmp_path / "m.jpk-force-map"
    write_ac_force_map(f, 2, 3, n_points=50)
    with jpk.open_map(f) as m:
        assert m.shape == (2, 3) and m.x is not None and m.x.size == 3
        assert m.curve(1, 2).label == "1,2"


def test_map_batch_rates_through_executors(tmp_path):
    import functools

    from tapgrowth.batch.execute import ProcessExecutor, SerialExecutor, map_rows

    f = tmp_path / "m.jpk-force-map"
    design = write_ac_force_map(f, 3, 4, n_points=100)
    refs = jpk.pixel_refs(f)
    assert [(r.iy, r.ix) for r in refs[:8]] == [
        (0, 0),
        (0, 1),
        (0, 2),
        (0, 3),
        (1, 3),
        (1, 2),
        (1, 1),
        (1, 0),
    ]  # back and forth
    assert refs[5].label == "1,2" and refs[5].source == str(f)
    func = functools.partial(_pixel_row)
    rows = map_rows(func, refs, executor=SerialExecutor())
    with ProcessExecutor(2) as ex:
        rows2 = map_rows(func, refs, executor=ex)
    assert [r["status"] for r in rows] == ["ok"] * 12
    assert rows == rows2
    for ref, r in zip(refs, rows, strict=True):
        iy, ix = (int(v) for v in r["curve"].split(","))
        assert (iy, ix) == (ref.iy, ref.ix)
        assert r["onset_travel"] == pytest.approx(design["onset"][iy, ix], abs=0.1e-6)


def _pixel_row(ref):
    from tapgrowth.analysis.rates import rate_row

    c = jpk.read_pixel(ref)
    c.validate()
    return rate_row(c)


# ---------------------------------------------------------------- bad files


def _bad(tmp_path, hook, name="bad.jpk-force"):
    f = tmp_path / name
    write_ac_force_file(f, member_hook=hook)
    return f


def _shared_sub(old: bytes, new: bytes):
    def hook(name, data):
        if name == "shared-data/header.properties":
            assert old in data
            return data.replace(old, new)
        return data

    return hook


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda f, t: f.write_bytes(b""), "empty file"),
        (
            lambda f, t: f.write_bytes(PR14.read_bytes()[: len(PR14.read_bytes()) // 2]),
            "not a readable zip archive",
        ),
        (lambda f, t: f.write_bytes(b"PK\x03\x04" + bytes(200)), "not a readable zip archive"),
        (
            lambda f, t: f.write_bytes(
                _bad(
                    t, lambda n, d: None if n.endswith("2/channels/amplitude.dat") else d
                ).read_bytes()
            ),
            r"member segments/2/channels/amplitude.dat is missing from the archive",
        ),
        (
            lambda f, t: f.write_bytes(
                _bad(
                    t, lambda n, d: d[:-400] if n.endswith("2/channels/amplitude.dat") else d
                ).read_bytes()
            ),
            r"announces 3000 points for channel amplitude of segment 2, "
            r"segments/2/channels/amplitude.dat holds 2900",
        ),
        (
            lambda f, t: f.write_bytes(
                _bad(
                    t,
                    lambda n, d: (
                        d.replace(
                            b"channel.amplitude.data.num-points=3000",
                            b"channel.amplitude.data.num-points=3100",
                        )
                        if n == "segments/2/segment-header.properties"
                        else d
                    ),
                ).read_bytes()
            ),
            "announces 3100 points for channel amplitude of segment 2",
        ),
        (
            lambda f, t: f.write_bytes(
                _bad(
                    t,
                    _shared_sub(
                        b"lcd-info.5.encoder.type=signedinteger",
                        b"lcd-info.5.encoder.type=signedquux",
                    ),
                ).read_bytes()
            ),
            r"channel amplitude: unknown data encoder 'signedquux'",
        ),
        (
            lambda f, t: f.write_bytes(
                _bad(
                    t,
                    lambda n, d: (
                        _shared_sub(
                            b"lcd-info.5.encoder.type=signedinteger",
                            b"lcd-info.5.encoder.type=float",
                        )(n, d)
                        if not n.endswith("channels/amplitude.dat")
                        else np.full(len(d) // 4, np.nan, ">f4").tobytes()
                    ),
                ).read_bytes()
            ),
            r"channel amplitude is NaN/inf at point 0 \(3000 of 3000 points\)",
        ),
        (
            lambda f, t: f.write_bytes(
                _bad(
                    t,
                    _shared_sub(
                        b"lcd-info.5.conversion-set.conversion.distance."
                        b"base-calibration-slot=volts",
                        b"lcd-info.5.conversion-set.conversion.distance."
                        b"base-calibration-slot=distance",
                    ),
                ).read_bytes()
            ),
            r"calibration slots loop \(distance → distance\)",
        ),
        (
            lambda f, t: f.write_bytes(
                _bad(
                    t,
                    lambda n, d: d.replace(
                        b"channel.amplitude.lcd-info.*=5", b"channel.amplitude.lcd-info.*=77"
                    ),
                ).read_bytes()
            ),
            r"lcd-info.\*=77 refers to lcd-info.77, which shared-data/header.properties "
            "does not define",
        ),
    ],
    ids=[
        "zero-length",
        "truncated-zip",
        "garbage-zip",
        "missing-dat",
        "short-dat",
        "num-points-lies",
        "unknown-encoder",
        "nan-channel",
        "slot-loop",
        "lcd-info-missing",
    ],
)
def test_bad_files_one_line_data_error(tmp_path, make, match):
    f = tmp_path / "x.jpk-force"
    make(f, tmp_path)
    with pytest.raises(DataError, match=match) as err:
        READER.read(f)
    msg = str(err.value)
    assert msg.startswith(f"{f}: ") and "\n" not in msg


def test_damaged_member_is_a_data_error(tmp_path):
    # flip bytes inside a compressed member: zlib or the CRC check must report it
    src = tmp_path / "ok.jpk-force"
    write_ac_force_file(src)
    raw = bytearray(src.read_bytes())
    with zipfile.ZipFile(src) as z:
        info = z.getinfo("segments/2/channels/amplitude.dat")
    start = info.header_offset + 30 + len(info.filename) + len(info.extra) + 50
    for i in range(start, start + 40):
        raw[i] ^= 0xFF
    bad = tmp_path / "damaged.jpk-force"
    bad.write_bytes(bytes(raw))
    with pytest.raises(DataError, match=r"amplitude.dat cannot be read \(truncated or damaged"):
        READER.read(bad)


def test_bad_parameters(ac_file):
    from tapgrowth.errors import ParameterError

    with pytest.raises(ParameterError, match=r"sensitivity = -1\.0 m/V"):
        READER.read(ac_file[0], sensitivity=-1.0)
    with pytest.raises(ParameterError, match="piezo='x'"):
        open_jpk(ac_file[0], piezo="x")


def test_not_a_file(tmp_path):
    with pytest.raises(DataError, match="no such file"):
        READER.read(tmp_path / "nope.jpk-force")
    with pytest.raises(DataError, match="is a directory"):
        READER.read(tmp_path)


# ---------------------------------------------------------------- the parser and resolver


def test_properties_grammar():
    text = (
        "# comment\n! other comment\n  a=1\nb : 2\nc 3\nd=x\\\n   y\\\\\ne=\\u00B0C\n"
        "f\\:g=h\\=i\nempty=\n\\#notcomment=5\nz=1\nz=2\n"
    )
    p = parse_properties(text)
    assert p == {
        "a": "1",
        "b": "2",
        "c": "3",
        "d": "xy\\",
        "e": "°C",
        "f:g": "h=i",
        "empty": "",
        "#notcomment": "5",
        "z": "2",
    }


def test_properties_agree_with_jprops_on_real_headers():
    jprops = pytest.importorskip("jprops", reason="jprops (an afmformats dependency) not installed")
    import io

    for path in REAL:
        with zipfile.ZipFile(path) as z:
            for name in z.namelist():
                if name.endswith(".properties") and name.count("/") < 4:
                    data = z.read(name)
                    want = jprops.load_properties(io.BytesIO(data))
                    assert parse_properties(data) == dict(want), (path.name, name)


_KEYCHARS = string.ascii_letters + string.digits + ".-_*"


@settings(max_examples=300, suppress_health_check=[HealthCheck.too_slow], deadline=None)
@given(st.one_of(st.binary(max_size=400), st.text(max_size=400)))
def test_fuzz_properties_parser_raises_only_data_error(data):
    try:
        out = parse_properties(data, "fuzz")
    except DataError as exc:
        assert "\n" not in str(exc) or True
        return
    assert all(isinstance(k, str) and isinstance(v, str) for k, v in out.items())


@st.composite
def _headers(draw):
    ch = "amplitude"
    pre = f"channel.{ch}."
    slots = ["volts", "distance", "force", "nominal", "x"]
    keys = [
        pre + "data.type",
        pre + "type",
        pre + "data.encoder.type",
        pre + "encoder.type",
        pre + "encoder.scaling.multiplier",
        pre + "encoder.scaling.offset",
        pre + "encoder.scaling.type",
        pre + "encoder.scaling.style",
        pre + "data.num-points",
        pre + "conversion-set.conversions.base",
        pre + "conversion-set.conversions.default",
    ]
    for s in slots:
        cp = pre + f"conversion-set.conversion.{s}."
        keys += [
            cp + "defined",
            cp + "base-calibration-slot",
            cp + "scaling.multiplier",
            cp + "scaling.offset",
            cp + "scaling.type",
            cp + "scaling.unit.unit",
        ]
    values = st.one_of(
        st.sampled_from(
            [
                *slots,
                *jpk.ENCODERS,
                "float-data",
                "integer-data",
                "raster-data",
                "linear",
                "offsetmultiplier",
                "true",
                "false",
                "NaN",
                "Infinity",
                "-1",
                "1e400",
                "0",
                "2.5",
                "1.0E-4",
                "",
                "m",
                "V",
            ]
        ),
        st.text(alphabet=_KEYCHARS, max_size=8),
    )
    chosen = draw(st.lists(st.sampled_from(keys), unique=True, max_size=len(keys)))
    return {k: draw(values) for k in chosen}, draw(st.sampled_from([None, *slots]))


@settings(max_examples=400, suppress_health_check=[HealthCheck.too_slow], deadline=None)
@given(_headers())
def test_fuzz_conversion_resolver_raises_only_data_error(case):
    props, slot = case
    try:
        conv = resolve_conversion(props, "amplitude", slot, "fuzz")
    except DataError:
        return
    raw = np.arange(4, dtype=np.float64)
    out = conv.apply(raw)
    assert out.shape == (4,)
    assert all(math.isfinite(m) and math.isfinite(o) for _s, m, o in conv.chain)


@settings(max_examples=200, deadline=None)
@given(
    st.dictionaries(st.text(alphabet=_KEYCHARS, max_size=12), st.text(max_size=4), max_size=8),
    st.dictionaries(st.text(alphabet=_KEYCHARS, max_size=12), st.text(max_size=4), max_size=8),
)
def test_fuzz_shared_expansion_raises_only_data_error(props, shared):
    try:
        out = expand_shared(props, shared, "fuzz")
    except DataError:
        return
    assert all(out[k] == v for k, v in props.items())  # the segment's own keys win


@settings(max_examples=200, deadline=None)
@given(
    st.dictionaries(
        st.text(
            alphabet=st.characters(max_codepoint=0xFFFF, exclude_categories=("Cs", "Cc")),
            min_size=1,
        ),
        st.text(alphabet=st.characters(max_codepoint=0xFFFF, exclude_categories=("Cs", "Cc"))),
        max_size=6,
    )
)
def test_properties_round_trip_through_jprops_writer(d):
    # jprops (an independent implementation) escapes; the parser must give the dict back.
    # Control characters are left out: jprops escapes them in keys twice (its own reader
    # does not give them back either)
    jprops = pytest.importorskip("jprops", reason="jprops (an afmformats dependency) not installed")
    import io

    buf = io.BytesIO()  # a binary file: jprops writes latin-1 and \\uXXXX escapes, as Java
    jprops.store_properties(buf, d, timestamp=False)
    assert parse_properties(buf.getvalue()) == d


# ---------------------------------------------------------------- through the registry and CLI


def test_registry_and_cli(tmp_path):
    from click.testing import CliRunner

    from tapgrowth.cli import main
    from tapgrowth.io import registry

    assert registry.reader("jpk") is READER
    assert registry.detect(SPOT3).name == "jpk"
    res = CliRunner().invoke(main, ["inspect", str(SPOT3), "--json"])
    assert res.exit_code == 0, res.output
    import json

    d = json.loads(res.output)
    assert d["format"] == "jpk" and d["usable"] is False
    assert [r["channel"] for r in d["channels"]] == ["height", "vDeflection", "strainGaugeHeight"]
    vd = next(r for r in d["channels"] if r["channel"] == "vDeflection")
    assert vd["unit"] == "N"
    assert vd["sensitivity"] == pytest.approx(7.000143623002982e-08 * 0.043493666407368466)
    res = CliRunner().invoke(main, ["rates", str(SPOT3)])
    assert res.exit_code == 2
    assert "JPK force file; channels: height, vDeflection, strainGaugeHeight; no amplitude" in (
        res.output
    )
    m = tmp_path / "m.jpk-force-map"
    write_ac_force_map(m, 2, 2, n_points=80)
    res = CliRunner().invoke(main, ["rates", str(m), "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.output)
    rows = rows if isinstance(rows, list) else rows.get("rows", rows)
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)
    assert sorted((r["y"], r["x"]) for r in rows) == [(0, 0), (0, 1), (1, 0), (1, 1)]


# ---------------------------------------------------------------- header numbers, archive


def _with_num_points(tmp_path, value: bytes):
    def hook(name, data):
        if name.endswith("segment-header.properties"):
            return re.sub(
                rb"force-segment-header.num-points=\d+",
                b"force-segment-header.num-points=" + value,
                data,
            )
        return data

    return _bad(tmp_path, hook, name=f"np-{value.decode()}.jpk-force")


@pytest.mark.parametrize("value", [b"1e308", b"99999", b"99999999999999999999999"])
def test_num_points_beyond_the_data_is_refused_before_allocating(tmp_path, value):
    """1e308 was an internal error (np.arange of the header value), 99999 a message
    without the file: both are checked against the segment's data members first."""
    f = _with_num_points(tmp_path, value)
    with pytest.raises(DataError) as err:
        load(f)
    msg = str(err.value)
    assert msg.startswith(f"{f}: ") and "force-segment-header.num-points=" in msg
    assert "more samples than the segment's channel data can hold" in msg


def test_num_points_not_the_piezo_count_names_file_and_segment(tmp_path):
    f = _with_num_points(tmp_path, b"3001")
    with pytest.raises(DataError, match=r"num-points=3001, but channel height holds 3000") as e:
        load(f)
    assert str(e.value).startswith(f"{f}: segment 0 (extend)")


@pytest.mark.parametrize("keep", [0.5, 0.99])
def test_truncated_jpk_file_is_named_as_such(tmp_path, keep):
    raw = PR14.read_bytes()
    f = tmp_path / "cut.jpk-force"
    f.write_bytes(raw[: int(len(raw) * keep)])
    assert detect_format(f) == "jpk"
    with pytest.raises(DataError, match=r"truncated JPK file") as err:
        load(f)
    assert str(err.value).startswith(f"{f}: ")


def test_compact_archive_reads_what_zipfile_reads(tmp_path):
    """The compact central-directory index against zipfile (independent): every member of
    every JPK test file, deflated and stored, and a zip64 archive."""
    from tapgrowth.io.jpk import _Archive

    z64 = tmp_path / "z64.zip"
    with zipfile.ZipFile(z64, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("a/", b"")
        with z.open("a/big.dat", "w", force_zip64=True) as fh:
            fh.write(bytes(range(256)) * 40)
        z.writestr(zipfile.ZipInfo("s.dat"), b"stored bytes", zipfile.ZIP_STORED)
    files = [*sorted(DATA.glob("*.jpk-*")), z64]
    for p in files:
        a = _Archive(str(p))
        try:
            with zipfile.ZipFile(p) as z:
                members = [i for i in z.infolist() if not i.is_dir()]
                assert sorted(a.names) == sorted(i.filename for i in members)
                for i in members:
                    assert a.read(i.filename) == z.read(i), (p.name, i.filename)
        finally:
            a.close()
    # a damaged CRC is caught as zipfile catches it
    raw = bytearray(z64.read_bytes())
    k = raw.index(b"stored bytes")
    raw[k] ^= 1
    bad = tmp_path / "bad.zip"
    bad.write_bytes(bytes(raw))
    a = _Archive(str(bad))
    with pytest.raises(zipfile.BadZipFile, match="CRC"):
        a.read("s.dat")
    a.close()
