"""The generalized-Maxwell surface and the eigenmodes: against an independent scipy
integration of the same equations (every contact switch an event), the Cleveland energy
balance, the limits (one fast/slow arm ⇒ elastic Hertz-DMT of the rigid-surface simulator;
G_i → 0 ⇒ free), the two spectroscopy protocols and the CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner
from maxwell_reference import reference_point

from tapgrowth.cli import main
from tapgrowth.dynamics import integrator as ig
from tapgrowth.dynamics.maxwell import N_OUT_MAXWELL, arm_coefficients, run_maxwell
from tapgrowth.dynamics.spectroscopy import approach_retract, run_points
from tapgrowth.dynamics.system import TappingSystem
from tapgrowth.errors import ParameterError

DATA = Path(__file__).resolve().parents[1] / "data" / "prony"

# a three-arm series with an equilibrium modulus, on a low-Q lever (steady in tens of periods)
ARMS = {"prony_times": (2e-7, 3e-6, 5e-5), "prony_moduli": (3e8, 1e8, 2e7)}
BASE: dict[str, Any] = {
    "kind": "generalized-maxwell",
    "equilibrium_modulus": 1e6,
    "free_amplitude": 30e-9,
    "tip_radius": 10e-9,
    "hamaker_constant": 2e-19,
    "contact_distance": 0.2e-9,
    "resonance_frequency": 45e3,
    "spring_constant": 5.8,
    "quality_factor": 8.0,
}


def _system(**kw: Any) -> TappingSystem:
    """The test system; a keyword given as None removes that entry of BASE."""
    values = {k: v for k, v in {**BASE, **ARMS, **kw}.items() if v is not None}
    return TappingSystem.from_flat(**values)


def _kernel_point(s: TappingSystem, zc: float, n_per: int, n_avg: int) -> dict[str, float]:
    """One point from rest through the compiled kernel (scaled units)."""
    a = s.maxwell_args()
    out = np.zeros((1, N_OUT_MAXWELL))
    run_maxwell(
        s.rest_state(), np.zeros(a["gc"].size), np.array([zc]), n_per, n_per - n_avg, n_avg,
        s.numerics.steps_per_period, out=out, **a,
    )  # fmt: skip
    x, y = out[0, ig.COL_X], out[0, ig.COL_Y]
    return {
        "amplitude": math.hypot(x, y),
        "phase_deg": math.degrees(math.atan2(y, x)),
        "e_ts": out[0, ig.COL_E_TS],
        "peak": out[0, ig.COL_PEAK_FORCE],
        "e_drive": out[0, ig.COL_E_DRIVE],
        "e_damp": out[0, ig.COL_E_DAMP],
        "contact": out[0, ig.COL_CONTACT],
    }


@pytest.mark.parametrize(
    ("modes", "arms"),
    [
        ({}, ARMS),
        # one arm and G_e: the standard linear solid
        ({}, {"prony_times": (3e-6,), "prony_moduli": (2e8,)}),
        (
            {
                "mode_frequency": [45e3, 280e3],
                "mode_stiffness": [5.8, 210.0],
                "mode_quality": [8.0, 20.0],
                "resonance_frequency": None,
                "spring_constant": None,
                "quality_factor": None,
            },
            ARMS,
        ),
    ],
    ids=["three-arms", "one-arm-sls", "two-modes"],
)
def test_against_scipy_events(modes: dict[str, Any], arms: dict[str, Any]) -> None:
    """The kernel converges to scipy's DOP853 with the switches as events: amplitude, phase,
    dissipated energy and peak force of the 5 last of 40 periods from rest, in contact."""
    s = _system(**arms, **modes, steps_per_period=2048)
    zc = 18e-9 / s.free_amplitude
    ref = reference_point(s.maxwell_args(), zc, 40, 5)
    got = _kernel_point(s, zc, 40, 5)
    assert got["contact"] > 0.02  # the point taps
    assert got["amplitude"] == pytest.approx(ref["amplitude"], rel=2e-5)
    assert got["phase_deg"] == pytest.approx(ref["phase_deg"], abs=2e-3)
    # the switches are located to a step (first order): 0.4 % on the energy at 2048 steps
    assert got["e_ts"] == pytest.approx(ref["e_ts"], rel=5e-3)
    if arms is ARMS:  # with one arm the tension at release and the repulsion are near equal:
        # the signed peak of largest magnitude is then either of them
        assert got["peak"] == pytest.approx(ref["peak"], rel=2e-3)


def test_second_order_convergence() -> None:
    """Halving the step divides the amplitude error against the reference by about 4 (or
    more: the switch error is first order in Δ but of small weight)."""
    s = _system()
    zc = 18e-9 / s.free_amplitude
    ref = reference_point(s.maxwell_args(), zc, 40, 5)["amplitude"]
    errs = [
        abs(_kernel_point(_system(steps_per_period=n), zc, 40, 5)["amplitude"] - ref)
        for n in (256, 512)
    ]
    assert errs[1] < errs[0] / 3.0


def test_energy_balance_and_cleveland() -> None:
    """In the steady state the drive input equals the cantilever's damping plus the
    tip-sample dissipation, and E_ts = (πkA/Q)(A_0 sin φ − A) (Cleveland et al., Appl. Phys.
    Lett. 72, 2613 (1998), drive at resonance; scaled k = A_0 = 1)."""
    s = _system(steps_per_period=512)
    got = _kernel_point(s, 18e-9 / s.free_amplitude, 400, 5)
    e_ts = got["e_ts"]
    assert e_ts > 0
    assert got["e_drive"] - got["e_damp"] == pytest.approx(e_ts, rel=1e-4)
    a, phi = got["amplitude"], math.radians(got["phase_deg"])
    q = s.cantilever.quality_factor
    cleveland = math.pi * a * (math.sin(phi) - a) / q
    assert cleveland == pytest.approx(e_ts, rel=0.03)


@pytest.mark.parametrize("tau", [1e-12, 1e3], ids=["fast-arm", "slow-arm"])
def test_one_arm_limits_are_elastic_hertz(tau: float) -> None:
    """An arm much faster than the step relaxes at once (only G_e remains); one much slower
    than the run never relaxes (G_e + G_1): an elastic Hertz-DMT contact, E* = 4G (ν = 1/2),
    the law of the rigid-surface simulator with the gap measured from a0 (zc shifted by a0)."""
    ge, g1 = 5e7, 1.5e8
    s = _system(
        prony_times=(tau,), prony_moduli=(g1,), equilibrium_modulus=ge, steps_per_period=1024
    )
    g_eff = ge if tau < 1e-9 else ge + g1
    zc = 18e-9
    res = approach_retract(s, zc, zc - 1e-9, 1e-9, retrace=False, from_rest=True)
    rigid = TappingSystem.from_flat(
        kind="rigid",
        effective_modulus=4.0 * g_eff,
        **{k: v for k, v in BASE.items() if k not in ("kind", "equilibrium_modulus")},
        steps_per_period=1024,
    )
    ref = approach_retract(rigid, zc + 0.2e-9, zc - 0.8e-9, 1e-9, retrace=False, from_rest=True)
    assert res.contact_fraction[0] > 0.02
    np.testing.assert_allclose(res.amplitude, ref.amplitude, rtol=3e-4)
    np.testing.assert_allclose(res.phase_deg, ref.phase_deg, atol=0.02)
    np.testing.assert_allclose(res.max_force, ref.max_force, rtol=3e-3)


def test_vanishing_moduli_is_free() -> None:
    """G_i → 0 and a negligible Hamaker constant: the lever oscillates freely (A = A_f,
    φ = 90° at resonance), the tip sinking into the surface without force."""
    s = _system(prony_moduli=(1e-6, 1e-6, 1e-6), equilibrium_modulus=0.0, hamaker_constant=1e-30)
    res = approach_retract(s, 20e-9, 19e-9, 1e-9, retrace=False)
    np.testing.assert_allclose(res.amplitude, s.free_amplitude, rtol=1e-4)
    np.testing.assert_allclose(res.phase_deg, 90.0, atol=0.01)
    assert (res.height < -5e-9).all()  # pushed down without resistance


def test_higher_modes_far_from_surface_stay_at_rest() -> None:
    """Out of reach of the surface the undriven higher modes stay at rest: the three-mode
    lever demodulates to the free first mode."""
    s = _system(
        mode_frequency=[45e3, 280e3, 792e3],
        mode_stiffness=[5.8, 210.0, 1796.6],
        mode_quality=[8.0, 340.0, 500.0],
        resonance_frequency=None,
        spring_constant=None,
        quality_factor=None,
        steps_per_period=512,
    )
    assert s.n_modes == 3
    raw, st = run_points(s, [200e-9])
    assert raw.shape[1] == N_OUT_MAXWELL
    amp = math.hypot(raw[0, ig.COL_X], raw[0, ig.COL_Y])
    assert amp == pytest.approx(1.0, rel=1e-4)
    assert np.all(np.abs(st[[1, 2, 4, 5]]) < 1e-6)  # only the weak van der Waals pull


def test_one_mode_lists_reproduce_the_point_mass_simulator() -> None:
    """One mode given as lists is exactly the cantilever of the default options."""
    a = TappingSystem.from_flat(
        kind="kelvin-voigt", mode_frequency=[300e3], mode_stiffness=[40.0], mode_quality=[400.0]
    )
    b = TappingSystem.from_flat(
        kind="kelvin-voigt", resonance_frequency=300e3, spring_constant=40.0, quality_factor=400
    )
    assert a == b


def test_from_rest_points_are_independent() -> None:
    """With ``from_rest`` each point equals a curve of that point alone (any surface)."""
    for s in (
        _system(steps_per_period=128, periods_per_point=60),
        TappingSystem.from_flat(kind="kelvin-voigt", steps_per_period=64, periods_per_point=60),
    ):
        af = s.free_amplitude
        curve = approach_retract(s, af + 1e-9, af - 2e-9, 1e-9, retrace=False, from_rest=True)
        z_last = float(curve.zc[-1])
        last = approach_retract(s, z_last, z_last - 1e-9, 1e-9, retrace=False, from_rest=True)
        assert curve.amplitude[-1] == last.amplitude[0]
        carried = approach_retract(s, af + 1e-9, af - 2e-9, 1e-9, retrace=False)
        assert carried.amplitude[-1] != curve.amplitude[-1]


def test_surface_from_a_relaxation_spectrum() -> None:
    """The materials' spectrum is the surface's one source: a Zener solid G_e + G_1 e^{−t/τ}
    gives one arm and G_e; the PIB file gives its 30 arms."""
    from tapgrowth.dynamics.params import Surface
    from tapgrowth.materials import RelaxationSpectrum

    sls = Surface.from_spectrum(RelaxationSpectrum.standard_linear_solid(1e6, 2.01e8, 3e-6))
    assert sls.kind == "generalized-maxwell"
    assert sls.prony_times == (3e-6,)
    assert sls.prony_moduli == pytest.approx((2e8,))
    assert sls.equilibrium_modulus == 1e6
    pib = Surface.from_spectrum(RelaxationSpectrum.from_file(DATA / "PIB.txt"), min_arm_time=3.6e-9)
    assert len(pib.prony_times) == 30 and len(pib.kept_arms()[0]) == 25


def test_arm_coefficients_exact_for_linear_input() -> None:
    """The first-order-hold update solves y' = (g − y)/τ exactly for linear g, every Δ/τ."""
    tau = np.array([1e-4, 0.3, 1.0, 50.0, 1e6])
    du = 0.7
    e, b, c = arm_coefficients(tau, du)
    y0, g0, g1 = 0.3, -0.2, 0.9
    s = (g1 - g0) / du
    exact = g1 - s * tau + (y0 - g0 + s * tau) * np.exp(-du / tau)
    np.testing.assert_allclose(e * y0 + b * g0 + c * (g1 - g0), exact, rtol=1e-9, atol=1e-12)


def test_point_mass_kernels_refuse_the_maxwell_surface() -> None:
    s = _system()
    with pytest.raises(ParameterError, match="maxwell_args"):
        s.kernel_args()


def test_slow_ramp_is_the_point_by_point_curve() -> None:
    """A continuous approach ramp over the generalized-Maxwell surface tends to the
    stepwise curve (state carried, each point settled) as the ramp slows: the amplitude at
    the points' distances differs by less than 0.1 % at 0.02 nm per period, and by less than
    0.6 of that at a quarter of the speed (the lag of the settling lever falls with the
    speed; a floor of about 1e-4 is the cycle-to-cycle scatter of the contacts detected at
    the step ends)."""
    from tapgrowth.dynamics.spectroscopy import ramp

    s = _system(steps_per_period=256, periods_per_point=100)
    zc = np.array([22e-9, 20e-9, 18e-9, 16e-9])
    steps = approach_retract(s, 22e-9, 16e-9, 2e-9, retrace=False)
    assert steps.contact_fraction[-1] > 0.02  # the last points tap
    f = s.cantilever.drive_frequency
    errs = []
    for periods in (500, 2000):
        r = ramp(s, 24e-9, -10e-9 * f / periods, periods / f)
        assert r.indentation_onset is not None and r.indentation_onset.max() > 0
        amp = np.interp(zc, r.zc[::-1], r.amplitude[::-1])
        errs.append(float(np.max(np.abs(amp / steps.amplitude - 1.0))))
    assert errs[0] < 1e-3
    assert errs[1] < 0.6 * errs[0]


def test_indentation_of_the_point_mass_surfaces_is_a0_minus_min_gap() -> None:
    s = TappingSystem.from_flat(kind="rigid", steps_per_period=64, periods_per_point=60)
    res = approach_retract(s, 9e-9, 8e-9, 1e-9, retrace=False)
    a0 = s.tip.contact_distance
    expected = np.maximum(a0 - res.min_gap, 0.0)
    np.testing.assert_array_equal(res.max_indentation(a0), expected)
    assert res.indentation_onset is None
    assert [p["max_indentation_m"] for p in res.points()] == list(expected)


def test_bad_inputs() -> None:
    with pytest.raises(ParameterError, match="same length"):
        _system(prony_times=(1e-6,), prony_moduli=(1e8, 2e8))
    with pytest.raises(ParameterError, match="G_e"):
        _system(prony_moduli=(0.0, 0.0, 0.0), equilibrium_modulus=0.0)
    with pytest.raises(ParameterError, match="Lawson"):  # the modes over a point-mass surface
        TappingSystem.from_flat(
            kind="rigid", mode_frequency=[1e5, 6e5], mode_stiffness=[1, 40], mode_quality=[9, 9],
            scheme="rk4",
        )  # fmt: skip
    with pytest.raises(ParameterError, match="one length"):
        _system(mode_frequency=[1e5, 6e5], mode_stiffness=[1], mode_quality=[9, 9])
    with pytest.raises(ParameterError, match="highest mode"):
        _system(
            mode_frequency=[45e3, 792e3], mode_stiffness=[5.8, 1800.0], mode_quality=[8, 9],
            resonance_frequency=None, spring_constant=None, quality_factor=None,
            steps_per_period=64,
        )  # fmt: skip


PIB_OPTS = [
    "dynamics", "approach-retract", "--surface", "generalized-maxwell",
    "--prony", str(DATA / "PIB.txt"), "--min-arm-time", "3.6ns",
    "--mode-frequency", "45kHz,280kHz,792kHz", "--mode-stiffness", "5.8,210,1796.6",
    "--mode-quality", "167,340,500", "--free-amplitude", "350nm", "--tip-radius", "10nm",
    "--hamaker-constant", "2e-19", "--contact-distance", "0.2nm",
    "--steps-per-period", "120", "--periods-per-point", "600", "--averaging-periods", "10",
    "--zc-start", "335nm", "--zc-stop", "200nm", "--zc-step", "135nm", "--no-retrace",
]  # fmt: skip


def test_cli_pib_three_modes_from_rest() -> None:
    """The published three-mode PIB setup through the CLI: the JSON gains the literature's
    maximum indentation and virial; amplitude falls and indentation grows as zc decreases."""
    res = CliRunner().invoke(main, [*PIB_OPTS, "--from-rest", "--json"])
    assert res.exit_code == 0, res.output
    pts = json.loads(res.stdout)["points"]
    assert len(pts) == 2
    assert {"max_indentation_m", "virial_J"} <= set(pts[0])
    assert pts[1]["amplitude_m"] < pts[0]["amplitude_m"] < 350e-9
    assert 0 < pts[0]["max_indentation_m"] < pts[1]["max_indentation_m"] < 100e-9
    assert pts[0]["virial_J"] < 0  # attractive-dominated average, as the published tables


def test_cli_bad_prony_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.txt"
    bad.write_text("# tau G\n1e-6 1e8 3\n")
    res = CliRunner().invoke(main, [*PIB_OPTS[:4], "--prony", str(bad)])
    assert res.exit_code == 2
    assert "bad.txt" in res.output
    res = CliRunner().invoke(main, PIB_OPTS[:4])
    assert res.exit_code == 2
    assert "--prony" in res.output


def test_tables_carry_the_maxwell_indentation() -> None:
    """The DataFrame and xarray of a generalized-Maxwell curve carry ``indentation_onset``."""
    s = _system(steps_per_period=128, periods_per_point=40)
    res = approach_retract(s, 18e-9, 17e-9, 1e-9, retrace=False)
    df = res.to_dataframe()
    assert "indentation_onset" in df.columns and df.attrs["units"]["indentation_onset"] == "m"
    assert res.to_xarray()["indentation_onset"].attrs["units"] == "m"
