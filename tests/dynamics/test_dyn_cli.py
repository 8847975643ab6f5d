"""CLI ``tapgrowth dynamics approach-retract``: JSON contract and clean bad-input exits."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tapgrowth.cli import main

FAST = [
    "--zc-start",
    "13nm",
    "--zc-stop",
    "10nm",
    "--zc-step",
    "1nm",
    "--periods-per-point",
    "60",
    "--steps-per-period",
    "64",
]
KEYS = {
    "zc_m",
    "direction",
    "amplitude_m",
    "phase_deg",
    "mean_deflection_m",
    "min_gap_m",
    "max_force_N",
    "peak_repulsive_force_N",
    "dissipated_energy_J",
    "height_m",
    "max_indentation_m",
    "virial_J",
}


def test_json_points_and_keys() -> None:
    res = CliRunner().invoke(
        main,
        [
            "dynamics",
            "approach-retract",
            *FAST,
            "--json",
            "--surface",
            "kelvin-voigt",
            "--contact-damping",
            "1Pa*s",
        ],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    pts = doc["points"]
    assert len(pts) == 7  # 4 approach + 3 retract
    assert all(set(p) == KEYS for p in pts)
    assert [p["direction"] for p in pts] == ["approach"] * 4 + ["retract"] * 3
    assert pts[0]["zc_m"] == pytest.approx(13e-9)
    # SI: a nanometre-scale amplitude, free phase of the default drive (at resonance) ≈ 90°
    assert 5e-9 < pts[0]["amplitude_m"] < 15e-9
    assert pts[0]["phase_deg"] == pytest.approx(90.0, abs=2.0)


@pytest.mark.parametrize(
    "bad",
    [
        ["--free-amplitude", "-1nm"],
        ["--free-amplitude", "10kg"],
        ["--quality-factor", "0.1"],
        ["--steps-per-period", "2"],
        ["--zc-step", "0nm"],
        ["--surface", "jelly"],
        ["--surface", "kelvin-voigt", "--surface-relaxation-time", "1ns"],
    ],
)
def test_bad_input_exit_code_2_no_traceback_no_files(bad: list[str], tmp_path: Path) -> None:
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["dynamics", "approach-retract", *FAST, *bad, "--out", str(out)])
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    assert not out.exists()


def test_bad_value_message_is_one_line(tmp_path: Path) -> None:
    res = CliRunner().invoke(
        main, ["dynamics", "approach-retract", *FAST, "--free-amplitude", "-1nm"]
    )
    assert res.exit_code == 2
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "free_amplitude" in lines[0]


def test_out_writes_csv_png_and_parameters(tmp_path: Path) -> None:
    out = tmp_path / "o"
    res = CliRunner().invoke(main, ["dynamics", "approach-retract", *FAST, "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in out.iterdir()) == ["curve.csv", "curve.png", "parameters.json"]
    header = (out / "curve.csv").read_text().splitlines()[0].split(",")
    assert {"zc_m", "amplitude_m", "phase_deg"} <= set(header)


def test_jkr_force_law_and_work_of_adhesion_options() -> None:
    """``--force-law jkr --work-of-adhesion W`` reach the compiled law: the curve equals the
    API's for the same flat parameters, and W changes it."""
    from tapgrowth.dynamics import approach_retract
    from tapgrowth.dynamics.system import TappingSystem

    def cli(w: str) -> list[float]:
        res = CliRunner().invoke(
            main,
            ["dynamics", "approach-retract", *FAST, "--json", "--force-law", "jkr",
             "--work-of-adhesion", w],
        )  # fmt: skip
        assert res.exit_code == 0, res.output
        return [p["amplitude_m"] for p in json.loads(res.stdout)["points"]]

    low, high = cli("0.05"), cli("2J/m^2")
    s = TappingSystem.from_flat(
        force_law="jkr", work_of_adhesion=0.05, periods_per_point=60, steps_per_period=64
    )
    api = approach_retract(s, 13e-9, 10e-9, 1e-9).amplitude
    np.testing.assert_allclose(low, api, rtol=1e-12)
    assert max(abs(a - b) for a, b in zip(low, high, strict=True)) > 1e-12
    bad = CliRunner().invoke(
        main, ["dynamics", "approach-retract", *FAST, "--work-of-adhesion", "-1"]
    )
    assert bad.exit_code == 2 and "work_of_adhesion" in bad.output
