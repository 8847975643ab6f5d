"""The model-adapter registry: every adapter meets the contract; the dynamics adapter."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from tapgrowth.sweep import ADAPTERS, ConfigError, parse_config, run_sweep
from tapgrowth.sweep._dynamics import summarize_curve


@pytest.mark.parametrize("name", sorted(ADAPTERS))
def test_adapter_contract(name: str) -> None:
    a = ADAPTERS[name]
    assert a.name == name and a.title
    assert len(a.parameters) > 3 and "free_amplitude" in a.parameters
    assert a.parameters["free_amplitude"] == "m"
    for q, spec in a.quantities.items():
        assert spec.kind in ("float", "bool", "int") and spec.doc, q
    a.check_options({})
    a.check_fixed({})
    with pytest.raises(ValueError, match=r"options.bogus"):
        a.check_options({"bogus": 1})


def test_summarize_curve_hysteresis() -> None:
    zc = np.array([14, 13, 12, 11, 10, 11, 12, 13, 14]) * 1e-9
    direction = np.array(["approach"] * 5 + ["retract"] * 4)
    amp = np.array([10, 9.5, 9, 6, 5, 5.8, 8.8, 9.5, 10]) * 1e-9
    res = SimpleNamespace(
        zc=zc,
        direction=direction,
        amplitude=amp,
        max_force=np.array([0.1, -0.2, -0.3, 0.5, 1, 0.4, -0.2, -0.1, 0]) * 1e-9,
        dissipated_energy=np.linspace(0, 1e-19, 9),
        height=np.zeros(9),
        min_gap=np.linspace(5e-9, 1e-9, 9),
    )
    s = summarize_curve(res, 10e-9, 1e-9)
    assert s["min_amplitude"] == 5e-9 and s["min_amplitude_approach"] == 5e-9
    assert s["min_amplitude_retract"] == pytest.approx(5.8e-9)
    assert s["max_hysteresis"] == pytest.approx(0.2e-9)  # at zc = 11 and 12 nm
    assert s["hysteresis_width"] == 0.0  # both below 5 % of A_f
    res.amplitude = amp.copy()
    res.amplitude[5] = 7e-9  # retract branch 1 nm above at zc = 11 nm
    s = summarize_curve(res, 10e-9, 1e-9)
    assert s["max_hysteresis"] == pytest.approx(1e-9)
    assert s["hysteresis_width"] == pytest.approx(1e-9)
    assert s["max_force"] == 1e-9 and s["min_gap"] == 1e-9
    assert math.isclose(s["max_dissipated_energy"], 1e-19)


def test_dynamics_sweep_small() -> None:
    cfg = parse_config("""
model = "dynamics"
[options]
surface = "kelvin-voigt"
[fixed]
periods_per_point = 40
steps_per_period = 32
relaxation_time = "100us"
zc_step = "2nm"
[axes]
free_amplitude = ["6nm", "10nm"]
""")
    ds = run_sweep(cfg).dataset
    assert ds is not None and not ds["failed"].any(), ds["error"].values
    assert ds["min_amplitude"].attrs["units"] == "m"
    assert (ds["min_amplitude"] < ds["free_amplitude"]).all()
    assert (ds["max_height"] >= 0).all()


def test_dynamics_bad_config() -> None:
    with pytest.raises(ConfigError, match=r"options.surface = 'rubber'"):
        parse_config(
            'model = "dynamics"\n[options]\nsurface = "rubber"\n[axes]\nfree_amplitude = ["6nm"]'
        )
    with pytest.raises(ConfigError, match=r"fixed: .*steps_per_period"):
        parse_config(
            'model = "dynamics"\n[fixed]\nsteps_per_period = 2\n[axes]\nfree_amplitude = ["6nm"]'
        )
