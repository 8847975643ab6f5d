"""Spectroscopy protocol, results, ramp and the growth comparison."""

from __future__ import annotations

import numpy as np
import pytest

from tapgrowth.dynamics import Numerics, TappingSystem, approach_retract, distance_points, ramp
from tapgrowth.dynamics.growth_comparison import compare_growth, fig7_system
from tapgrowth.dynamics.params import ContactModel, Surface


def test_distance_points_directions() -> None:
    zc, d = distance_points(5e-9, 3e-9, 1e-9, retrace=True)
    np.testing.assert_allclose(zc, [5e-9, 4e-9, 3e-9, 4e-9, 5e-9])
    assert list(d) == ["approach"] * 3 + ["retract"] * 2
    with pytest.raises(ValueError, match="zc_step"):
        distance_points(5e-9, 3e-9, 0.0)


def test_parameter_validation_names_the_field() -> None:
    with pytest.raises(ValueError, match="effective_modulus"):
        ContactModel(effective_modulus=-1.0)
    with pytest.raises(ValueError, match="glassy_compliance"):
        Surface(kind="sls", compliance=1.0, glassy_compliance=2.0)
    with pytest.raises(ValueError, match="kind"):
        Surface(kind="jelly")
    with pytest.raises(ValueError, match="steps_per_period"):
        Numerics(steps_per_period=4)


def test_state_is_carried_hysteresis_appears_and_results_convert() -> None:
    """A_f = 2 nm with the paper's drive below resonance: bistable, the retract branch stays
    on the large-amplitude state the approach jumped to (zc = 4 nm)."""
    s = TappingSystem(
        free_amplitude=2e-9, numerics=Numerics(steps_per_period=64, periods_per_point=400)
    )
    r = approach_retract(s, 4.4e-9, 2.4e-9, 0.4e-9)
    n = r.zc.size // 2
    app, ret = r.amplitude[: n + 1], r.amplitude[n:][::-1]
    assert np.max(np.abs(app - ret)) > 0.3 * 2e-9
    df = r.to_dataframe()
    assert len(df) == r.zc.size and "phase_deg" in df
    ds = r.to_xarray()
    assert ds["amplitude"].attrs["units"] == "m"


def test_ramp_far_from_surface_is_free() -> None:
    s = TappingSystem(free_amplitude=10e-9, numerics=Numerics(steps_per_period=64))
    r = ramp(s, 100e-9, 1e-3, 50 * s.cantilever.period)
    assert r.amplitude.size == 50
    np.testing.assert_allclose(r.amplitude, 10e-9, rtol=1e-3)
    np.testing.assert_allclose(np.diff(r.piezo), 1e-3 * s.cantilever.period, rtol=1e-9)


def test_fig7_mapping_and_growth_comparison() -> None:
    s = fig7_system(10e-9, steps_per_period=64)
    assert s.surface.compliance * s.tip.force_at_contact == pytest.approx(15e-9)
    c = compare_growth(s, duration=3e-3, with_core=False)
    # the attraction raises a protuberance, so the amplitude dips below A_f
    assert c.summary["max_height_m"] > 1e-9
    assert c.summary["min_amplitude_m"] < 9e-9
    # for the rectangular law the surface feels exactly F_ext times the time within d_c
    f_ext = s.contact.step_force_for(s.tip)
    np.testing.assert_allclose(
        c.simulation.attractive_force,
        f_ext * c.simulation.residence_fraction,
        rtol=0.05,
        atol=1e-11,
    )


def test_package_doctest_and_docs_example_run() -> None:
    import doctest
    import re
    from pathlib import Path

    import tapgrowth.dynamics as dyn

    res = doctest.testmod(dyn)
    assert res.attempted > 0 and res.failed == 0
    text = (Path(__file__).parents[2] / "docs" / "dynamics.md").read_text()
    block = re.search(r"```python\n(.*?)```", text, re.S)
    assert block is not None
    exec(compile(block.group(1).replace("print(", "len("), "dynamics.md", "exec"), {})
