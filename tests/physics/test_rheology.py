"""Eqs. 8-11 and the modulus estimates of Sec. IV."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from tapgrowth.physics import (
    compliance_from_modulus,
    creep_compliance,
    cylinder_stiffness,
    hereditary_height,
    modulus_from_product,
    sls_creep_compliance,
    step_response_height,
)


def test_sec3c_stiffness() -> None:
    # G0 = 1e8 Pa, Phi = 10 nm -> k0 = 1 N/m, J0 = 1 m/N
    assert compliance_from_modulus(1e8, 10e-9) == pytest.approx(1.0)


def test_sec4_modulus_estimate_is_inconsistent_as_printed() -> None:
    """'J0 F_ext between 5 and 10 nm, R = 10 nm, F_ext = 2 nN give G between 1e8 and 5e7'."""
    g5 = modulus_from_product(5e-9, 2e-9, 20e-9)
    g10 = modulus_from_product(10e-9, 2e-9, 20e-9)
    assert g5 == pytest.approx(2e7) and g10 == pytest.approx(1e7)
    # the printed range needs F_ext = 10 nN (or Phi = 4 nm)
    assert modulus_from_product(5e-9, 10e-9, 20e-9) == pytest.approx(1e8)
    assert modulus_from_product(10e-9, 10e-9, 20e-9) == pytest.approx(5e7)


def test_cylinder_crossover_at_phi() -> None:
    s = cylinder_stiffness(1e8, 20e-9, np.array([10e-9, 20e-9, 40e-9]))
    assert s["tall"][1] == pytest.approx(s["short"][1])
    assert s["tall"][0] > s["short"][0] and s["tall"][2] < s["short"][2]


def test_creep_and_step_response() -> None:
    t = np.array([-1.0, 0.0, 1e-4, 1e9])
    j = creep_compliance(t, 2.0, 1e-4)
    assert j[0] == 0 and j[1] == 0 and j[2] == pytest.approx(2 * (1 - np.exp(-1)))
    assert j[3] == pytest.approx(2.0)
    assert np.allclose(sls_creep_compliance(t, 0.0, 2.0, 1e-4), j)
    assert sls_creep_compliance(np.array([0.0]), 0.5, 2.0, 1e-4)[0] == pytest.approx(0.5)
    h = step_response_height(np.array([143e-6]), 15e-9, 0.25, 143e-6)
    assert h[0] == pytest.approx(15e-9 * 0.25 * (1 - np.exp(-1)))


def test_eq10_with_eq9_is_the_kelvin_voigt_equation() -> None:
    """Boltzmann superposition of Eq. 10 with the creep of Eq. 9 solves tau h' + h = J0 F."""
    tau, j0 = 1e-4, 3.0

    def force(t: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.where(t > 0, 1e-9 * (1 + 0.5 * np.sin(2e4 * t)), 0.0)

    t = np.linspace(0, 5e-4, 3001)
    h_hered = hereditary_height(t, force, lambda s: creep_compliance(s, j0, tau))
    sol = solve_ivp(
        lambda s, y: (j0 * force(np.array([s]))[0] - y) / tau,
        (0, t[-1]),
        [0.0],
        t_eval=t,
        rtol=1e-10,
        atol=1e-20,
        max_step=1e-6,
    )
    # the discrete superposition has an O(dt) lag; compare to that accuracy
    assert np.max(np.abs(h_hered - sol.y[0])) < 0.01 * np.max(np.abs(sol.y[0]))
