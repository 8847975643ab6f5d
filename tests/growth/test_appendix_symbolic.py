"""The Appendix checked symbolically with sympy (Eqs. A4-A11, Eq. 15)."""

from __future__ import annotations

import sympy as sp

t, p_, beta, j0, fext, dc, af, vp, alpha = sp.symbols(
    "t p beta J0 F_ext d_c A_f v_p alpha", positive=True
)


def _constants():
    P = j0 * fext / sp.pi * sp.sqrt(2 * dc / af)
    c = P / (2 * af)
    beta_e = beta * (1 - c)
    s_e = P * beta / beta_e * (1 + vp / (2 * af * beta_e))
    return P, c, beta_e, s_e


def test_laplace_of_creep_function_eq_a8():
    j = j0 * (1 - sp.exp(-beta * t))
    jp = sp.laplace_transform(j, t, p_, noconds=True)
    assert sp.simplify(jp - j0 * beta / (p_ * (p_ + beta))) == 0


def test_eq15_expansion():
    """arccos(1 - d_c/(A_f - z))/pi to first order in z and leading order in d_c/A_f."""
    z, eps = sp.symbols("z epsilon", positive=True)
    exact = sp.acos(1 - eps * dc / (af - z)) / sp.pi
    lead = sp.series(exact, eps, 0, 1).removeO()  # leading term in d_c: sqrt(2 eps d_c/(A_f-z))/pi
    first = sp.series(lead.subs(eps, 1), z, 0, 2).removeO()
    eq15 = sp.sqrt(2 * dc / af) / sp.pi * (1 + z / (2 * af))
    assert sp.simplify(first - eq15) == 0


def test_a7_solves_a5_with_a6_and_a9_is_its_inverse():
    _P, c, beta_e, s_e = _constants()
    K = fext / sp.pi * sp.sqrt(2 * dc / af)
    jp = j0 * beta / (p_ * (p_ + beta))
    hp = sp.symbols("h_p")
    # A5 with A6: h = p J F,  F = K (1/p + h/(2A_f) - v_p/(2A_f p^2))
    sol = sp.solve(sp.Eq(hp, p_ * jp * K * (1 / p_ + hp / (2 * af) - vp / (2 * af * p_**2))), hp)
    assert len(sol) == 1
    # A7 (with A_t read as A_f)
    a7 = K * jp * (1 - vp / (2 * af * p_)) / (1 - K / (2 * af) * p_ * jp)
    assert sp.simplify(sol[0] - a7) == 0
    # A9 is the inverse transform of A7
    a9 = s_e * (1 - sp.exp(-beta_e * t)) - c * beta / beta_e * vp * t
    a9p = sp.laplace_transform(a9, t, p_, noconds=True)
    assert sp.simplify(a9p - a7) == 0


def test_a9_solves_the_linearized_kelvin_voigt_ode():
    P, c, beta_e, s_e = _constants()
    h = s_e * (1 - sp.exp(-beta_e * t)) - c * beta / beta_e * vp * t
    residual = sp.diff(h, t) / beta + h - P * (1 + (h - vp * t) / (2 * af))
    assert sp.simplify(residual) == 0
    assert h.subs(t, 0) == 0


def test_a10_and_the_two_readings_of_a11():
    _P, c, beta_e, s_e = _constants()
    h = s_e * (1 - sp.exp(-beta_e * t)) - c * beta / beta_e * vp * t
    a10 = s_e * (1 - sp.exp(-beta_e * t)) - (1 + c * beta / beta_e) * vp * t
    assert sp.simplify(h - vp * t - a10) == 0
    a11 = s_e * (1 - sp.exp(-beta_e * t)) - alpha * (1 + c * beta / beta_e) * vp * t
    from_a9 = h - alpha * vp * t
    diff = sp.simplify(a11 - from_a9)
    # they differ by (1 - alpha) c beta/beta_e v_p t: equal only for alpha = 1
    assert sp.simplify(diff - (1 - alpha) * c * beta / beta_e * vp * t) == 0
