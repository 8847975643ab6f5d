"""A spectrum as the growth models' input: from files (CLI and sweeps), its material scale
(Eq. 8), its time shift (log10 and WLF temperature)."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tapgrowth import GrowthParameters
from tapgrowth.errors import DataError, ParameterError
from tapgrowth.growth import simulate
from tapgrowth.materials import WLF, CreepSpectrum, load_spectrum, read_prony_file
from tapgrowth.params import SpectrumPolymer

P0 = GrowthParameters()
PIB = Path(__file__).parents[1] / "data" / "prony" / "PIB.txt"
SHAPE = CreepSpectrum((1.0, 3.0, 2.0), (2e-5, 1e-4, 8e-4), 0.5)


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "tapgrowth", *args], capture_output=True, text=True, check=False
    )


def test_material_spectrum_gives_eq8_scale_and_given_values_override() -> None:
    mat = read_prony_file(PIB, 1e5).to_creep()
    p = GrowthParameters.from_flat_spectrum(mat, free_amplitude=20e-9)
    fext, phi = P0.tip.force_at_contact, 2 * P0.tip.tip_radius
    assert p.polymer.j0_fext == pytest.approx(mat.equilibrium_compliance * fext / phi)
    assert p.polymer.compliance == pytest.approx(mat.equilibrium_compliance / phi)
    mean = sum(j * t for j, t in zip(mat.compliances, mat.times, strict=True)) / sum(
        mat.compliances
    )
    assert p.polymer.relaxation_time == pytest.approx(mean)
    # the material's own retardation times, unscaled
    np.testing.assert_allclose(p.polymer.creep_elements()[1], mat.times, rtol=1e-12)
    q = GrowthParameters.from_flat_spectrum(mat, j0_fext=12e-9, relaxation_time=1e-4)
    assert q.polymer.j0_fext == 12e-9 and q.polymer.relaxation_time == 1e-4
    assert isinstance(q.polymer, SpectrumPolymer) and q.polymer.spectrum == mat
    with pytest.raises(ParameterError, match="fluid"):
        GrowthParameters.from_flat_spectrum(read_prony_file(PIB).to_creep())


def test_log10_time_shift_multiplies_every_time() -> None:
    p = dataclasses.replace(P0, polymer=SpectrumPolymer(spectrum=SHAPE, log10_time_shift=0.5))
    base = dataclasses.replace(P0, polymer=SpectrumPolymer(spectrum=SHAPE))
    np.testing.assert_allclose(
        p.polymer.creep_elements()[1],
        np.asarray(base.polymer.creep_elements()[1]) * 10**0.5,
        rtol=1e-15,
    )
    # the Kelvin-Voigt polymer: τ_N shifted, the same run as τ_N given shifted
    a = simulate(P0.replace(log10_time_shift=-0.25), "kv")
    b = simulate(P0.replace(relaxation_time=143e-6 * 10**-0.25), "kv")
    np.testing.assert_array_equal(a.height, b.height)


def test_wlf_temperature_is_the_closed_form_shift() -> None:
    wlf = WLF(17.44, 51.6, 250.0)
    pol = SpectrumPolymer(spectrum=SHAPE, wlf=wlf, temperature=262.0)
    ref = SpectrumPolymer(spectrum=SHAPE)
    a_t = 10 ** (-17.44 * 12.0 / (51.6 + 12.0))  # Williams, Landel, Ferry 1955
    np.testing.assert_allclose(
        pol.creep_elements()[1], np.asarray(ref.creep_elements()[1]) * a_t, rtol=1e-13
    )
    with pytest.raises(ParameterError, match="WLF"):
        SpectrumPolymer(spectrum=SHAPE, temperature=300.0).creep_elements()
    with pytest.raises(ParameterError, match="WLF"):
        simulate(P0.replace(temperature=300.0), "kv")


@pytest.mark.parametrize("vp", [0.0, 400e-9])
def test_temperature_is_a_time_rescale_of_the_linear_curve(vp: float) -> None:
    """λ_i → a λ_i is t → t/a with v_p → a v_p (the closed form, exactly): h_T(t; v_p) =
    h_ref(t/a; a v_p)."""
    wlf = WLF(17.44, 51.6, 250.0)
    temperature = 255.0
    a = wlf.shift_factor(temperature)
    warm = dataclasses.replace(
        P0.replace(piezo_velocity=vp, duration=2e-3),
        polymer=SpectrumPolymer(spectrum=SHAPE, wlf=wlf, temperature=temperature),
    )
    ref = dataclasses.replace(
        P0.replace(piezo_velocity=vp * a, duration=2e-3),
        polymer=SpectrumPolymer(spectrum=SHAPE, wlf=wlf),
    )
    from tapgrowth.growth.linear import p_from_j0fext, spectrum_coefficients

    P = p_from_j0fext(15e-9, 3e-9) / math.sqrt(10e-9)
    wt, lt, gt = warm.polymer.creep_elements()
    wr, lr, gr = ref.polymer.creep_elements()
    t = np.linspace(1e-6, 2e-3, 50)
    hw = spectrum_coefficients(P, 10e-9, vp, wt, lt, gt).height(t)
    hr = spectrum_coefficients(P, 10e-9, vp * a, wr, lr, gr).height(t / a)
    np.testing.assert_allclose(hw, hr, rtol=1e-11)
    # and through the model, on its cycle samples
    r = simulate(warm, "linear")
    ts = r.time[1:]
    expected = spectrum_coefficients(P, 10e-9, vp * a, wr, lr, gr).height(ts / a)
    np.testing.assert_allclose(r.height[1:], expected, rtol=1e-11)


def test_kv_with_temperature_is_the_shifted_spectrum() -> None:
    wlf = WLF(10.0, 50.0, 300.0)
    warm = dataclasses.replace(
        P0, polymer=SpectrumPolymer(spectrum=SHAPE, wlf=wlf, temperature=302.0)
    )
    a = wlf.shift_factor(302.0)
    same = dataclasses.replace(
        P0, polymer=SpectrumPolymer(spectrum=SHAPE, relaxation_time=143e-6 * a)
    )
    np.testing.assert_allclose(
        warm.polymer.creep_elements()[1], same.polymer.creep_elements()[1], rtol=1e-14
    )
    for model in ("kv", "map"):
        np.testing.assert_allclose(
            simulate(warm, model).height, simulate(same, model).height, rtol=1e-12, atol=1e-24
        )


def test_load_spectrum_reads_both_kinds(tmp_path: Path) -> None:
    f = tmp_path / "creep.txt"
    f.write_text("# lambda J\n1e-4 2e-9\n1e-3 1e-9\n")
    c = load_spectrum(creep=f, glassy_compliance=5e-10)
    assert c == CreepSpectrum((2e-9, 1e-9), (1e-4, 1e-3), 5e-10)
    r = load_spectrum(PIB, 1e5)
    assert r is not None and len(r.times) == 30
    assert load_spectrum() is None
    with pytest.raises(ParameterError, match="not both"):
        load_spectrum(PIB, 1e5, f)
    f.write_text("1e-4 -2\n")
    with pytest.raises(DataError, match=str(f)):
        load_spectrum(creep=f)


def test_cli_simulate_with_a_prony_file_and_temperature(tmp_path: Path) -> None:
    args = ["simulate", "--prony", str(PIB), "--equilibrium-modulus", "0.1MPa", "--json"]
    one = _run(*args, "--j0-fext", "12nm", "--relaxation-time", "1ms")
    assert one.returncode == 0, one.stderr
    doc = json.loads(one.stdout)
    assert doc["parameters"]["spectrum_elements"] == 30
    assert doc["parameters"]["j0_fext_m"] == 12e-9
    # the same polymer through the API
    mat = read_prony_file(PIB, 1e5).to_creep()
    p = GrowthParameters.from_flat_spectrum(mat, j0_fext=12e-9, relaxation_time=1e-3)
    api = simulate(p, "kv").summary
    assert doc["summary"]["min_amplitude_m"] == pytest.approx(api.min_amplitude, rel=1e-12)
    warm = _run(
        *args, "--j0-fext", "12nm", "--relaxation-time", "1ms", "--wlf", "17.44,51.6,250",
        "--temperature", "260K", "--model", "linear",
    )  # fmt: skip
    assert warm.returncode == 0, warm.stderr
    assert json.loads(warm.stdout)["parameters"]["temperature_K"] == 260.0
    creep = tmp_path / "c.txt"
    creep.write_text("1e-4 2e-9\n1e-3 1e-9\n")
    c = _run("simulate", "--creep-spectrum", str(creep), "--glassy-compliance", "1e-10", "--json")
    assert c.returncode == 0, c.stderr
    for bad, msg in [
        (["simulate", "--prony", str(PIB)], "fluid"),
        (["simulate", "--wlf", "1,2,3"], "needs a spectrum"),
        (["simulate", "--temperature", "300"], "WLF"),
        (["simulate", "--prony", str(PIB), "--creep-spectrum", str(creep)], "not both"),
        (["simulate", "--prony", str(PIB), "--equilibrium-modulus", "1e5", "--wlf", "x"], "wlf"),
        (
            [
                "simulate",
                "--prony",
                str(PIB),
                "--equilibrium-modulus",
                "1e5",
                "--wlf",
                "17.44,51.6,250",
            ],
            "needs --temperature",
        ),
    ]:
        r = _run(*bad)
        assert r.returncode == 2 and msg in r.stderr, (bad, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1


def test_sweep_over_temperature_with_a_spectrum(tmp_path: Path) -> None:
    from tapgrowth.sweep import ConfigError, parse_config, run_sweep

    text = f"""
model = "kv"
[options]
prony = "{PIB}"
equilibrium_modulus = "0.1MPa"
wlf = "17.44,51.6,250"
[fixed]
j0_fext = "12nm"
relaxation_time = "1ms"
[axes]
temperature = ["250K", "255K"]
log10_time_shift = [0.0, -1.0]
"""
    ds = run_sweep(parse_config(text)).dataset
    got = ds["min_amplitude"].values
    mat = read_prony_file(PIB, 1e5).to_creep()
    for i, temp in enumerate((250.0, 255.0)):
        for k, shift in enumerate((0.0, -1.0)):
            p = GrowthParameters.from_flat_spectrum(
                mat, wlf=WLF(17.44, 51.6, 250.0), j0_fext=12e-9, relaxation_time=1e-3,
                temperature=temp, log10_time_shift=shift,
            )  # fmt: skip
            assert got[i, k] == simulate(p, "kv").summary.min_amplitude
    for bad, msg in [
        ('prony = "missing.txt"', "cannot read"),
        ('wlf = "1,2,3"', "need a spectrum"),
        ("equilibrium_modulus = true", "equilibrium_modulus"),
    ]:
        with pytest.raises(ConfigError, match=msg):
            parse_config(f'model = "map"\n[options]\n{bad}\n[axes]\nj0_fext = ["1nm"]\n')
