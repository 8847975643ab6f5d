"""Calibration a user can see and set: NanoScope's unitless ``@Sens. DeflSens`` read as nm/V,
two different spring constants in one header said and resolved, ``--deflection-sensitivity``
and ``--spring-constant`` on ``inspect``, ``rates``, ``fit`` (recorded with the source of each
value), and Asylum contact curves described before they are refused."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner

from tapgrowth.analysis.fitting import model_z
from tapgrowth.cli import main
from tapgrowth.errors import DataError, ParameterError
from tapgrowth.io import load
from tapgrowth.io.curves import Curve, CurveMetadata, Segment
from tapgrowth.io.nanoscope import open_nanoscope

sys.path.insert(0, str(Path(__file__).parent))
import make_nanoscope as mk

DATA = Path(__file__).resolve().parents[1] / "data"
NS = DATA / "bruker_nanoscope"
ICON = NS / "BrukerReader_ForceCurve_Sapphire_TAP525.001"  # DeflSens 72.76923 nm/V
GEL = NS / "20200904_Egel4-Z1.0_00025.spm"  # MultiMode 8: DeflSens 27.39, no unit
FV = NS / "20200903_Egel2.0_00023.spm"
CONTACT_IBW = DATA / "fmt-igor-fd_SiN_FD_plot.ibw"  # InvOLS 4.499e-08, k 1.1841


def run(*args: Any) -> Any:
    return CliRunner().invoke(main, [str(a) for a in args])


# ---------------------------------------------------------------- NanoScope DeflSens


@pytest.mark.parametrize("path", [GEL, FV])
def test_unitless_deflsens_is_read_as_nm_per_volt(path: Path) -> None:
    with open_nanoscope(path) as f:
        d = f.channel_by_role("deflection")
        assert d is not None and d.si_unit == "m"
        assert d.si_per_volt == pytest.approx(27.39e-9, rel=1e-12)
        assert any("no unit" in n and "read as nm/V" in n for n in d.notes)
        # the trigger: the header's relative threshold "@4:Trig Threshold Deflection ...
        # 1.200000 V" times 27.39 nm/V, 32.9 nm (plus the overshoot the V reading had)
        app, _ret = f.channel("Deflection Error", 0)
        rise = app[-1] - (app[0] if path == GEL else np.median(app[:100]))
        assert 1.15 * 27.39e-9 < rise < 1.35 * 27.39e-9
        # and in volts the same counts are the header's hard scale × counts
        counts, _ = f.counts(d, 0)
        np.testing.assert_allclose(app[::-1], counts * d.volts_per_count * 27.39e-9, rtol=1e-12)


def test_a_stated_unit_is_still_used() -> None:
    with open_nanoscope(ICON) as f:
        d = f.channel_by_role("deflection")
        assert d is not None and d.si_per_volt == pytest.approx(72.76923e-9, rel=1e-12)
        assert not any("no unit" in n for n in d.notes)


def test_deflection_sensitivity_convention_matches_pyfmreader() -> None:
    pytest.importorskip("pyfmreader")
    from pyfmreader.nanosc.parsenanoscheader import parseNANOSCheader

    header = parseNANOSCheader(str(GEL))
    with open_nanoscope(GEL) as f:
        d = f.channel_by_role("deflection")
        assert d is not None
        assert d.si_per_volt == pytest.approx(header["defl_sens_nmbyV"] * 1e-9, rel=1e-12)


# ---------------------------------------------------------------- two spring constants


def test_two_spring_constants_are_said_and_resolved() -> None:
    with open_nanoscope(ICON) as f:
        assert f.spring_constant == 90.0 and f.spring_constant_channel == "Deflection Error"
        (w,) = f.warnings
    assert "90 N/m (Deflection Error)" in w and "0.0677954 N/m (Height Sensor)" in w
    assert "using 90 N/m of the Deflection Error section" in w
    assert "the deflection channel's" in w and "--spring-constant" in w
    # the independent check the header offers: ForceDeflSens [nN/V] / DeflSens [nm/V] is a
    # spring constant; 5580 / 72.76923 = 76.7 N/m, within 20 % of 90 N/m and three decades
    # above 0.0678 N/m
    implied = float(w.split("DeflSens gives ")[1].split(" N/m")[0])
    assert implied == pytest.approx(5580 / 72.76923, rel=1e-3)
    assert abs(math.log10(implied / 90.0)) < 0.1
    assert math.log10(implied / 0.0677954) > 3


def test_the_warning_is_in_inspect_text_and_json() -> None:
    r = run("inspect", ICON)
    assert r.exit_code == 0, r.output
    assert "WARNING: the header holds different spring constants" in r.output
    assert "spring_constant: 90 N/m (from file: Spring Constant (Deflection Error))" in r.output
    d = json.loads(run("inspect", ICON, "--json").output)
    assert d["warnings"] and d["metadata"]["warnings"] == d["warnings"]
    assert d["metadata"]["sources"]["spring_constant"] == (
        "file: Spring Constant (Deflection Error)"
    )


def test_one_spring_constant_gives_no_warning() -> None:
    with open_nanoscope(GEL) as f:
        assert f.spring_constant == pytest.approx(0.1332) and f.warnings == ()


def test_the_curve_metadata_carries_the_warning(tmp_path: Path) -> None:
    p = tmp_path / "tapping.spm"
    mk.make_nanoscope(p)  # the Sapphire layout with an amplitude channel added
    with open_nanoscope(p) as f:
        md = f.curve_at(0).metadata
        assert md.spring_constant == f.spring_constant
        assert md.sources["spring_constant"].startswith("file: Spring Constant")
        assert md.warnings == f.warnings


# ---------------------------------------------------------------- overrides


def _curve(defl: np.ndarray | None, unit: str, sens: float | None) -> Curve:
    n = 20
    seg = Segment(
        kind="retract",
        piezo=np.linspace(0, 1e-8, n),
        amplitude=np.full(n, 1e-8),
        deflection=defl,
        deflection_unit=unit if defl is not None else "",
    )
    md = CurveMetadata(source="x.csv", spring_constant=2.0, deflection_sensitivity=sens)
    return Curve(index=0, segments=(seg,), metadata=md)


def test_with_calibration_rescales_volts_and_metres() -> None:
    v = np.linspace(0.0, 1.0, 20)
    c = _curve(v, "V", None).with_calibration(deflection_sensitivity=50e-9, spring_constant=0.1)
    seg = c.segments[0]
    assert seg.deflection_unit == "m"
    np.testing.assert_allclose(seg.deflection, v * 50e-9, rtol=1e-15)
    assert c.metadata.spring_constant == 0.1 and c.metadata.deflection_sensitivity == 50e-9
    assert c.metadata.sources == {
        "deflection_sensitivity": "--deflection-sensitivity",
        "spring_constant": "--spring-constant",
    }
    assert any("the file's 2 N/m" in n for n in c.metadata.calibration)
    # a deflection in m made with 80 nm/V, recalibrated to 40 nm/V: halved
    m = _curve(v * 80e-9, "m", 80e-9).with_calibration(deflection_sensitivity=40e-9)
    np.testing.assert_allclose(m.segments[0].deflection, v * 40e-9, rtol=1e-14)
    assert m.metadata.spring_constant == 2.0  # not given: the file's
    # the amplitude is untouched: rates and fits see the same curve
    np.testing.assert_array_equal(m.segments[0].amplitude, _curve(v, "V", None).retract.amplitude)


@pytest.mark.parametrize(
    "defl,unit,sens,match",
    [
        (None, "", None, "has no deflection channel"),
        (np.ones(20), "N", None, "is in N, not in V or m"),
        (np.ones(20) * 1e-9, "m", None, "is in m with no sensitivity"),
    ],
)
def test_with_calibration_refuses_what_it_cannot_do(
    defl: Any, unit: str, sens: float | None, match: str
) -> None:
    with pytest.raises(ParameterError, match=match) as err:
        _curve(defl, unit, sens).with_calibration(deflection_sensitivity=50e-9)
    msg = str(err.value)
    assert msg.startswith("--deflection-sensitivity: ") and "x.csv" in msg and "\n" not in msg


def test_inspect_overrides_are_shown_with_their_source() -> None:
    r = run("inspect", ICON, "--json", "--spring-constant", "0.1N/m", "--deflection-sensitivity",
            "50nm/V")  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["metadata"]["spring_constant"] == 0.1
    assert d["metadata"]["deflection_sensitivity"] == pytest.approx(50e-9)
    assert d["metadata"]["sources"] == {
        "spring_constant": "--spring-constant",
        "deflection_sensitivity": "--deflection-sensitivity",
    }
    row = next(x for x in d["channels"] if x["channel"] == "Deflection Error")
    assert row["source"] == "--deflection-sensitivity" and row["sensitivity"] == 50e-9
    assert "replaces the file's 72.7692 nm/V" in row["note"]
    text = run("inspect", ICON, "--spring-constant", "0.1N/m").output
    assert "spring_constant: 100 mN/m (from --spring-constant)" in text


def _csv(path: Path, deflection: bool) -> Path:
    """A noisy Eq. A11 retract as an instrument table in ms and nm (with a deflection in V)."""
    truth = {"p": 15e-9 / math.pi * math.sqrt(6e-9), "beta": 1 / 143e-6, "alpha": 0.6}
    af, vp = 36e-9, 400e-9
    t = np.linspace(0, 0.02, 800)
    z = np.maximum(model_z("a11", np.maximum(t - t[30], 0), truth, af, vp), 0)
    a = af - z + 0.05e-9 * np.random.default_rng(5).standard_normal(t.size)
    piezo = 5e-9 - vp * t
    head = "time [ms],z [nm],amplitude [nm]" + (",deflection [V]" if deflection else "")
    rows = [
        f"{ti * 1e3:.9g},{zi * 1e9:.9g},{ai * 1e9:.9g}" + (f",{0.1 * ti:.6g}" if deflection else "")
        for ti, zi, ai in zip(t, piezo, a, strict=True)
    ]
    path.write_text(
        "# segment: retract\n# free_amplitude: 36 nm\n# piezo_velocity: 400 nm/s\n"
        + head
        + "\n"
        + "\n".join(rows)
        + "\n"
    )
    return path


def test_fit_and_rates_record_the_overrides_and_give_the_same_result(tmp_path: Path) -> None:
    f = _csv(tmp_path / "c.csv", deflection=True)
    over = ["--spring-constant", "0.2N/m", "--deflection-sensitivity", "40nm/V"]
    plain = json.loads(run("fit", f, "--json").output)
    r = run("fit", f, "--json", *over)
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["parameters"] == plain["parameters"]  # the amplitude alone is fitted
    cal = d["calibration"]
    assert cal["spring_constant_N_per_m"] == 0.2
    assert cal["deflection_sensitivity_m_per_V"] == pytest.approx(40e-9)
    assert cal["sources"] == {
        "deflection_sensitivity": "--deflection-sensitivity",
        "spring_constant": "--spring-constant",
    }
    assert plain["calibration"]["spring_constant_N_per_m"] is None
    text = run("fit", f, *over).output
    assert (
        "calibration: spring constant 200 mN/m (--spring-constant), deflection sensitivity "
        "40 nm/V (--deflection-sensitivity)" in text
    )
    rates = json.loads(run("rates", f, "--json", *over).output)
    assert rates["calibration"][str(f)]["spring_constant_N_per_m"] == 0.2
    rtext = run("rates", f, *over).output
    assert f"{f}: calibration: spring constant 200 mN/m (--spring-constant)" in rtext


def test_a_deflection_sensitivity_without_a_deflection_is_refused(tmp_path: Path) -> None:
    f = _csv(tmp_path / "c.csv", deflection=False)
    for cmd in ("inspect", "rates", "fit"):
        out = tmp_path / cmd
        extra = ["--out", out] if cmd != "inspect" else []
        r = run(cmd, f, "--deflection-sensitivity", "40nm/V", *extra)
        assert r.exit_code == 2, (cmd, r.output)
        assert r.output.strip().splitlines() == [
            f"error: --deflection-sensitivity: {f} has no deflection channel "
            "(channels: piezo, amplitude, time)"
        ]
        assert not out.exists()


def test_a_deflection_in_newtons_is_refused_naming_it() -> None:
    f = DATA / "fmt-jpk-fd_spot3-0192.jpk-force"  # vDeflection calibrated to N
    r = run("inspect", f, "--deflection-sensitivity", "40nm/V")
    assert r.exit_code == 2
    assert r.output.strip() == (
        f"error: --deflection-sensitivity: the deflection of {f} (vDeflection) is in N, not in "
        "V or m: a deflection sensitivity alone cannot recalibrate it"
    )
    d = json.loads(run("inspect", f, "--json", "--spring-constant", "0.05N/m").output)
    assert d["metadata"]["spring_constant"] == 0.05
    assert d["metadata"]["sources"]["deflection_sensitivity"] == (
        "file: vDeflection distance conversion"
    )


def test_a_map_pixel_gets_the_overrides(tmp_path: Path) -> None:
    p = tmp_path / "map.spm"
    mk.make_nanoscope(p, shape=(2, 2), samples=128)
    r = run("inspect", p, "--json", "--spring-constant", "3N/m")
    assert r.exit_code == 0, r.output
    from tapgrowth.analysis.batch import plan_batch, single_curve

    plan = plan_batch([p], curve="1,1", spring_constant=3.0, deflection_sensitivity=60e-9)
    c = single_curve(plan)
    assert c is not None and c.metadata.spring_constant == 3.0
    assert c.metadata.sources["deflection_sensitivity"] == "--deflection-sensitivity"


# ---------------------------------------------------------------- Asylum contact curves


def test_asylum_contact_curve_is_described_then_refused(tmp_path: Path) -> None:
    pytest.importorskip("igor2")
    r = run("inspect", CONTACT_IBW)
    assert r.exit_code == 0, r.output
    out = r.output
    assert out.startswith(f"{CONTACT_IBW}: igor (Asylum Research")
    assert "imaging mode: Contact" in out
    assert "spring_constant: 1.184 N/m (from file: SpringConstant (wave note))" in out
    assert "deflection_sensitivity: 44.99 nm/V (from file: InvOLS (wave note))" in out
    assert "Defl: m, 4.499e-08 m/V, InvOLS (wave note)" in out
    assert "not usable for rates/fit" in out and "no amplitude channel" in out
    d = json.loads(run("inspect", CONTACT_IBW, "--json").output)
    assert d["format"] == "igor" and d["usable"] is False
    assert d["metadata"]["spring_constant"] == 1.1841
    assert d["metadata"]["deflection_sensitivity"] == 4.499e-08
    assert [x["channel"] for x in d["channels"]] == ["Raw", "Defl", "ZSnsr"]
    # the overrides apply to what inspect shows too
    d2 = json.loads(
        run("inspect", CONTACT_IBW, "--json", "--deflection-sensitivity", "40nm/V").output
    )
    assert d2["metadata"]["deflection_sensitivity"] == pytest.approx(40e-9)
    for cmd in ("rates", "fit"):
        res = run(cmd, CONTACT_IBW)
        assert res.exit_code == 2
        assert len(res.output.strip().splitlines()) == 1 and "no amplitude channel" in res.output
    with pytest.raises(DataError, match="no amplitude channel"):
        load(CONTACT_IBW)


def test_asylum_curve_metadata_has_invols_and_sources() -> None:
    pytest.importorskip("igor2")
    c = load(DATA / "asylum_amplitude_curve_small.ibw")[0]
    md = c.metadata
    assert md.sources.get("spring_constant") == "file: SpringConstant (wave note)"
    if md.deflection_sensitivity is not None:
        assert md.sources["deflection_sensitivity"].startswith("file: InvOLS")
    assert dataclasses.asdict(md)["warnings"] == ()
