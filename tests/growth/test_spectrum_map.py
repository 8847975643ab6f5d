"""The cycle map for a polymer with a creep spectrum (one Kelvin-Voigt element per λ_i)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tapgrowth import GrowthParameters
from tapgrowth.errors import ParameterError
from tapgrowth.growth import simulate
from tapgrowth.materials import CreepSpectrum, RelaxationSpectrum
from tapgrowth.params import SpectrumPolymer

P0 = GrowthParameters()
_POLYMER_FIELDS = [f for f in dataclasses.fields(P0.polymer)]


def _with(params: GrowthParameters, spectrum: CreepSpectrum | None) -> GrowthParameters:
    pol = SpectrumPolymer(**{f.name: getattr(params.polymer, f.name) for f in _POLYMER_FIELDS})
    return dataclasses.replace(params, polymer=dataclasses.replace(pol, spectrum=spectrum))


@pytest.mark.parametrize("reading", ["literal", "elapsed", "kelvin-voigt"])
@pytest.mark.parametrize("static_force", ["rectangular", "exact", "linearized"])
@pytest.mark.parametrize("derjaguin", [False, True])
def test_one_element_spectrum_is_the_kelvin_voigt_map_to_the_bit(
    reading: str, static_force: str, derjaguin: bool
) -> None:
    p = P0.replace(free_amplitude=8e-9, duration=2e-3)
    ref = simulate(p, "map", reading=reading, static_force=static_force, derjaguin=derjaguin)
    # any amplitude and time: the spectrum is only a shape, scaled to j0_fext and τ_N
    one = _with(p, CreepSpectrum.kelvin_voigt(3.7e-9, 1.234))
    got = simulate(one, "map", reading=reading, static_force=static_force, derjaguin=derjaguin)
    for name in ("height", "z", "amplitude", "residence_fraction"):
        np.testing.assert_array_equal(getattr(got, name), getattr(ref, name))


def _boltzmann(params: GrowthParameters, phi: np.ndarray, n: int) -> np.ndarray:
    """Eq. 10 for a source j0_fext·φ(z_{k−1}) held over cycle k: h_k = Σ_j ΔS_j J̃(kT − (j−1)T),
    J̃ = w_g + Σ w_i (1 − e^{−t/λ_i})."""
    w, lam, wg = params.polymer.creep_elements()
    T = params.cantilever.period
    s = params.polymer.j0_fext * phi[:n]  # S_1..S_n
    ds = np.diff(s, prepend=0.0)
    k = np.arange(1, n + 1)
    lag = (k[:, None] - k[None, :] + 1) * T
    jt = wg + (-np.expm1(-lag[..., None] / np.asarray(lam))) @ np.asarray(w)
    return np.where(lag > 0, jt, 0.0) @ ds


def test_exact_map_is_boltzmann_superposition() -> None:
    """The kelvin-voigt reading equals Eq. 10 (superposition of the creep function) for a
    piecewise-constant source, for a three-element spectrum with a glassy part."""
    spec = CreepSpectrum((1e-9, 3e-9, 2e-9), (2e-6, 5e-5, 4e-4), 0.5e-9)
    p = _with(P0.replace(free_amplitude=8e-9, duration=1.5e-3), spec)
    r = simulate(p, "map", reading="kelvin-voigt")
    n = r.height.size - 1
    ref = _boltzmann(p, r.residence_fraction, n)
    np.testing.assert_allclose(r.height[1:], ref, rtol=1e-11, atol=1e-22)


def test_creep_elements_scale_the_shape() -> None:
    spec = CreepSpectrum((1.0, 3.0), (1.0, 10.0), 1.0)
    pol = SpectrumPolymer(j0_fext=10e-9, relaxation_time=1e-4, spectrum=spec)
    w, lam, wg = pol.creep_elements()
    assert w == pytest.approx((0.2, 0.6)) and wg == pytest.approx(0.2)
    # mean retardation time Σ J_i λ_i / Σ J_i = 31/4 maps to τ_N
    assert lam == pytest.approx((1e-4 * 4 / 31, 1e-4 * 40 / 31))
    assert sum(wi * li for wi, li in zip(w, lam, strict=True)) / sum(w) == pytest.approx(1e-4)


def test_from_spectrum_is_eq8() -> None:
    mat = RelaxationSpectrum.standard_linear_solid(1e7, 1e8, 1e-5).to_creep()
    pol = SpectrumPolymer.from_spectrum(mat, 2e-9, 20e-9)
    # J_e = 1/G_e; J0 = 1/(G_e Φ) (Eq. 8); the SLS's retardation time τ G_g/G_e
    assert pol.j0_fext == pytest.approx(2e-9 / (1e7 * 20e-9))
    assert pol.compliance == pytest.approx(1 / (1e7 * 20e-9))
    assert pol.relaxation_time == pytest.approx(1e-4)


def test_equilibrium_does_not_depend_on_the_spectrum() -> None:
    """At a very slow retraction the height follows the fixed point h = j0_fext φ(A_f − z),
    whatever the shape of the creep function (same equilibrium compliance)."""
    p = P0.replace(free_amplitude=20e-9, piezo_velocity=1e-12, duration=0.02)
    kv = simulate(p, "map", reading="kelvin-voigt")
    spec = CreepSpectrum((1.0, 1.0, 1.0), (1e-6, 1e-5, 1e-4), 0.5)
    sp = simulate(_with(p, spec), "map", reading="kelvin-voigt")
    assert sp.height[-1] == pytest.approx(kv.height[-1], rel=1e-8)
    assert sp.height[1] > kv.height[1]  # the glassy part answers at once


def test_fluid_or_empty_spectrum_is_refused() -> None:
    with pytest.raises(ParameterError, match="solid"):
        SpectrumPolymer(spectrum=CreepSpectrum((1.0,), (1.0,), 1.0, fluidity=1.0))
    with pytest.raises(ParameterError, match="solid"):
        SpectrumPolymer(spectrum=CreepSpectrum((), (), 1.0))
    with pytest.raises(ParameterError, match="CreepSpectrum"):
        SpectrumPolymer(spectrum=(1.0, 2.0))  # type: ignore[arg-type]


def test_spectrum_is_not_a_flat_parameter_and_replace_keeps_it() -> None:
    p = _with(P0, CreepSpectrum.kelvin_voigt(1.0, 1.0))
    assert "spectrum" not in p.flat() and p.flat() == P0.flat()
    q = p.replace(j0_fext=5e-9)
    assert isinstance(q.polymer, SpectrumPolymer) and q.polymer.spectrum is not None
    assert q.polymer.j0_fext == 5e-9


@pytest.mark.parametrize("model", ["map", "kv", "linear"])
def test_every_model_takes_a_spectrum(model: str) -> None:
    """(The kv and linear models refused a spectrum until they took one.)"""
    p = _with(P0, CreepSpectrum((1.0, 2.0), (1e-5, 1e-4), 0.3))
    r = simulate(p, model)
    assert np.all(np.isfinite(r.height)) and r.height.max() > 0
