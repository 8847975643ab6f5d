"""The registry of readers: every reader keeps the contract, is documented, and its sniffer
accepts its own sample files and no other format's (a confusion matrix over tests/data and
the synthetic signature files of make_formats.py)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tapgrowth.cli import main
from tapgrowth.errors import DataError, ParameterError, TapgrowthError
from tapgrowth.io import detect_format, load
from tapgrowth.io.reader import Reader
from tapgrowth.io.registry import (
    describe,
    docs_table,
    formats_table,
    names,
    reader,
    readers,
)

sys.path.insert(0, str(Path(__file__).parent))
from make_formats import write_all
from make_nanoscope import make_nanoscope

DATA = Path(__file__).resolve().parents[1] / "data"
DOCS = Path(__file__).resolve().parents[2] / "docs" / "data.md"

#: readers that accept files of other formats by design (declared overlaps of the matrix):
#: the text table takes any text (it is sniffed last); the JPK zip fallback takes JPK files
#: (it comes after the JPK reader)
FALLBACKS = {"tabular": None, "jpk-zip": {"jpk"}}


def _jpk_samples() -> list[Path]:
    return sorted(p for p in DATA.rglob("*.jpk-force*") if p.is_file())


@pytest.fixture(scope="module")
def samples(tmp_path_factory) -> dict[str, list[Path]]:
    tmp = tmp_path_factory.mktemp("formats")
    out: dict[str, list[Path]] = {k: [v] for k, v in write_all(tmp / "sig").items()}
    out["wsxm"] = [DATA / "wsxm_dynamic" / "WSxM1DReader_spectrocurve_0001_Amplitude.f.curves"]
    out["nanonis"] = [DATA / "nanonis_z_spectroscopy_small.dat"]
    out["igor"] = [DATA / "asylum_amplitude_curve_small.ibw", DATA / "fmt-igor-fd_SiN_FD_plot.ibw"]
    ns = DATA / "bruker_nanoscope"
    out["nanoscope"] = sorted(p for p in ns.iterdir() if not p.name.startswith("LICENSE"))
    ac = tmp / "ac.spm"
    make_nanoscope(ac)
    out["nanoscope"].append(ac)
    out["uff"] = sorted((DATA / "others").glob("*.uff"))
    out["ntmdt-text"] = sorted((DATA / "others").glob("fmt-ntmdt-txt*.txt"))
    out["afmworkshop-csv"] = sorted((DATA / "others").glob("fmt-afm-workshop*.csv"))
    csv = tmp / "curve.csv"
    csv.write_text(
        "z [nm],amplitude [nm]\n" + "\n".join(f"{i},{20 - i * 0.1}" for i in range(20)) + "\n"
    )
    out["tabular"] = [csv]
    pytest.importorskip("h5netcdf")
    from tapgrowth.analysis.synthetic import synthetic_force_volume
    from tapgrowth.io.forcevolume import write_force_volume

    fv = synthetic_force_volume(2, 2, seed=1, n_samples=40, duration=0.01, lead=5)
    out["forcevolume"] = [write_force_volume(tmp / "map.nc", **fv.arrays())]
    if "jpk" in names():
        out["jpk"] = _jpk_samples()
    return out


def test_every_registered_reader_keeps_the_contract():
    assert names()[-1] == "tabular"  # the generic text table is sniffed last
    assert len(set(names())) == len(names())
    for r in readers():
        assert isinstance(r, Reader), r
        assert r.name in names() and r.title and r.reads
        assert all(s.startswith(".") and s == s.lower() for s in r.suffixes), r.name
        assert r.extra is None or isinstance(r.extra, str)
        assert callable(r.sniff) and callable(r.read)


def test_unknown_format_name_is_a_parameter_error():
    with pytest.raises(ParameterError, match=r"format = 'bogus': must be one of .*nanoscope"):
        reader("bogus")


def test_every_reader_has_a_sample(samples):
    missing = [n for n in names() if not samples.get(n)]
    assert not missing, f"readers without a sample file in this test: {missing}"


def test_confusion_matrix(samples):
    """Each sample is detected as its own format; no other sniffer accepts it."""
    for name, files in samples.items():
        if name not in names():
            continue
        for f in files:
            assert detect_format(f) == name, (f, detect_format(f))
            for other in names():
                if other == name:
                    continue
                allowed = FALLBACKS.get(other, set())
                if allowed is None or name in (allowed or set()):
                    continue
                assert not reader(other).sniff(f), f"{other} sniffs {f.name} ({name})"


def test_sniffers_never_raise_on_odd_files(tmp_path):
    odd = {
        "empty": b"",
        "one": b"\\",
        "zip": b"PK\x03\x04garbage",
        "tiff": b"II*\x00\xff\xff\xff\xff",
        "hdf": b"\x89HDF\r\n\x1a\n",
        "ns": b"\\*Force file list\r\n",
    }
    for name, content in odd.items():
        p = tmp_path / f"{name}.bin"
        p.write_bytes(content)
        for r in readers():
            assert r.sniff(p) in (True, False)
    d = tmp_path / "dir"
    d.mkdir()
    for r in readers():
        assert r.sniff(d) is False


def test_docs_hold_the_generated_table():
    text = DOCS.read_text()
    start, end = "<!-- formats-table -->\n", "<!-- /formats-table -->"
    assert start in text and end in text
    committed = text.split(start, 1)[1].split(end, 1)[0]
    assert committed == docs_table(), "regenerate with: tapgrowth formats --markdown"


def test_every_format_is_documented_in_the_table():
    table = docs_table()
    for n in names():
        assert f"| `{n}` |" in table


def test_formats_cli_json_and_text():
    r = CliRunner().invoke(main, ["formats", "--json"])
    assert r.exit_code == 0, r.output
    rows = json.loads(r.output)["formats"]
    assert [x["name"] for x in rows] == list(names())
    by = {x["name"]: x for x in rows}
    assert by["nanoscope"]["extra"] is None and by["nanoscope"]["installed"] is True
    assert by["igor"]["extra"] == "igor"
    r = CliRunner().invoke(main, ["formats"])
    assert r.exit_code == 0 and "nanoscope" in r.output and "installed" in r.output


def test_missing_extra_is_reported_not_installed(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec

    def fake(name, *a, **k):
        return None if name == "igor2" else real(name, *a, **k)

    monkeypatch.setattr(importlib.util, "find_spec", fake)
    rows = {r["name"]: r for r in formats_table()}
    assert rows["igor"]["installed"] is False and rows["wsxm"]["installed"] is True


def test_import_stays_lazy():
    code = (
        "import sys, tapgrowth.io, tapgrowth.io.registry;"
        "print(sorted(m for m in sys.modules if m.startswith('tapgrowth.io.')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = eval(out.stdout)
    assert "tapgrowth.io.nanoscope" not in loaded and "tapgrowth.io.others" not in loaded


def test_load_format_forces_a_reader(samples):
    f = samples["tabular"][0]
    cs = load(f, format="tabular")
    assert cs.format == "tabular"
    with pytest.raises(DataError, match="not a NanoScope file"):
        load(f, format="nanoscope")


def test_describe_of_a_table_names_the_calibration_source(samples):
    f = samples["tabular"][0]
    d = describe(f)
    amp = next(r for r in d["channels"] if r["channel"] == "amplitude")
    assert amp["unit"] == "m" and d["usable"] is True
    v = f.with_name("volts.csv")
    v.write_text("z [nm],amplitude [V]\n" + "\n".join(f"{i},{1 - i * 0.01}" for i in range(20)))
    d = describe(v)
    amp = next(r for r in d["channels"] if r["channel"] == "amplitude")
    assert amp["unit"] == "V" and "stays in V" in amp["note"]
    d = describe(v, sensitivity=10e-9)
    amp = next(r for r in d["channels"] if r["channel"] == "amplitude")
    assert amp["unit"] == "m" and amp["source"] == "--sensitivity"
    assert np.isclose(amp["sensitivity"], 10e-9)


_MAGICS = [
    b"",
    b"WSxM file copyright UAM\r\n",
    b"\x89HDF\r\n\x1a\n",
    b"Experiment\tZ spectroscopy\n[DATA]\n",
    b"\\*Force file list\r\n",
    b"\\*File list\r\n",
    b"\x05\x00",
    b"\x00\x00\x00\x00\x10\x00\x00\x00ARDF",
    b"PK\x03\x04",
    b"II*\x00\x08\x00\x00\x00",
    b"\x01\xb0\x04\x06",
    b"[DataSet]\r\n",
    b"GWYP",
    b"HE UFF_code: x\n",
    b"Force-Distance Curve\n",
    b"z [nm],amplitude [nm]\n",
]


@settings(deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    magic=st.sampled_from(_MAGICS),
    body=st.binary(max_size=600),
    suffix=st.sampled_from([".bin", ".ibw", ".nc", ".nhf", ".spm", ".csv", ".jpk", ".001"]),
)
def test_fuzz_sniff_and_load_raise_only_data_errors(tmp_path, magic, body, suffix):
    """Any bytes behind any format's signature: sniffers answer, load raises only our errors."""
    p = tmp_path / f"fuzz{suffix}"
    p.write_bytes(magic + body)
    for r in readers():
        assert r.sniff(p) in (True, False)
    try:
        load(p)
    except TapgrowthError:
        pass
    try:
        describe(p)
    except TapgrowthError:
        pass


def test_nan_filled_channel_is_refused_in_one_line(tmp_path):
    pytest.importorskip("h5netcdf")
    from tapgrowth.io.forcevolume import write_force_volume

    n = 40
    piezo = np.linspace(0, 20e-9, n)
    amp = np.full((2, 2, n), np.nan)
    p = write_force_volume(tmp_path / "nan.nc", piezo=piezo, amplitude=amp)
    out = tmp_path / "out"
    for args in (["rates", p], ["fit", p, "--free-amplitude", "20nm", "--out", out]):
        r = CliRunner().invoke(main, [str(a) for a in args])
        assert r.exit_code == 2, r.output
        assert "Traceback" not in r.output and "nan.nc" in r.output
        assert not out.exists()
    csv = tmp_path / "nan.csv"
    csv.write_text("z [nm],amplitude [nm]\n" + "\n".join(f"{i},nan" for i in range(12)))
    with pytest.raises(DataError, match="NaN"):
        load(csv)


def test_formats_json_lists_every_nanoscope_suffix_and_what_is_recognised_only():
    r = CliRunner().invoke(main, ["formats", "--json"])
    assert r.exit_code == 0, r.output
    by = {x["name"]: x for x in json.loads(r.output)["formats"]}
    sfx = by["nanoscope"]["suffixes"]
    assert {".000", ".001", ".042", ".999", ".spm", ".pfc"} <= set(sfx)
    assert len([s for s in sfx if s[1:].isdigit()]) == 1000
    assert {".000", ".537"} <= set(by["nanoscope-image"]["suffixes"])
    # recognised only: detected and described, never read into curves
    only = {n for n, x in by.items() if x["recognised_only"]}
    assert {"ardf", "nanoscope-image", "jpk-zip", "uff", "gwyddion"} <= only
    assert not only & {"nanoscope", "jpk", "wsxm", "igor", "nanonis", "tabular", "forcevolume"}
    assert all(x["reads"].startswith("recognised") for n, x in by.items() if n in only)
    text = CliRunner().invoke(main, ["formats"]).output
    assert ".000–.999, .spm, .pfc" in text and "recognised only" in text
    assert "`.000`–`.999`" in docs_table()
