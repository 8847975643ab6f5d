"""The dynamics sweep adapter passes a Prony spectrum (a file or two lists) and eigenmode
lists to the simulator: a sweep over the equilibrium modulus on a generalized-Maxwell
surface with three modes equals the curves computed directly, point by point."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from tapgrowth.dynamics.spectroscopy import approach_retract
from tapgrowth.dynamics.system import TappingSystem
from tapgrowth.materials import read_prony_file
from tapgrowth.sweep import parse_config, run_sweep
from tapgrowth.sweep._dynamics import summarize_curve
from tapgrowth.sweep.models import ConfigError

PIB = Path(__file__).resolve().parents[1] / "data" / "prony" / "PIB.txt"

MODES = {
    "mode_frequency": [45e3, 280e3, 792e3],
    "mode_stiffness": [5.8, 210.0, 1796.6],
    "mode_quality": [8.0, 20.0, 30.0],
}
TOML = """
model = "dynamics"
[options]
surface = "generalized-maxwell"
{prony}
mode_frequency = "45kHz,280kHz,792kHz"
mode_stiffness = "5.8,210,1796.6"
mode_quality = "8,20,30"
from_rest = true
retrace = false
[fixed]
free_amplitude = "30nm"
tip_radius = "10nm"
hamaker_constant = 2e-19
contact_distance = "0.2nm"
steps_per_period = 128
periods_per_point = 40
zc_start = "20nm"
zc_stop = "16nm"
zc_step = "2nm"
{fixed}
[axes]
{axes}
"""


def _direct(arms: Mapping[str, Any], fixed: dict[str, float], **kw: float) -> dict[str, float]:
    """The summary of the curve computed directly, from the sweep's parsed fixed values."""
    p = {k: v for k, v in fixed.items() if k not in ("zc_start", "zc_stop", "zc_step")}
    s = TappingSystem.from_flat(kind="generalized-maxwell", **arms, **MODES, **p, **kw)
    assert s.n_modes == 3
    res = approach_retract(s, 20e-9, 16e-9, 2e-9, retrace=False, from_rest=True)
    return summarize_curve(res, s.free_amplitude, 2e-9)


def test_sweep_equilibrium_modulus_with_lists() -> None:
    cfg = parse_config(
        TOML.format(
            prony='prony_times = "2e-7,3e-6,5e-5"\nprony_moduli = "3e8,1e8,2e7"',
            fixed="",
            axes='equilibrium_modulus = ["1MPa", "100MPa"]',
        )
    )
    ds = run_sweep(cfg).dataset
    assert ds is not None
    assert not ds["failed"].any(), ds["error"].values
    arms = {"prony_times": (2e-7, 3e-6, 5e-5), "prony_moduli": (3e8, 1e8, 2e7)}
    for i, ge in enumerate((1e6, 1e8)):
        want = _direct(arms, dict(cfg.fixed), equilibrium_modulus=ge)
        for key in ("min_amplitude", "max_force", "max_dissipated_energy"):
            assert float(ds[key].values[i]) == want[key], key
    # a stiffer relaxed modulus pushes harder at the same distances
    assert float(ds["max_force"].values[1]) > float(ds["max_force"].values[0])


def test_sweep_free_amplitude_with_a_prony_file() -> None:
    cfg = parse_config(
        TOML.format(
            prony=f'prony = "{PIB.as_posix()}"',
            fixed='min_arm_time = "3.6ns"',
            axes='free_amplitude = ["24nm", "30nm"]',
        ).replace('free_amplitude = "30nm"\n', "")
    )
    ds = run_sweep(cfg).dataset
    assert ds is not None
    assert not ds["failed"].any(), ds["error"].values
    spectrum = read_prony_file(PIB)
    arms = {"prony_times": spectrum.times, "prony_moduli": spectrum.moduli}
    for i, af in enumerate(cfg.axes[0].values):
        want = _direct(arms, dict(cfg.fixed), free_amplitude=af)
        assert float(ds["min_amplitude"].values[i]) == want["min_amplitude"]
    assert float(ds["min_amplitude"].values[0]) < float(ds["min_amplitude"].values[1])


def test_list_options_take_units() -> None:
    from tapgrowth.sweep._dynamics import _parse_list

    assert _parse_list("prony_times", "0.2us, 3us") == pytest.approx((2e-7, 3e-6), rel=1e-15)
    assert _parse_list("mode_frequency", "45kHz,280e3") == (45e3, 280e3)


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ('surface = "generalized-maxwell"', "needs options.prony"),
        ('prony_times = "1us"', "both or neither"),
        ('prony = "no/such/file.txt"\nprony_times = "1us"', "not both"),
        ('prony = "no/such/file.txt"', "options.prony"),
        ('mode_frequency = "45kHz,280kHz"', "all three lists"),
        ('mode_frequency = "45 parsec"\nmode_stiffness = "1"\nmode_quality = "3"', "mode_freq"),
        ("from_rest = 3", "from_rest"),
    ],
)
def test_bad_options(options: str, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        parse_config(f'model = "dynamics"\n[options]\n{options}\n[axes]\nfree_amplitude = ["6nm"]')


@pytest.mark.parametrize(
    ("options", "fixed", "match"),
    [
        (f'surface = "kelvin-voigt"\nprony = "{PIB.as_posix()}"', "", "options.prony: not read"),
        (f'prony = "{PIB.as_posix()}"', "", "options.prony: not read"),
        ('surface = "rigid"', 'compliance = "2m/N"', "compliance: not read by kind = 'rigid'"),
    ],
)
def test_an_option_the_surface_does_not_read_is_refused(
    options: str, fixed: str, match: str
) -> None:
    """Before, build_system dropped a Prony file given with another surface, and the rigid
    surface took a compliance it never reads."""
    from tapgrowth.errors import TapgrowthError

    with pytest.raises(TapgrowthError, match=match):
        parse_config(
            f'model = "dynamics"\n[options]\n{options}\n[fixed]\n{fixed}\n'
            '[axes]\nfree_amplitude = ["6nm"]'
        )
