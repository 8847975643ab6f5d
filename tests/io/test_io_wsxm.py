"""WSxM .curves reader on the real file pair (expectations read by hand from the headers)."""

from __future__ import annotations

import shutil
import struct
from pathlib import Path

import numpy as np
import pytest

from tapgrowth.errors import DataError
from tapgrowth.io import detect_format, load
from tapgrowth.io.wsxm import read_wsxm_channel

DATA = Path(__file__).parents[1] / "data" / "wsxm_dynamic"
AMP = DATA / "WSxM1DReader_spectrocurve_0001_Amplitude.f.curves"
NF = DATA / "WSxM1DReader_spectrocurve_0001_Normalforce.f.curves"


@pytest.fixture(scope="module")
def cs():
    return load(AMP)


def test_format_detected():
    assert detect_format(AMP) == "wsxm"


def test_structure_from_header(cs):
    # "Number of Curves in this serie: 5", "Number of points: 512", "Number of lines: 2"
    assert len(cs) == 5
    assert [c.label for c in cs] == ["1", "2", "3", "4", "5"]
    for c in cs:
        assert [s.kind for s in c.segments] == ["approach", "retract"]  # First Forward: Yes
        for s in c.segments:
            assert s.n_points == 512
            assert set(s.channels()) == {"piezo", "amplitude", "time", "deflection"}


def test_piezo_range_and_order(cs):
    app, ret = cs[0].segments
    # Z from -10 to 15 nm; the retract runs backwards in time
    assert app.piezo[0] == pytest.approx(-10e-9) and app.piezo[-1] == pytest.approx(15e-9)
    assert ret.piezo[0] == pytest.approx(15e-9) and ret.piezo[-1] == pytest.approx(-10e-9)
    assert np.all(np.diff(app.piezo) > 0) and np.all(np.diff(ret.piezo) < 0)


def test_metadata_from_header(cs):
    md = cs[0].metadata
    assert md.resonance_frequency == pytest.approx(89704.6)
    assert md.quality_factor == pytest.approx(201.854)
    assert md.spring_constant == pytest.approx(5.33904)
    assert md.set_point == pytest.approx(-3.5) and md.set_point_unit == "V"
    # "Forward plot total time: 3993 ms" for 25 nm over 512 points (511 steps of 3.993 s/512)
    assert md.piezo_velocity == pytest.approx(25e-9 / (511 * 3.993 / 512), rel=1e-6)
    assert cs[0].segments[0].time[-1] == pytest.approx(3.993 * 511 / 512)


def test_first_raw_values_match_the_bytes(cs):
    raw = AMP.read_bytes()
    pos = raw.index(b"FZ curve file")
    size = int(raw[pos : pos + 80].split(b"Image header size:")[1].split(b"\r")[0])
    x0, y0 = struct.unpack("<2d", raw[pos + size : pos + size + 16])
    assert x0 == -10.0
    app = cs[0].segments[0]
    # stored negative; the reader inverts the sign and says so
    assert y0 < 0
    assert app.amplitude[0] == pytest.approx(-y0)
    assert app.amplitude_unit == "V"
    assert any("sign inverted" in n for n in cs[0].metadata.calibration)


def test_amplitude_physics(cs):
    for c in cs:
        app, ret = c.segments
        # far from the surface the free amplitude (about 2.9-3.5 V), near it zero (contact)
        assert 2.5 < np.median(app.amplitude[:50]) < 3.7
        assert abs(np.median(app.amplitude[-50:])) < 0.02
        assert abs(np.median(ret.amplitude[:50])) < 0.02
        assert 2.5 < np.median(ret.amplitude[-10:]) < 3.7


def test_invert_forced_off():
    c = load(AMP, invert=False)[0]
    assert np.median(c.segments[0].amplitude[:50]) < 0
    assert c.metadata.calibration == ()


def test_calibration_v_to_m():
    cs = load(AMP, sensitivity=10e-9)  # 10 nm/V
    app = cs[0].segments[0]
    assert app.amplitude_unit == "m"
    assert 25e-9 < np.median(app.amplitude[:50]) < 37e-9
    assert cs[0].metadata.sensitivity == 10e-9
    assert cs[0].metadata.calibration[-1] == "x 10 nm/V"


def test_deflection_merged_from_sibling(cs):
    nf = read_wsxm_channel(NF)
    assert nf["channel"] == "Normal force" and nf["unit"] == "V"
    app = cs[0].segments[0]
    np.testing.assert_array_equal(app.deflection, nf["curves"][0]["lines"][0][1])


def test_no_amplitude_channel_lists_channels(tmp_path):
    f = tmp_path / NF.name
    shutil.copy(NF, f)
    with pytest.raises(DataError, match=r"no amplitude channel; channels found: Normal force"):
        load(f)


def test_truncated_file(tmp_path):
    f = tmp_path / "cut_0001_Amplitude.f.curves"
    f.write_bytes(AMP.read_bytes()[:150_000])
    with pytest.raises(DataError, match="truncated"):
        load(f)


def test_against_scifireaders(cs):
    """Independent reader of the same format (optional extra)."""
    pytest.importorskip("SciFiReaders", reason="SciFiReaders not installed (optional)")
    from SciFiReaders.readers.microscopy.spm.afm.wsxm import WSxMFuncs

    d, label = WSxMFuncs._wsxm_readcurves(AMP)
    assert label == "Amplitude"
    for c in cs:
        ref = d[label]["curves"][int(c.label)]["data"]
        app, ret = c.segments
        np.testing.assert_allclose(app.piezo, ref["approach"]["x"] * 1e-9)
        np.testing.assert_allclose(app.amplitude, -ref["approach"]["y"])
        np.testing.assert_allclose(ret.amplitude[::-1], -ref["retract"]["y"])
