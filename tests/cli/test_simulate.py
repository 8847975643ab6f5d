"""The `tapgrowth simulate` command: JSON contract, files, bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from click.testing import CliRunner

from tapgrowth.cli import main

SUMMARY_KEYS = {
    "min_amplitude_m",
    "time_of_min_s",
    "initial_growth_rate_m_per_s",
    "slope_10_90_m_per_s",
    "recovery_time_s",
    "collapsed",
    "collapse_time_s",
}


def run(*args):
    return CliRunner().invoke(main, ["simulate", *args], catch_exceptions=False)


@pytest.mark.parametrize("model", ["map", "kv", "linear"])
def test_json_keys(model):
    r = run("--model", model, "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert set(doc) == {"parameters", "summary"}
    assert set(doc["summary"]) == SUMMARY_KEYS
    assert doc["parameters"]["free_amplitude_m"] == 10e-9
    assert doc["summary"]["collapse_time_s"] is None and doc["summary"]["collapsed"] is False


def test_collapse_json_and_null():
    r = run("--model", "map", "--reading", "literal", "--json")
    doc = json.loads(r.stdout)
    assert doc["summary"]["collapsed"] is True
    assert doc["summary"]["collapse_time_s"] > 0
    assert doc["summary"]["recovery_time_s"] is None


def test_units_on_the_command_line_are_equivalent():
    a = json.loads(
        run(
            "--free-amplitude",
            "12nm",
            "--relaxation-time",
            "143us",
            "--piezo-velocity",
            "400nm/s",
            "--json",
        ).stdout
    )
    b = json.loads(
        run(
            "--free-amplitude",
            "0.012um",
            "--relaxation-time",
            "0.143ms",
            "--piezo-velocity",
            "4e-7",
            "--json",
        ).stdout
    )
    assert a["summary"].keys() == b["summary"].keys()
    for key, va in a["summary"].items():
        vb = b["summary"][key]
        if isinstance(va, float):
            assert va == pytest.approx(vb, rel=1e-9), key
        else:
            assert va == vb, key


def test_out_writes_files(tmp_path):
    out = tmp_path / "res"
    r = run("--out", str(out))
    assert r.exit_code == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["amplitude.png", "summary.json", "trajectory.csv"]
    header = (out / "trajectory.csv").read_text().splitlines()[0]
    assert header == "time_s,piezo_m,height_m,z_m,amplitude_m,residence_fraction"
    assert set(json.loads((out / "summary.json").read_text())["summary"]) == SUMMARY_KEYS


@pytest.mark.parametrize(
    "args,fragment",
    [
        (["--free-amplitude", "-3nm"], "free_amplitude"),
        (["--free-amplitude", "3s"], "--free-amplitude"),
        (["--relaxation-time", "abc"], "--relaxation-time"),
        (["--duration", "1ns"], "duration"),
    ],
)
def test_bad_input_exit_2_one_line_no_files(tmp_path, args, fragment):
    out = tmp_path / "never"
    proc = subprocess.run(
        [sys.executable, "-m", "tapgrowth", "simulate", *args, "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0]
    assert "Traceback" not in proc.stderr
    assert not out.exists()


def test_out_is_a_file(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    proc = subprocess.run(
        [sys.executable, "-m", "tapgrowth", "simulate", "--out", str(f)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and "not a directory" in proc.stderr
    assert f.read_text() == "x"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--prony", "{zeros}"], "every G_i is 0"),
        (["--creep-spectrum", "{zeros}"], "every J_i is 0"),
        (
            ["--prony", "{pib}", "--equilibrium-modulus", "1MPa", "--wlf", "17.44,51.6,200",
             "--temperature", "148.41K"],
            "WLF shift",
        ),
    ],
)  # fmt: skip
def test_internal_errors_of_valid_looking_spectra_are_exit_2(args, needle, tmp_path):
    """An all-zero spectrum (was a ZeroDivisionError) and a WLF temperature just above
    T_ref − C2 (was an OverflowError): exit 2, one line, no traceback, nothing written."""
    from pathlib import Path

    zeros = tmp_path / "zeros.txt"
    zeros.write_text("1e-3 0\n1e-2 0\n")
    pib = Path(__file__).parents[1] / "data" / "prony" / "PIB.txt"
    args = [a.format(zeros=zeros, pib=pib) for a in args]
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["simulate", *args, "--out", str(out)])
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in r.output
    assert not out.exists()
