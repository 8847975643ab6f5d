"""The linearized solution (Eqs. 15-16, A9-A11) against numerical integration and sympy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tapgrowth import GrowthParameters
from tapgrowth.growth import a9_height, a9_variant_z, a10_z, a11_z, p_from_j0fext, simulate

P0 = GrowthParameters()


@pytest.mark.parametrize("af", [10e-9, 30e-9, 44e-9])
def test_a9_solves_the_linearized_equation(af):
    """Eq. A9 against the compiled integrator run on the very equation it solves."""
    p = P0.replace(free_amplitude=af, duration=2e-3)
    num = simulate(p, "kv", static_force="linearized", continuation="printed", steps_per_cycle=2)
    pp = p_from_j0fext(p.polymer.j0_fext, p.tip.cutoff_distance)
    ana = a9_height(num.time, pp, 1 / p.polymer.relaxation_time, af, p.experiment.piezo_velocity)
    assert np.max(np.abs(num.height - ana)) < 1e-8 * np.max(np.abs(ana))


def test_linear_model_approaches_kv_at_large_amplitude():
    """Sec. IV: for A_f ≫ d_c and z ≪ A_f the linearization holds (M_w = 1890 regime)."""
    errs = []
    for af in (15e-9, 30e-9, 44e-9):
        p = P0.replace(free_amplitude=af, duration=1e-3)
        lin = simulate(p, "linear")
        kv = simulate(p, "kv")
        n = min(len(lin.time), len(kv.time))
        errs.append(np.max(np.abs(lin.z[:n] - kv.z[:n])) / np.max(np.abs(kv.z[:n])))
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 0.01


def test_a10_a11_a9_variant_relations():
    t = np.linspace(0, 2e-3, 101)
    args = (2e-13, 7000.0)
    af, vp = 30e-9, 400e-9
    h = a9_height(t, *args, af, vp)
    assert np.allclose(a10_z(t, *args, af, vp), h - vp * t)
    # alpha = 1: A11 and the A9 variant both reduce to A10
    assert np.allclose(a11_z(t, *args, 1.0, af, vp), a10_z(t, *args, af, vp))
    assert np.allclose(a9_variant_z(t, *args, 1.0, af, vp), a10_z(t, *args, af, vp))
    # alpha != 1: they differ
    assert not np.allclose(
        a11_z(t, *args, 0.25, af, vp), a9_variant_z(t, *args, 0.25, af, vp), rtol=1e-3, atol=0
    )
    assert np.allclose(a9_variant_z(t, *args, 0.25, af, vp), h - 0.25 * vp * t)


def test_eq16_is_the_vp_zero_constant_residence_limit():
    p = P0.replace(free_amplitude=40e-9, piezo_velocity=0.0, duration=1e-3)
    r = simulate(p, "linear", variant="eq16")
    pj = P0.polymer.j0_fext / math.pi * math.sqrt(2 * 3e-9 / 40e-9)
    assert r.height[-1] == pytest.approx(pj * -math.expm1(-1e-3 / 143e-6), rel=1e-9)
