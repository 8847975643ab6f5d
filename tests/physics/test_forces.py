"""Eqs. 4-5, the exact cycle average, DMT, the Derjaguin correction."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad

from tapgrowth.errors import DomainError
from tapgrowth.physics import (
    cycle_average_force,
    derjaguin_factor,
    derjaguin_factor_linear,
    dmt_contact_force,
    vdw_force,
    vdw_force_time,
)

H, R, A0 = 5e-20, 10e-9, 0.165e-9


def test_force_values_of_sec_3b() -> None:
    # "for d between 1 and 0.165 nm, F_ext varies between 0.1 and 3 nN"
    assert vdw_force(0.165e-9, H, R) == pytest.approx(3e-9, rel=0.03)
    assert vdw_force(1e-9, H, R) == pytest.approx(0.1e-9, rel=0.2)
    with pytest.raises(DomainError):
        vdw_force(0.0, H, R)


@given(amp=st.floats(0.5e-9, 60e-9), offset=st.floats(0.0, 5e-9))
def test_cycle_average_matches_quadrature(amp: float, offset: float) -> None:
    w = 2 * math.pi

    def f(t: float) -> float:
        return float(vdw_force_time(t, amp, w, H, R, A0, offset))

    # the integrand is sharply peaked at t = 0: split there
    avg = (
        quad(f, 0, 0.5, limit=400, epsabs=0, epsrel=1e-12)[0]
        + quad(f, 0.5, 1.0, limit=400, epsabs=0, epsrel=1e-12)[0]
    )
    assert float(cycle_average_force(amp, H, R, A0, offset)) == pytest.approx(avg, rel=1e-8)


def test_eq5_closest_approach_is_contact() -> None:
    assert float(vdw_force_time(0.0, 10e-9, 1.0, H, R, A0)) == pytest.approx(
        float(vdw_force(A0, H, R))
    )


def test_dmt_continuous_at_contact() -> None:
    f0 = float(dmt_contact_force(0.0, 1e9, R, H, A0))
    assert f0 == pytest.approx(-float(vdw_force(A0, H, R)))
    assert float(dmt_contact_force(1e-10, 1e9, R, H, A0)) > f0


def test_derjaguin_factor() -> None:
    assert float(derjaguin_factor(1e-15, R)) == pytest.approx(1.0, abs=1e-6)
    # hemisphere of radius R on a base 2R: sphere-sphere of equal radii -> half
    assert float(derjaguin_factor(R, R)) == pytest.approx(0.5)
    # first-order expansion = derivative at 0
    h = 1e-13
    slope = (float(derjaguin_factor(h, R)) - 1.0) / h
    assert slope == pytest.approx((float(derjaguin_factor_linear(h, R)) - 1.0) / h, rel=1e-4)
    hs = np.linspace(0.01e-9, 10e-9, 50)
    assert np.all(np.diff(derjaguin_factor(hs, R)) < 0)  # decreases as the height grows
