"""CSV/TSV reader: header spellings, units, segments, and every kind of bad input."""

from __future__ import annotations

import numpy as np
import pytest

from tapgrowth.errors import DataError
from tapgrowth.io import load
from tapgrowth.io.tabular import parse_column_header


@pytest.mark.parametrize(
    ("header", "role", "scale", "si"),
    [
        ("z [nm]", "piezo", 1e-9, "m"),
        ("Z (nm)", "piezo", 1e-9, "m"),
        ("z_nm", "piezo", 1e-9, "m"),
        ("z/nm", "piezo", 1e-9, "m"),
        ("Piezo displacement [um]", "piezo", 1e-6, "m"),
        ("z", "piezo", 1.0, "m"),  # bare name: SI
        ("amplitude_nm", "amplitude", 1e-9, "m"),
        ("Amplitude (V)", "amplitude", 1.0, "V"),
        ("Amplitude [mV]", "amplitude", 1e-3, "V"),
        ("amplitude", "amplitude", 1.0, "m"),
        ("time [ms]", "time", 1e-3, "s"),
        ("t (us)", "time", 1e-6, "s"),
        ("Phase [deg]", "phase", np.pi / 180, "rad"),
        ("Deflection (nm)", "deflection", 1e-9, "m"),
        ("Normal force [nN]", "deflection", 1e-9, "N"),
        ("temperature [K]", None, 1.0, ""),
    ],
)
def test_header_spellings(header, role, scale, si):
    spec = parse_column_header(header)
    assert spec.role == role
    assert spec.scale == pytest.approx(scale)
    assert spec.si_unit == si


@pytest.mark.parametrize("header", ["z [V]", "amplitude [blorbs]", "amplitude [kg]", "time [nm]"])
def test_unit_of_wrong_dimension(header):
    with pytest.raises(DataError, match="unknown unit"):
        parse_column_header(header, "f.csv")


def _write(tmp_path, text, name="c.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_csv_in_nm_one_segment(tmp_path):
    z = np.linspace(0, 20, 50)
    a = 30 - 0.1 * z
    body = "\n".join(f"{zi},{ai}" for zi, ai in zip(z, a, strict=True))
    p = _write(
        tmp_path,
        "# free_amplitude: 30 nm\n# piezo velocity: 400 nm/s\nz [nm],amplitude [nm]\n" + body,
    )
    cs = load(p)
    c = cs[0]
    assert len(c.segments) == 1 and c.segments[0].kind == "unknown"
    assert c.retract is c.segments[0]  # a lone sweep is analysed as the retract
    np.testing.assert_allclose(c.retract.piezo, z * 1e-9)
    np.testing.assert_allclose(c.retract.amplitude, a * 1e-9)
    assert c.metadata.free_amplitude == pytest.approx(30e-9)
    assert c.metadata.piezo_velocity == pytest.approx(400e-9)


def test_tsv_volts_with_sensitivity_and_turning_point(tmp_path):
    z = np.concatenate([np.linspace(0, 10, 30), np.linspace(10, 0, 30)[1:]])
    a = np.full(z.size, 2.0)
    rows = "\n".join(f"{zi}\t{ai}\t{i * 1e-3}" for i, (zi, ai) in enumerate(zip(z, a, strict=True)))
    p = _write(
        tmp_path, "# sensitivity: 15 nm/V\nZ (nm)\tAmplitude (V)\ttime [s]\n" + rows, "c.tsv"
    )
    c = load(p)[0]
    assert [s.kind for s in c.segments] == ["approach", "retract"]
    assert c.segments[0].n_points == 30 and c.segments[1].n_points == 30
    assert c.amplitude_unit == "m"
    np.testing.assert_allclose(c.retract.amplitude, 30e-9)
    assert c.retract.time[0] == 0.0  # each segment's time starts at 0


def test_segment_and_curve_columns(tmp_path):
    lines = ["curve,segment,z [nm],amplitude [nm]"]
    for cid in (1, 2):
        for seg, zs in (("approach", range(10)), ("retract", range(9, -1, -1))):
            lines += [f"{cid},{seg},{z},{20 + cid}" for z in zs]
    c = load(_write(tmp_path, "\n".join(lines)))
    assert len(c) == 2
    assert [s.kind for s in c[1].segments] == ["approach", "retract"]
    assert c[1].retract.amplitude[0] == pytest.approx(22e-9)


def test_whitespace_delimited(tmp_path):
    body = "\n".join(f"{i} {5 + i * 0.1}" for i in range(20))
    c = load(_write(tmp_path, "z_nm amplitude_nm\n" + body, "c.txt"))[0]
    assert c.retract.n_points == 20


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "empty file"),
        ("   \n\n", "empty file"),
        ("z [nm],amplitude [nm]\n", "header only"),
        ('"#,"\n', "no table"),  # a quoted cell that is a comment once unquoted (found by fuzzing)
        (
            "z [nm],amplitude [nm]\n"
            + "\n".join(f"{i},{i}" for i in range(5))
            + "\n5,nan\n"
            + "\n".join(f"{i},{i}" for i in range(6, 12)),
            "NaN",
        ),
        (
            "z [nm],amplitude [nm]\n" + "\n".join(f"{z},1" for z in [0, 1, 2, 1, 2, 3, 2, 3, 4, 5]),
            "not monotonic",
        ),
        ("z [nm],amplitude [nm]\n0,1\n1,1\n2,1", "too few points"),
        ("z [nm],amplitude [blorbs]\n" + "\n".join(f"{i},1" for i in range(10)), "unknown unit"),
        (
            "z [nm],deflection [nm]\n" + "\n".join(f"{i},1" for i in range(10)),
            r"no amplitude channel; channels found: 'z \[nm\]', 'deflection \[nm\]'",
        ),
        ("1,2\n3,4\n5,6", "expected a header"),
        ("z [nm],amplitude [nm]\n" + "\n".join(f"{i},x" for i in range(10)), "not a number"),
    ],
)
def test_bad_input(tmp_path, text, match):
    p = _write(tmp_path, text)
    with pytest.raises(DataError, match=match) as e:
        load(p)
    assert str(p) in str(e.value)  # names the file


def test_binary_garbage(tmp_path):
    p = tmp_path / "g.csv"
    p.write_bytes(bytes(range(256)) * 20)
    with pytest.raises(DataError, match="binary"):
        load(p)


def test_directory(tmp_path):
    with pytest.raises(DataError, match="directory"):
        load(tmp_path)
