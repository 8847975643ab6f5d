"""The fit model of a creep spectrum of fixed shape: amplitude and time shift recovered from a
synthetic curve with known truth."""

from __future__ import annotations

import numpy as np
import pytest

from tapgrowth import GrowthParameters
from tapgrowth.analysis.fit_models import (
    FIT_MODELS,
    FitContext,
    fit_model,
    register_fit_model,
    spectrum_fit_model,
)
from tapgrowth.analysis.fitting import fit_curve
from tapgrowth.analysis.synthetic import curve_from_result
from tapgrowth.errors import ParameterError
from tapgrowth.growth import simulate
from tapgrowth.materials import CreepSpectrum

AF, VP = 30e-9, 400e-9


def test_registered_model_has_the_kv_parameters_and_a_two_element_shape() -> None:
    m = fit_model("kv-spectrum")
    assert m.names == fit_model("kv").names
    ctx = FitContext(AF, VP, 5e-3)
    t = np.linspace(0, 2e-3, 30)
    values = {"j0_fext": 15e-9, "relaxation_time": 143e-6, "cutoff_distance": 3e-9, "alpha": 1}
    # not the kv model: the same amplitude and mean time, another creep shape
    assert np.max(np.abs(m.z(t, values, ctx) - fit_model("kv").z(t, values, ctx))) > 1e-11
    with pytest.raises(ParameterError, match="CreepSpectrum"):
        spectrum_fit_model((1.0, 2.0))


def test_spectrum_fit_recovers_amplitude_and_time_shift() -> None:
    """Curves of the kv model for a three-element shape with a glassy part (A_f = 10 nm, the
    regime where the kv fit recovers its own curves), fitted with that shape fixed."""
    shape = CreepSpectrum((1.0, 2.0, 1.0), (1.0, 10.0, 100.0), 0.3)
    truth = {"j0_fext": 14e-9, "relaxation_time": 2e-4, "alpha": 1.0}
    p = GrowthParameters.from_flat_spectrum(
        shape, material=False, free_amplitude=10e-9, j0_fext=14e-9, relaxation_time=2e-4
    )
    res = simulate(p, "kv")
    register_fit_model(spectrum_fit_model(shape, "kv-test-shape"))
    try:
        for seed in range(2):
            c = curve_from_result(
                res, n_points=600, duration=res.time[-1], noise=0.05e-9, seed=seed, lead=20
            )
            r = fit_curve(c, "kv-test-shape", fix={"cutoff_distance": 3e-9})
            assert r.reduced_chi2 < 1.5
            for k, v in truth.items():
                assert abs(r.value(k) - v) < 3 * r.stderr(k), (k, r.value(k), r.stderr(k))
            # the Kelvin-Voigt fit of the same curve is worse: the shape matters
            kv = fit_curve(c, "kv", fix={"cutoff_distance": 3e-9})
            assert kv.reduced_chi2 > r.reduced_chi2
    finally:
        del FIT_MODELS["kv-test-shape"]
