"""The continuous model for a polymer with a creep spectrum: one Kelvin-Voigt element per
retardation time, the glassy part instantaneous (an algebraic equation for h)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from tapgrowth import GrowthParameters
from tapgrowth.growth import _common, _n_cycles, simulate
from tapgrowth.growth.continuous import _height, run_continuous_spectrum
from tapgrowth.growth.source import SP_GAIN, evaluate_source
from tapgrowth.materials import CreepSpectrum
from tapgrowth.params import SpectrumPolymer
from tapgrowth.physics import residence_fraction

P0 = GrowthParameters()
THREE = CreepSpectrum((1e-9, 3e-9, 2e-9), (2e-6, 5e-5, 4e-4), 0.5e-9)


def _with(params: GrowthParameters, spectrum: CreepSpectrum | None) -> GrowthParameters:
    pol = SpectrumPolymer(
        **{f.name: getattr(params.polymer, f.name) for f in dataclasses.fields(params.polymer)}
    )
    return dataclasses.replace(params, polymer=dataclasses.replace(pol, spectrum=spectrum))


def _radau(p: GrowthParameters, t_eval: np.ndarray) -> np.ndarray:
    """scipy's Radau (rtol 1e-11) on λ_i h_i' = w_i S − h_i with the glassy part solved by
    brentq at every evaluation: h = w_g S(h − v_p t) + Σ h_i."""
    w, lam, wg = p.polymer.creep_elements()
    wv, lv = np.asarray(w), np.asarray(lam)
    af, dc, vp = p.experiment.free_amplitude, p.tip.cutoff_distance, p.experiment.piezo_velocity
    s0 = p.polymer.j0_fext

    def source(z: float) -> float:
        amp, gap = (af, -z) if z < 0 else (af - z, 0.0)
        return s0 * float(residence_fraction(amp, dc, gap))

    def height(hsum: float, t: float) -> float:
        if wg == 0.0:
            return hsum
        g = lambda x: x - hsum - wg * source(x - vp * t)  # noqa: E731
        return float(brentq(g, hsum, hsum + wg * s0 + 1e-30, xtol=1e-30, rtol=1e-15))

    def rhs(t_us: float, y: np.ndarray) -> np.ndarray:  # h in nm, t in µs
        t, hv = t_us * 1e-6, y * 1e-9
        s = source(height(float(hv.sum()), t) - vp * t)
        return np.asarray((wv * s - hv) / lv * 1e-6 / 1e-9)

    sol = solve_ivp(
        rhs,
        (0, t_eval[-1] * 1e6),
        np.zeros(wv.size),
        method="Radau",
        t_eval=t_eval * 1e6,
        rtol=1e-11,
        atol=1e-13,
    )
    ys = sol.y.T * 1e-9
    return np.array([height(float(ys[k].sum()), t) for k, t in enumerate(t_eval)])


def _n_steps(p: GrowthParameters) -> int:
    c = _common(p, "rectangular", "physical")
    n, stop = _n_cycles(p)
    w, lam, wg = p.polymer.creep_elements()
    out = run_continuous_spectrum(
        n, 0, p.cantilever.period, np.asarray(w), np.asarray(lam), wg,
        p.experiment.piezo_velocity, c["sp"], 0, 0, stop, False,
    )  # fmt: skip
    return int(out[7])


@pytest.mark.parametrize("steps", [0, 1, 4])
@pytest.mark.parametrize("static_force", ["rectangular", "exact", "linearized"])
@pytest.mark.parametrize(
    "extra", [{}, {"derjaguin": True}, {"stiffness": "cylinder"}, {"continuation": "printed"}]
)
def test_one_element_spectrum_is_the_kelvin_voigt_model_to_the_bit(
    steps: int, static_force: str, extra: dict[str, object]
) -> None:
    p = P0.replace(free_amplitude=8e-9, duration=3e-3)
    ref = simulate(p, "kv", steps_per_cycle=steps, static_force=static_force, **extra)
    # any amplitude and time: the spectrum is a shape, scaled to j0_fext and τ_N
    one = _with(p, CreepSpectrum.kelvin_voigt(3.7e-9, 1.234))
    got = simulate(one, "kv", steps_per_cycle=steps, static_force=static_force, **extra)
    for name in ("time", "height", "z", "amplitude", "residence_fraction"):
        np.testing.assert_array_equal(getattr(got, name), getattr(ref, name))
    assert got.summary == ref.summary


def test_one_element_collapse_is_the_kelvin_voigt_collapse() -> None:
    p = P0.replace(piezo_velocity=20e-9)  # avalanches
    ref = simulate(p, "kv")
    got = simulate(_with(p, CreepSpectrum.kelvin_voigt(1.0, 1.0)), "kv")
    assert ref.summary.collapsed
    np.testing.assert_array_equal(got.height, ref.height)
    assert got.summary.collapse_time == ref.summary.collapse_time


@pytest.mark.parametrize("af", [10e-9, 22e-9])
def test_three_elements_and_glassy_match_radau(af: float) -> None:
    p = _with(P0.replace(free_amplitude=af, duration=2.5e-3), THREE)
    r = simulate(p, "kv")
    ref = _radau(p, r.time[1:])  # sample 0 is the state before the tip acts (h = 0)
    assert r.height[0] == 0.0
    assert np.max(np.abs(r.height[1:] - ref)) < 1e-6 * np.max(ref)


def test_an_element_far_faster_than_the_step_is_the_glassy_part() -> None:
    """λ = 1e-12 s (10⁶ times shorter than the shortest step) behaves as an instantaneous
    compliance, and does not shrink the step."""
    fast = CreepSpectrum((1e-9, 3e-9, 2e-9), (1e-12, 5e-5, 4e-4), 0.5e-9)
    glassy = CreepSpectrum((3e-9, 2e-9), (5e-5, 4e-4), 1.5e-9)
    pf = _with(P0.replace(duration=3e-3), fast)
    # the same retardation times: creep_elements scales the shape to the mean time
    lam_f = pf.polymer.creep_elements()[1]
    mean_g = (3e-9 * 5e-5 + 2e-9 * 4e-4) / 5e-9
    pg = _with(P0.replace(duration=3e-3, relaxation_time=lam_f[1] / 5e-5 * mean_g), glassy)
    np.testing.assert_allclose(pg.polymer.creep_elements()[1], lam_f[1:], rtol=1e-14)
    a, b = simulate(pf, "kv"), simulate(pg, "kv")
    n = min(a.time.size, b.time.size)
    assert np.max(np.abs(a.height[:n] - b.height[:n])) < 1e-8 * np.max(b.height)
    assert _n_steps(pf) <= 1.1 * _n_steps(pg)


def test_stiff_spectrum_keeps_large_steps() -> None:
    """Five elements from 1e-9 s to 1e-3 s: at most two steps per cycle on average, where a
    collapsed step would be the floor T/64 (an explicit step resolving the 1e-9 s element
    would take some 10⁴ per cycle): the elements with λ_i < 10 dt are updated exactly."""
    spec = CreepSpectrum((1.0,) * 5, tuple(np.geomspace(1e-9, 1e-3, 5)), 0.3)
    p = _with(P0, spec)
    r = simulate(p, "kv")
    assert _n_steps(p) < 2 * (r.time.size - 1)
    assert np.all(np.isfinite(r.height)) and r.summary.min_amplitude < 10e-9


def test_equilibrium_does_not_depend_on_the_spectrum() -> None:
    """A very slow retraction: h follows the fixed point h = J_e F_ext φ(A_f − z), whatever
    the shape of the creep function (same equilibrium compliance)."""
    p = P0.replace(free_amplitude=20e-9, piezo_velocity=1e-12, duration=0.02)
    kv = simulate(p, "kv")
    sp = simulate(_with(p, CreepSpectrum((1.0, 1.0, 1.0), (1e-6, 1e-5, 1e-4), 0.5)), "kv")
    assert sp.height[-1] == pytest.approx(kv.height[-1], rel=1e-8)
    assert sp.height[1] > kv.height[1]  # the glassy part answers at once


def test_spectrum_collapse_is_flagged_not_nan() -> None:
    p = _with(P0.replace(piezo_velocity=20e-9), THREE)
    r = simulate(p, "kv")
    s = r.summary
    assert s.collapsed and math.isfinite(s.collapse_time)
    assert r.amplitude[-1] == pytest.approx(p.tip.cutoff_distance / 2)
    for arr in (r.time, r.height, r.z, r.amplitude, r.residence_fraction):
        assert np.all(np.isfinite(arr))
    fine = simulate(p, "kv", steps_per_cycle=32).summary.collapse_time
    assert s.collapse_time == pytest.approx(fine, rel=1e-3)


def test_spectrum_kv_and_map_agree_to_order_t_over_lambda() -> None:
    """The map's exact per-cycle element update and the continuous model: the same equation,
    the source held over a cycle in the map."""
    spec = CreepSpectrum((1.0, 2.0), (1e-4, 1e-3), 0.2)
    p = _with(P0, spec)
    a = simulate(p, "kv")
    b = simulate(p, "map", reading="kelvin-voigt")
    n = min(a.time.size, b.time.size)
    lam_min = min(p.polymer.creep_elements()[1])
    ratio = p.cantilever.period / lam_min
    assert np.max(np.abs(a.height[:n] - b.height[:n])) < 2 * ratio * np.max(a.height)


@pytest.mark.parametrize(
    "spectrum",
    [
        CreepSpectrum((1.0,), (1.0,), 0.25),  # one element, stiff at the longest steps
        CreepSpectrum((1.0, 2.0), (1e-5, 3e-4), 0.0),  # two elements, both stiff there
    ],
    ids=["one-element-glassy", "two-elements"],
)
def test_spectra_stiff_at_every_element_match_radau(spectrum: CreepSpectrum) -> None:
    """Steps at which every element is stiff take stage 3 from stage 2 and the end from stage
    4 (the same equations); against Radau as for three elements."""
    p = _with(P0.replace(free_amplitude=12e-9, duration=2.5e-3), spectrum)
    r = simulate(p, "kv")
    ref = _radau(p, r.time[1:])
    assert np.max(np.abs(r.height[1:] - ref)) < 1e-6 * np.max(ref)


_SP = _common(P0.replace(free_amplitude=15e-9), "rectangular", "physical")["sp"]
_GAIN = float(_SP[SP_GAIN])  # S = J0·F_ext·τ_res/T ≤ J0·F_ext


@settings(max_examples=60, deadline=None)
@given(
    a=st.floats(0.0, 12e-9),
    b=st.floats(0.01, 0.95),
    t=st.floats(0.0, 2e-3),
    guess=st.floats(0.0, _GAIN),
    sigma=st.floats(-5.0, 50.0),
    rtol=st.sampled_from([1e-12, 1e-10]),
)
def test_height_solve_is_the_root_whatever_the_carried_slope(
    a: float, b: float, t: float, guess: float, sigma: float, rtol: float
) -> None:
    """h = a + b S(h − v_p t) solved from any guess and any carried chord slope σ (a wrong
    one only costs iterations) is a root, and where the root is unique (one sign change of
    g(h) = h − a − b S on [a, a + b J0F_ext], which holds every root) it is brentq's."""
    vp = 2e-6
    h, _, _, s, _, sig = _height(a, b, t, vp, _SP, 0, 0, guess, rtol, sigma)

    def g(x: float) -> float:
        return x - a - b * float(evaluate_source(x - vp * t, x, _SP, 0, 0)[2])

    assert s == evaluate_source(h - vp * t, h, _SP, 0, 0)[2]
    assert abs(h - a - b * s) <= rtol * abs(h) + 1e-300
    assert math.isfinite(sig)
    hi = a + b * _GAIN + 1e-18
    grid = np.array([g(float(x)) for x in np.linspace(a, hi, 2001)])
    assume(np.count_nonzero(np.diff(np.sign(grid)) != 0) <= 1)
    ref = brentq(g, a, hi, xtol=1e-30, rtol=1e-15)
    assert h == pytest.approx(ref, rel=10 * rtol, abs=1e-30)
