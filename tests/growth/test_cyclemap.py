"""The map of Eqs. 12-14 against a plain re-derivation, analytic sums and the paper's figures."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tapgrowth import GrowthParameters
from tapgrowth.growth import simulate

P0 = GrowthParameters()


def _reference_map(p: GrowthParameters, reading: str, n: int) -> np.ndarray:
    """Eqs. 12-14 written out in plain Python, straight from the paper (physical z >= 0 only)."""
    T = p.cantilever.period
    tau = p.polymer.relaxation_time
    af, dc, vp = p.experiment.free_amplitude, p.tip.cutoff_distance, p.experiment.piezo_velocity
    s0 = p.polymer.j0_fext
    h = [0.0]
    z_prev = 0.0
    for k in range(1, n + 1):
        tres = T / math.pi * math.acos(1 - dc / (af - z_prev))  # Eq. 12
        if reading == "literal":
            dh = T / tau * s0 * tres / T * math.exp(-tres / tau)  # Eq. 13
        elif reading == "elapsed":
            dh = T / tau * s0 * tres / T * math.exp(-k * T / tau)
        else:
            dh = (s0 * tres / T - h[-1]) * (1 - math.exp(-T / tau))
        h.append(h[-1] + dh)
        z_prev = h[-1] - k * vp * T  # Eq. 14
    return np.array(h)


@pytest.mark.parametrize("reading", ["literal", "elapsed", "kelvin-voigt"])
def test_map_matches_plain_equations(reading):
    p = P0.replace(duration=50 * P0.cantilever.period)
    r = simulate(p, "map", reading=reading)
    ref = _reference_map(p, reading, len(r.time) - 1)
    assert np.allclose(r.height, ref, rtol=1e-12, atol=1e-22)
    assert np.allclose(r.z, r.height - r.piezo, atol=1e-22)


def test_elapsed_reading_sums_to_eq11_for_a_constant_source():
    """With a negligible protuberance (tiny J0 F_ext), v_p = 0: geometric series -> Eq. 11."""
    p = P0.replace(j0_fext=1e-15, piezo_velocity=0.0, duration=2e-3)
    r = simulate(p, "map", reading="elapsed")
    T, tau = p.cantilever.period, p.polymer.relaxation_time
    s = 1e-15 * math.acos(0.7) / math.pi
    k = np.arange(len(r.time))
    q = math.exp(-T / tau)
    expected = T / tau * s * q * (1 - q**k) / (1 - q)
    assert np.allclose(r.height, expected, rtol=1e-6)
    # and its limit is the full step response S, as Eq. 11 requires (to O(T/tau))
    assert r.height[-1] == pytest.approx(s, rel=0.02)


def test_kelvin_voigt_reading_is_eq11_at_cycle_ends_for_a_constant_source():
    p = P0.replace(j0_fext=1e-15, piezo_velocity=0.0, duration=1e-3)
    r = simulate(p, "map", reading="kelvin-voigt")
    s = 1e-15 * math.acos(0.7) / math.pi
    assert np.allclose(r.height, s * -np.expm1(-r.time / p.polymer.relaxation_time), rtol=1e-6)


def test_literal_reading_grows_without_bound_and_collapses():
    r = simulate(P0, "map", reading="literal")
    assert r.summary.collapsed
    assert np.isfinite(r.summary.collapse_time)
    assert r.summary.collapse_cycle == len(r.time) - 1
    assert np.all(np.isfinite(r.amplitude)) and np.all(np.isfinite(r.height))
    assert r.residence_fraction[-1] == 1.0
    assert r.amplitude[-1] == pytest.approx(P0.tip.cutoff_distance / 2)


def test_collapse_saturate_goes_on():
    p = P0.replace(duration=2e-3)
    r = simulate(p, "map", reading="literal", on_collapse="saturate")
    assert r.summary.collapsed
    assert r.time[-1] >= 2e-3 - p.cantilever.period
    assert np.all(np.isfinite(r.height))
    assert np.all(r.residence_fraction[r.summary.collapse_cycle :] == 1.0)


def test_already_collapsed_at_start():
    r = simulate(P0.replace(free_amplitude=1.2e-9), "map")
    assert r.summary.collapsed and r.summary.collapse_time == 0.0 and len(r.time) == 1


@pytest.mark.parametrize("reading", ["elapsed", "kelvin-voigt"])
def test_fig7_behaviour(reading):
    """Fig. 7: a fast decrease, a minimum, then the return at v_p (slope 1 against the piezo)."""
    r = simulate(P0, "map", reading=reading)  # A_f = 10 nm
    s = r.summary
    assert not s.collapsed
    assert s.min_amplitude < 0.8 * P0.experiment.free_amplitude
    assert math.isfinite(s.recovery_time) and s.recovery_time > s.time_of_min
    i0 = np.searchsorted(r.time, s.time_of_min)
    # the fast part is fast: minimum reached in a few tau_N, recovery is at the piezo's pace
    assert s.time_of_min < 20 * P0.polymer.relaxation_time
    # last stretch before recovery: dA/d(piezo) -> 1 for the elapsed reading (h frozen)
    tail = slice(len(r.time) - 200, len(r.time) - 1)
    slope = np.polyfit(r.piezo[tail], r.amplitude[tail], 1)[0]
    if reading == "elapsed":
        assert slope == pytest.approx(1.0, abs=0.01)
    else:  # the protuberance relaxes as the amplitude recovers: faster than the piezo
        assert slope > 1.0
    assert i0 > 0


def test_smaller_free_amplitude_deeper_minimum():
    drops = []
    for af in (12e-9, 15e-9, 18e-9, 22e-9, 30e-9):
        r = simulate(P0.replace(free_amplitude=af), "map", reading="elapsed")
        assert not r.summary.collapsed
        drops.append(af - r.summary.min_amplitude)
    assert all(a > b for a, b in itertools.pairwise(drops))


@pytest.mark.parametrize(
    "model,opts",
    [("map", {"reading": "elapsed"}), ("map", {"reading": "kelvin-voigt"}), ("kv", {})],
)
def test_fig8_ordering(model, opts):
    """Fig. 8: at v_p = 20 nm/s the minimum is slightly below the one at 400 nm/s."""
    p = P0.replace(j0_fext=14e-9, free_amplitude=15e-9)
    slow = simulate(p.replace(piezo_velocity=20e-9), model, **opts).summary.min_amplitude
    fast = simulate(p.replace(piezo_velocity=400e-9), model, **opts).summary.min_amplitude
    assert slow < fast
    assert (fast - slow) < 0.2 * (15e-9 - fast)  # "slightly"


def test_index_convention_of_line_under_eq12_is_a_one_cycle_shift():
    """Using z_{k-1} = h_{k-1} - k v_p T (as printed) instead of Eq. 14 changes h by O(v_p T)."""
    p = P0.replace(duration=200 * P0.cantilever.period)
    a = simulate(p, "map", reading="elapsed")
    shifted = simulate(
        p.replace(
            free_amplitude=P0.experiment.free_amplitude
            + P0.experiment.piezo_velocity * P0.cantilever.period
        ),
        "map",
        reading="elapsed",
    )
    # shifting every z by v_p T is the same as shifting A_f by v_p T: a ~1e-4 relative effect
    assert np.max(np.abs(a.height - shifted.height)) < 1e-3 * np.max(a.height)
