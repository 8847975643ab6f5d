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


# ---------------------------------------------------------------- one point (issue 18)


def test_equal_ends_give_one_point() -> None:
    for retrace in (True, False):
        zc, d = distance_points(5e-9, 5e-9, 1e-9, retrace=retrace)
        assert zc.tolist() == [5e-9] and d.tolist() == ["approach"]


def _fast(**kw: object) -> TappingSystem:
    return TappingSystem.from_flat(steps_per_period=64, periods_per_point=40, **kw)


@pytest.mark.parametrize("kind", ["rigid", "kelvin-voigt"])
def test_a_single_point_is_that_point_of_a_longer_curve(kind: str) -> None:
    """From rest, every point of a curve is computed on its own: the single point at zc is the
    curve's point at zc to the bit; carried, the single point at zc_start is the first point
    of any curve starting there (the same starting state, the free oscillation)."""
    s = _fast(kind=kind)
    curve = approach_retract(s, 11e-9, 7e-9, 1e-9, retrace=False, from_rest=True)
    for k in (0, 2, 4):
        one = approach_retract(s, curve.zc[k], curve.zc[k], 1e-9, from_rest=True)
        assert one.zc.size == 1
        for name in ("amplitude", "phase_deg", "max_force", "dissipated_energy", "height"):
            assert getattr(one, name)[0] == getattr(curve, name)[k], name
    carried = approach_retract(s, 9e-9, 6e-9, 1e-9)
    first = approach_retract(s, 9e-9, 9e-9, 0.5e-9)
    assert first.amplitude[0] == carried.amplitude[0]
    assert first.phase_deg[0] == carried.phase_deg[0]


def test_a_single_far_point_is_the_free_oscillation() -> None:
    """The independent check: far from the surface the lever oscillates at A_f with the free
    phase (90° at resonance)."""
    s = _fast()
    r = approach_retract(s, 200e-9, 200e-9, 1e-9)
    assert r.amplitude[0] == pytest.approx(s.free_amplitude, rel=1e-3)
    assert r.phase_deg[0] == pytest.approx(s.free_phase_deg, abs=0.05)


def test_cli_single_point(tmp_path: object) -> None:
    import json

    from click.testing import CliRunner

    from tapgrowth.cli import main

    res = CliRunner().invoke(
        main,
        ["dynamics", "approach-retract", "--zc-start", "8nm", "--zc-stop", "8nm",
         "--periods-per-point", "40", "--steps-per-period", "64", "--json"],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    pts = json.loads(res.stdout)["points"]
    want = approach_retract(_fast(), 8e-9, 7e-9, 1e-9).points()[0]
    assert len(pts) == 1 and pts[0] == pytest.approx(want)


# ---------------------------------------------------------------- the repulsive peak


def test_peak_repulsive_force_is_the_largest_force_on_the_tip() -> None:
    """max_force is the signed force of largest magnitude; peak_repulsive_force the largest
    signed force (the literature's peak force).  Rigid DMT without damping: F(d) falls from
    d = 0 to its minimum −HR/(6a0²) at a0 and rises towards 0 beyond, so over a cycle the
    largest force is F at the smallest gap (tapping) and, out of contact, F at the largest gap
    d_max ≈ zc + mean deflection + A (a harmonic motion); both against tip_sample_force."""
    from tapgrowth.dynamics import tip_sample_force

    s = _fast(effective_modulus=1e9)
    r = approach_retract(s, 14e-9, 6e-9, 1e-9, retrace=False)
    touching = r.contact_fraction > 0
    assert touching.any() and (~touching).any()
    f_near = tip_sample_force(r.min_gap, s.contact, s.tip)
    f_far = tip_sample_force(r.zc + r.mean_deflection + r.amplitude, s.contact, s.tip)
    rep = f_near > 0  # then F(d_min) > 0 > F(d_max): the largest force, at the same step
    assert rep.any()
    np.testing.assert_allclose(r.peak_repulsive_force[rep], f_near[rep], rtol=1e-9)
    np.testing.assert_allclose(
        r.peak_repulsive_force[~rep], np.maximum(f_near, f_far)[~rep], rtol=2e-2
    )
    assert np.all(r.peak_repulsive_force >= r.max_force)
    pos = r.max_force > 0
    np.testing.assert_array_equal(r.peak_repulsive_force[pos], r.max_force[pos])
    # a light tap: the adhesion outweighs the repulsion, max_force is the negative one
    light = touching & (r.max_force < 0)
    assert light.any() and np.all(r.peak_repulsive_force[light] > r.max_force[light])
    for p, f in zip(r.points(), r.peak_repulsive_force, strict=True):
        assert p["peak_repulsive_force_N"] == float(f)
