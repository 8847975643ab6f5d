"""CLI ``inspect``, ``rates``, ``fit``: JSON contract, outputs, and bad input (exit 2)."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tapgrowth.analysis.fitting import model_z
from tapgrowth.cli import main

DATA = Path(__file__).parents[1] / "data" / "wsxm_dynamic"
AMP = DATA / "WSxM1DReader_spectrocurve_0001_Amplitude.f.curves"
NF = DATA / "WSxM1DReader_spectrocurve_0001_Normalforce.f.curves"
TRUE = {"p": 15e-9 / math.pi * math.sqrt(6e-9), "beta": 1 / 143e-6, "alpha": 0.6}


@pytest.fixture(scope="module")
def csv_file(tmp_path_factory):
    """A retract curve of Eq. A11 with noise, written as an instrument export in nm and ms."""
    af, vp = 36e-9, 400e-9
    t = np.linspace(0, 0.02, 800)
    lead = 30
    z = np.maximum(model_z("a11", np.maximum(t - t[lead], 0), TRUE, af, vp), 0)
    a = af - z + 0.05e-9 * np.random.default_rng(5).standard_normal(t.size)
    piezo = 5e-9 - vp * t
    p = tmp_path_factory.mktemp("csv") / "curve.csv"
    rows = "\n".join(
        f"{ti * 1e3:.9g},{zi * 1e9:.9g},{ai * 1e9:.9g}"
        for ti, zi, ai in zip(t, piezo, a, strict=True)
    )
    p.write_text("# segment: retract\ntime [ms],z [nm],amplitude [nm]\n" + rows + "\n")
    return p


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_fit_json_contract(csv_file):
    r = run(
        "fit",
        csv_file,
        "--model",
        "a11",
        "--free-amplitude",
        "36nm",
        "--piezo-velocity",
        "400nm/s",
        "--json",
    )
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["model"] == "a11"
    assert set(d["parameters"]) == {"p", "beta", "alpha"}
    for k, v in TRUE.items():
        par = d["parameters"][k]
        assert set(par) == {"value", "stderr"}
        assert abs(par["value"] - v) < 3 * par["stderr"]
    assert 0.6 < d["reduced_chi2"] < 1.5
    assert d["n_points"] > 100


def test_fit_fix_with_units_and_out(csv_file, tmp_path):
    out = tmp_path / "res"
    r = run(
        "fit",
        csv_file,
        "--model",
        "a9",
        "--free-amplitude",
        "36nm",
        "--piezo-velocity",
        "0.4um/s",
        "--fix",
        "beta=6993/s",
        "--fix",
        "alpha=0.6",
        "--out",
        out,
    )
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir()) == ["fit.csv", "fit.json", "fit.png"]
    d = json.loads((out / "fit.json").read_text())
    assert d["parameters"]["beta"] == {"value": 6993.0, "stderr": None}
    head = (out / "fit.csv").read_text().splitlines()[0]
    assert head == "time_s,amplitude_m,z_m,amplitude_fit_m,z_fit_m,residual_m"
    assert (out / "fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_fit_nonlinear_json_names(csv_file):
    r = run(
        "fit",
        csv_file,
        "--model",
        "kv",
        "--free-amplitude",
        "36nm",
        "--piezo-velocity",
        "400nm/s",
        "--fix",
        "cutoff_distance=3nm",
        "--json",
    )
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert set(d["parameters"]) == {"j0_fext", "relaxation_time", "cutoff_distance", "alpha"}
    assert d["parameters"]["cutoff_distance"]["stderr"] is None


def test_inspect_wsxm_json():
    r = run("inspect", AMP, "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["format"] == "wsxm" and d["n_curves"] == 5
    seg = d["curves"][0]["segments"][1]
    assert seg["kind"] == "retract" and seg["n_points"] == 512
    assert seg["channels"]["amplitude"] == "V"
    assert d["curves"][0]["metadata"]["spring_constant"] == pytest.approx(5.33904)


def test_inspect_text():
    r = run("inspect", AMP)
    assert r.exit_code == 0
    assert "5 curve(s)" in r.output and "retract" in r.output and "89.7 kHz" in r.output


def test_rates_json_wsxm_and_csv(csv_file):
    r = run("rates", AMP, csv_file, "--json")
    assert r.exit_code == 0, r.output
    rows = json.loads(r.output)["rows"]
    assert len(rows) == 6
    assert all(x["status"] == "no growth event" for x in rows[:5])
    assert rows[5]["status"] == "ok" and rows[5]["rate"] > 0
    assert rows[5]["piezo_velocity"] == pytest.approx(400e-9, rel=1e-6)


def test_fit_uncalibrated_wsxm_exit_2():
    r = run("fit", AMP, "--free-amplitude", "3.5nm", "--piezo-velocity", "6nm/s")
    assert r.exit_code == 2
    assert "not calibrated" in r.output and str(AMP) in r.output


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (b"", "empty file"),
        (b"z [nm],amplitude [nm]\n", "header only"),
        (
            b"z [nm],amplitude [nm]\n"
            + b"\n".join(b"%d,1" % i for i in range(4))
            + b"\n4,nan\n"
            + b"\n".join(b"%d,1" % i for i in range(5, 12)),
            "NaN",
        ),
        (
            b"z [nm],amplitude [nm]\n"
            + b"\n".join(b"%d,1" % z for z in [0, 1, 2, 1, 2, 3, 2, 3, 4]),
            "not monotonic",
        ),
        (b"z [nm],amplitude [nm]\n0,1\n1,2\n", "too few points"),
        (
            b"z [nm],amplitude [bogons]\n" + b"\n".join(b"%d,1" % i for i in range(10)),
            "unknown unit",
        ),
        (bytes(range(256)) * 8, "binary"),
    ],
)
@pytest.mark.parametrize("command", ["inspect", "rates", "fit"])
def test_bad_input_exit_2_one_line_nothing_written(tmp_path, content, match, command):
    f = tmp_path / "bad.csv"
    f.write_bytes(content)
    out = tmp_path / "out"
    args = [command, f]
    if command == "fit":
        args += ["--free-amplitude", "30nm", "--piezo-velocity", "400nm/s", "--out", out]
    r = run(*args)
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and match in lines[0] and "bad.csv" in lines[0]
    assert "Traceback" not in r.output
    assert not out.exists()


def test_directory_and_no_amplitude_channel(tmp_path):
    r = run("inspect", tmp_path)
    assert r.exit_code == 2 and "directory" in r.output
    f = tmp_path / NF.name
    shutil.copy(NF, f)
    r = run("inspect", f)
    assert r.exit_code == 2
    assert "no amplitude channel; channels found: Normal force [V]" in r.output


def test_bad_fix_exit_2(csv_file):
    r = run(
        "fit",
        csv_file,
        "--free-amplitude",
        "36nm",
        "--piezo-velocity",
        "400nm/s",
        "--fix",
        "gamma=1",
    )
    assert r.exit_code == 2 and "gamma" in r.output


def test_fit_text_warns_when_least_squares_did_not_converge(csv_file, monkeypatch):
    """A converged fit prints no warning; one the minimiser gave up on (lmfit's success
    False, as MINPACK's 'tolerance too small') says so, with the minimiser's message."""
    import dataclasses

    import tapgrowth.analysis.fitting as fitting

    args = ("fit", csv_file, "--model", "a11", "--free-amplitude", "36nm")
    ok = run(*args, "--piezo-velocity", "400nm/s")
    assert ok.exit_code == 0 and "WARNING" not in ok.output, ok.output
    real = fitting.fit_curve

    def unconverged(*a, **k):
        res = real(*a, **k)
        return dataclasses.replace(res, success=False, message="Tolerance seems\n to be too small.")

    monkeypatch.setattr(fitting, "fit_curve", unconverged)
    r = run(*args, "--piezo-velocity", "400nm/s")
    assert r.exit_code == 0, r.output
    warning = [line for line in r.output.splitlines() if line.startswith("WARNING")]
    assert len(warning) == 1 and "stopped before converging" in warning[0]
    assert "(Tolerance seems to be too small.)" in warning[0]
