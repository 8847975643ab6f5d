"""Two and three flexural eigenmodes over the point-mass surfaces (rigid, Kelvin-Voigt, SLS):
against scipy's DOP853 of the same modal equations with the contact switch as an event, the
energy balance, the limits (one mode ⇒ the point-mass kernels to round-off; stiff higher
modes ⇒ one mode), and one mode given as lists ⇒ today's simulator to the bit."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner
from modes_reference import reference_modes

from tapgrowth.cli import main
from tapgrowth.dynamics import integrator as ig
from tapgrowth.dynamics.spectroscopy import approach_retract, ramp
from tapgrowth.dynamics.system import TappingSystem
from tapgrowth.errors import ParameterError

# the default lever as the first mode; the second and third at the free-beam ratios
# 6.27 and 17.6 of the frequency (stiffness × the ratio squared), higher Q
THREE = {
    "mode_frequency": [293.23e3, 6.27 * 293.23e3, 17.6 * 293.23e3],
    "mode_stiffness": [40.0, 40.0 * 6.27**2, 40.0 * 17.6**2],
    "mode_quality": [450.0, 600.0, 900.0],
}
TWO = {k: v[:2] for k, v in THREE.items()}


def _system(modes: dict[str, list[float]], **kw: Any) -> TappingSystem:
    return TappingSystem.from_flat(
        **{"effective_modulus": 1e9, "drive_frequency": 292.57e3, **modes, **kw}
    )


def _kernel_point(s: TappingSystem, zc: float, n_per: int, n_avg: int) -> dict[str, float]:
    a = s.kernel_args()
    out = np.empty((1, ig.N_OUT))
    ig.run_segments(
        s.free_state(), np.array([zc]), 0.0, n_per, n_per - n_avg, n_avg,
        s.numerics.steps_per_period, out=out, **a,
    )  # fmt: skip
    x, y = out[0, ig.COL_X], out[0, ig.COL_Y]
    return {
        "amplitude": math.hypot(x, y),
        "phase_deg": math.degrees(math.atan2(y, x)),
        "e_ts": out[0, ig.COL_E_TS],
        "e_drive": out[0, ig.COL_E_DRIVE],
        "e_damp": out[0, ig.COL_E_DAMP],
        "contact": out[0, ig.COL_CONTACT],
    }


# low quality factors: the lever is steady over the demodulated periods, whose rectangle
# sums are then spectrally accurate (over a transient they are first order in the step)
LOW_Q = {"mode_quality": [10.0, 30.0, 60.0]}


@pytest.mark.parametrize(
    ("kind", "modes"),
    [("rigid", THREE), ("kelvin-voigt", TWO)],
    ids=["rigid-three-modes", "kelvin-voigt-two-modes"],
)
def test_against_scipy_events(kind: str, modes: dict[str, list[float]]) -> None:
    """60 periods from the free state, tapping: amplitude, phase, dissipated energy, drive
    input and damping loss of the last 10 against DOP853 with the contact switch as an event
    (the Lawson steps split at the switch: about fourth order, so 1024 steps suffice)."""
    kw: dict[str, Any] = {"kind": kind, "steps_per_period": 1024}
    if kind == "kelvin-voigt":
        kw |= {"compliance": 0.5, "relaxation_time": 20e-6}
    n = len(modes["mode_quality"])
    s = _system({**modes, "mode_quality": LOW_Q["mode_quality"][:n]}, **kw)
    zc = 0.85 if kind == "rigid" else 0.95
    ref = reference_modes(s.kernel_args(), s.free_state(), zc, 60, 10)
    got = _kernel_point(s, zc, 60, 10)
    assert got["contact"] > 0.02  # the point taps
    assert got["amplitude"] == pytest.approx(ref["amplitude"], rel=1e-7)
    assert got["phase_deg"] == pytest.approx(ref["phase_deg"], abs=1e-6)
    for key in ("e_drive", "e_damp"):
        assert got[key] == pytest.approx(ref[key], rel=1e-7), key
    # the DMT contact is conservative (e_ts ~ 0 over the rigid surface): absolute, on the
    # scale of the energy that flows through the lever
    assert got["e_ts"] == pytest.approx(ref["e_ts"], abs=1e-7 * ref["e_drive"])


def test_converges_at_fourth_order() -> None:
    """Halving the step divides the amplitude error against DOP853 by more than 8."""
    zc = 0.85
    modes = {**THREE, **LOW_Q}
    s = _system(modes)
    ref = reference_modes(s.kernel_args(), s.free_state(), zc, 60, 10)["amplitude"]
    errs = [
        abs(_kernel_point(_system(modes, steps_per_period=n), zc, 60, 10)["amplitude"] - ref)
        for n in (256, 512)
    ]
    assert errs[1] < errs[0] / 8.0


def test_steady_state_energy_balance() -> None:
    """In the steady state the drive input on the first mode equals the damping loss of all
    modes plus the tip-sample dissipation (a low-Q lever, steady in a few hundred periods)."""
    low_q = {**TWO, "mode_quality": [20.0, 40.0]}
    s = _system(low_q, kind="kelvin-voigt", compliance=0.5, relaxation_time=20e-6,
                steps_per_period=256)  # fmt: skip
    got = _kernel_point(s, 0.9, 400, 20)
    assert got["e_ts"] > 0
    assert got["e_drive"] - got["e_damp"] == pytest.approx(got["e_ts"], rel=1e-4)


@pytest.mark.parametrize(
    ("kind", "law"),
    [("rigid", "vdw-dmt"), ("kelvin-voigt", "rectangular"), ("sls", "jkr")],
)
def test_one_mode_multimode_kernel_is_the_point_mass_kernel(kind: str, law: str) -> None:
    """The multi-mode kernel run with one mode (a row of the modes table) equals the
    point-mass kernel to round-off: the same Lawson stages, summed over one mode."""
    s = TappingSystem.from_flat(kind=kind, force_law=law, steps_per_period=128)
    a = s.kernel_args()
    st1, st2 = s.free_state(), s.free_state()
    out1, out2 = np.empty((1, ig.N_OUT)), np.empty((1, ig.N_OUT))
    ig.run_segments(st1, np.array([0.9]), 0.0, 40, 30, 10, 128, out=out1, **a)
    t = a["tau"]
    ig._MODE_KERNELS[(a["kind"], a["law"])](
        st2, np.array([0.9]), 0.0, (40, 30, 10, 128), tuple(float(v) for v in a["c"]),
        (t, 1.0 / t if t > 0 else 0.0, a["jj"], a["jg"], a["attract_only"]),
        np.array([[a["om"], a["q"], 1.0]]), a["fd"], out2,
    )  # fmt: skip
    assert out1[0, ig.COL_CONTACT] > 0.02
    np.testing.assert_allclose(out2, out1, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(st2, st1, rtol=1e-12, atol=1e-14)


def test_stiff_higher_modes_are_one_mode() -> None:
    """Higher modes a million times stiffer than the first barely move (x_j ~ F/k_j): the
    curve is the one-mode curve."""
    stiff = {**THREE, "mode_stiffness": [40.0, 4e7, 4e7]}
    stiff["mode_frequency"] = [293.23e3, 3 * 293.23e3, 5 * 293.23e3]
    kw: dict[str, Any] = {"kind": "kelvin-voigt", "steps_per_period": 128, "periods_per_point": 80}
    multi = approach_retract(_system(stiff, **kw), 10.5e-9, 8.5e-9, 1e-9, retrace=False)
    one = approach_retract(
        _system({k: v[:1] for k, v in stiff.items()}, **kw), 10.5e-9, 8.5e-9, 1e-9, retrace=False
    )
    assert (one.contact_fraction > 0.02).any()
    np.testing.assert_allclose(multi.amplitude, one.amplitude, rtol=1e-5)
    np.testing.assert_allclose(multi.phase_deg, one.phase_deg, atol=1e-3)
    np.testing.assert_allclose(multi.height, one.height, rtol=1e-4, atol=1e-15)


def test_one_mode_lists_are_todays_simulator_to_the_bit() -> None:
    """One mode given as lists runs the point-mass kernels: every channel bit-identical."""
    kw: dict[str, Any] = {"kind": "kelvin-voigt", "steps_per_period": 64, "periods_per_point": 30}
    a = approach_retract(
        TappingSystem.from_flat(
            mode_frequency=[300e3], mode_stiffness=[40.0], mode_quality=[400.0], **kw
        ),
        10.5e-9, 9e-9, 0.5e-9,
    )  # fmt: skip
    b = approach_retract(
        TappingSystem.from_flat(
            resonance_frequency=300e3, spring_constant=40.0, quality_factor=400, **kw
        ),
        10.5e-9, 9e-9, 0.5e-9,
    )  # fmt: skip
    for name in ("amplitude", "phase_deg", "max_force", "dissipated_energy", "height", "virial"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_ramp_with_modes() -> None:
    """The continuous ramp takes the modes too; far from the surface the higher modes stay
    at rest and the amplitude is the free one."""
    s = _system(TWO, steps_per_period=128)
    r = ramp(s, 40e-9, 1e-6, 30 * s.cantilever.period)
    np.testing.assert_allclose(r.amplitude[-5:], s.free_amplitude, rtol=1e-3)


def test_bad_modes() -> None:
    with pytest.raises(ParameterError, match="Lawson"):
        _system(TWO, scheme="rk4")
    with pytest.raises(ParameterError, match="highest mode"):
        _system(THREE, steps_per_period=64)


def test_cli_kelvin_voigt_three_modes() -> None:
    res = CliRunner().invoke(
        main,
        [
            "dynamics", "approach-retract", "--surface", "kelvin-voigt",
            "--mode-frequency", "293.23kHz,1838.5kHz,5160.8kHz",
            "--mode-stiffness", "40,1572.5,12390", "--mode-quality", "450,600,900",
            "--drive-frequency", "292.57kHz", "--steps-per-period", "128",
            "--periods-per-point", "60", "--zc-start", "11nm", "--zc-stop", "9nm",
            "--zc-step", "1nm", "--no-retrace", "--json",
        ],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    pts = json.loads(res.stdout)["points"]
    assert len(pts) == 3
    s = TappingSystem.from_flat(
        kind="kelvin-voigt", mode_frequency=[293.23e3, 1838.5e3, 5160.8e3],
        mode_stiffness=[40.0, 1572.5, 12390.0], mode_quality=[450.0, 600.0, 900.0],
        drive_frequency=292.57e3, steps_per_period=128, periods_per_point=60,
    )  # fmt: skip
    assert s.n_modes == 3
    api = approach_retract(s, 11e-9, 9e-9, 1e-9, retrace=False)
    assert [p["amplitude_m"] for p in pts] == pytest.approx(list(api.amplitude), rel=1e-12)
