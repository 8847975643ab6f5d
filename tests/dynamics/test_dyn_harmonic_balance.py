"""Harmonic balance (vdW sphere-plane) against closed forms and the time domain."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from tapgrowth.dynamics import Numerics, TappingSystem
from tapgrowth.dynamics.harmonic_balance import HarmonicBalance, steady_states, trace_branches
from tapgrowth.dynamics.spectroscopy import _channels, run_points
from tapgrowth.params import Cantilever, Tip

AF = 10e-9


def test_first_harmonic_of_vdw_force_by_quadrature() -> None:
    """κ k A = (1/π)∫ F(D + A cos θ) cos θ dθ for F = −HR/(6d²)."""
    tip, cant = Tip(), Cantilever()
    hb = HarmonicBalance(cant, tip, AF)
    d, a = 11e-9, 10e-9
    hr6 = tip.hamaker_constant * tip.tip_radius / 6

    def integrand(t: float) -> float:
        return -hr6 / (d + a * math.cos(t)) ** 2 * math.cos(t)

    f1 = quad(integrand, 0, 2 * math.pi, limit=200, epsabs=0, epsrel=1e-12)[0] / math.pi
    assert hb.kappa(a, d) * cant.spring_constant * a == pytest.approx(f1, rel=1e-9)


def test_branch_points_satisfy_the_balance_equations() -> None:
    cant, tip = Cantilever(), Tip()
    hb = HarmonicBalance(cant, tip, AF)
    br = trace_branches(cant, tip, AF, n=200)
    r = cant.drive_frequency / cant.resonance_frequency
    q = cant.quality_factor
    ad = AF * math.sqrt((1 - r * r) ** 2 + (r / q) ** 2)
    for i in range(0, br.zc.size, 37):
        a = br.amplitude[i]
        dbar = br.zc[i] + br.mean_deflection[i]
        kap = hb.kappa(a, dbar)
        phi = math.radians(br.phase_deg[i])
        assert a * ((1 - r * r) - kap) == pytest.approx(ad * math.cos(phi), rel=1e-8, abs=1e-20)
        assert a * r / q == pytest.approx(ad * math.sin(phi), rel=1e-8)
    # every branch: a fold, stable and unstable pieces on the valid (non-contact) part
    assert br.folds.size >= 1
    assert br.stable[br.valid].any() and (~br.stable[br.valid]).any()


def test_harmonic_balance_matches_time_domain_on_the_stable_branch() -> None:
    cant, tip = Cantilever(), Tip()
    hb = HarmonicBalance(cant, tip, AF)
    br = trace_branches(cant, tip, AF, n=300)
    s = TappingSystem(
        free_amplitude=AF,
        numerics=Numerics(steps_per_period=128, periods_per_point=1500, averaging_periods=200),
    )
    zcs = np.array([12e-9, 11.2e-9, 10.9e-9])
    raw, _ = run_points(s, zcs)
    ch = _channels(s, raw)
    for i, zc in enumerate(zcs):
        stable = [p for p in steady_states(br, zc, hb) if p["stable"]]
        assert len(stable) == 1
        assert ch["amplitude"][i] == pytest.approx(stable[0]["amplitude"], rel=1e-4)
        assert ch["phase_deg"][i] == pytest.approx(stable[0]["phase_deg"], abs=0.01)
        assert ch["min_gap"][i] > tip.contact_distance  # non-contact, where the balance holds


def test_unstable_branch_separates_the_basins() -> None:
    """Started just below the unstable amplitude the tip falls to the stable small-amplitude
    branch; just above it, it jumps away (into contact)."""
    cant, tip = Cantilever(), Tip()
    hb = HarmonicBalance(cant, tip, AF)
    br = trace_branches(cant, tip, AF, n=300)
    zc = 11.2e-9
    states = steady_states(br, zc, hb)
    unstable = [p for p in states if not p["stable"]]
    stable = [p for p in states if p["stable"]]
    assert len(unstable) == 1 and len(stable) == 1
    s = TappingSystem(
        free_amplitude=AF,
        numerics=Numerics(steps_per_period=128, periods_per_point=1200, averaging_periods=100),
    )
    ends = []
    for factor in (0.97, 1.03):
        a = unstable[0]["amplitude"] * factor
        phi = math.radians(unstable[0]["phase_deg"])
        st = np.array([a / AF * math.cos(phi), a / AF * math.sin(phi), 0.0, 0.0])
        raw, _ = run_points(s, [zc], state=st)
        ends.append(_channels(s, raw))
    assert ends[0]["amplitude"][0] == pytest.approx(stable[0]["amplitude"], rel=1e-3)
    assert ends[1]["min_gap"][0] < tip.contact_distance
