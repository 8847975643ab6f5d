"""Fits of a creep spectrum by element (``kv2``, :func:`element_fit_model`): each element's
amplitude and retardation time recovered from a synthetic curve of known two-element truth,
a one-element curve where the second element is honestly not determined, the CLI.

The curves are the kv model's for a known creep spectrum (:class:`tapgrowth.params.
SpectrumPolymer`, as the kv-spectrum tests make theirs), A_f = 10 nm (the regime where the
kv fit recovers its own curves), sampled with 0.05 nm of noise; d_c is held at its true 3 nm
(it trades off with the amplitudes, as in the kv fit)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner
from curve_files import write_retract_csv

from tapgrowth import GrowthParameters
from tapgrowth.analysis.fit_models import (
    FitContext,
    element_fit_model,
    fit_model,
    spectrum_fit_model,
)
from tapgrowth.analysis.fitting import fit_curve
from tapgrowth.analysis.synthetic import curve_from_result
from tapgrowth.cli import main
from tapgrowth.errors import ParameterError
from tapgrowth.growth import simulate
from tapgrowth.io.curves import Curve
from tapgrowth.materials import CreepSpectrum

AF, VP, DC = 10e-9, 400e-9, 3e-9
#: the truth: a fast small element and a slow large one, 15× apart, both contributing
J1, LAM1, J2, RATIO = 5e-9, 8e-5, 9e-9, 15.0
TRUTH = {
    "j0_fext_1": J1,
    "relaxation_time_1": LAM1,
    "j0_fext_2": J2,
    "relaxation_time_ratio_2": RATIO,
    "alpha": 1.0,
}
COMMON = ("--free-amplitude", "10nm", "--piezo-velocity", "400nm/s", "--fix", "cutoff_distance=3nm")


def _curve(shape: CreepSpectrum, seed: int) -> Curve:
    total = math.fsum(shape.compliances)
    mean = math.fsum(j * t for j, t in zip(shape.compliances, shape.times, strict=True)) / total
    p = GrowthParameters.from_flat_spectrum(
        shape,
        material=False,
        free_amplitude=AF,
        cutoff_distance=DC,
        j0_fext=total,
        relaxation_time=mean,
    )
    res = simulate(p, "kv")
    return curve_from_result(
        res, n_points=600, duration=res.time[-1], noise=0.05e-9, seed=seed, lead=20
    )


def _two_element_curve(seed: int) -> Curve:
    return _curve(CreepSpectrum((J1, J2), (LAM1, LAM1 * RATIO)), seed)


def _one_element_curve(seed: int) -> Curve:
    return _curve(CreepSpectrum((14e-9,), (2e-4,)), seed)


def _chi2(r: Any) -> float:
    free = sum(1 for v in r.parameters.values() if v["vary"])
    return float(r.reduced_chi2 * (r.n_points - free))


def _fit_json(*args: object) -> dict[str, Any]:
    r = CliRunner().invoke(main, ["fit", *(str(a) for a in args), "--json"])
    assert r.exit_code == 0, r.output
    return dict(json.loads(r.output))


# ---------------------------------------------------------------- the model


def test_registered_kv2_has_per_element_parameters_and_ordered_elements() -> None:
    m = fit_model("kv2")
    assert m.names == (
        "j0_fext_1",
        "relaxation_time_1",
        "j0_fext_2",
        "relaxation_time_ratio_2",
        "cutoff_distance",
        "alpha",
    )
    assert m.with_spectrum is None  # the shape is fitted, not given: no --prony
    ctx = FitContext(AF, VP, 5e-3)
    lo, hi = m.parameter("relaxation_time_ratio_2").bounds(ctx)
    assert lo == pytest.approx(1.0) and hi > 1e3  # λ_2 ≥ λ_1: the labels cannot switch
    # every element's amplitude bounded so that the sum stays in Polymer.j0_fext's range
    assert 2 * m.parameter("j0_fext_2").bounds(ctx)[1] < 10e-6
    with pytest.raises(ParameterError, match="number of elements"):
        element_fit_model(0)
    with pytest.raises(ParameterError, match="kv, map"):
        element_fit_model(2, "linear")


def test_element_model_is_the_kv_model_of_its_spectrum() -> None:
    """One element, and two elements merged at r = 1, are the kv model of the summed
    amplitude (Eq. 9); two distinct elements are the kv model of that creep spectrum."""
    ctx = FitContext(AF, VP, 5e-3)
    t = np.linspace(0.0, 3e-3, 40)
    kv = fit_model("kv").z(
        t, {"j0_fext": 14e-9, "relaxation_time": 2e-4, "cutoff_distance": DC, "alpha": 1.0}, ctx
    )
    one = element_fit_model(1).z(
        t, {"j0_fext_1": 14e-9, "relaxation_time_1": 2e-4, "cutoff_distance": DC, "alpha": 1.0}, ctx
    )
    merged = fit_model("kv2").z(
        t,
        {
            "j0_fext_1": 6e-9,
            "relaxation_time_1": 2e-4,
            "j0_fext_2": 8e-9,
            "relaxation_time_ratio_2": 1.0,
            "cutoff_distance": DC,
            "alpha": 1.0,
        },
        ctx,
    )
    np.testing.assert_allclose(one, kv, rtol=1e-12, atol=1e-20)
    np.testing.assert_allclose(merged, kv, rtol=1e-12, atol=1e-20)
    shape = CreepSpectrum((J1, J2), (LAM1, LAM1 * RATIO))
    fixed = spectrum_fit_model(shape).z(
        t,
        {
            "j0_fext": J1 + J2,
            "relaxation_time": (J1 * LAM1 + J2 * LAM1 * RATIO) / (J1 + J2),
            "cutoff_distance": DC,
            "alpha": 1.0,
        },
        ctx,
    )
    by_element = fit_model("kv2").z(t, {**TRUTH, "cutoff_distance": DC}, ctx)
    np.testing.assert_allclose(by_element, fixed, rtol=1e-12, atol=1e-20)
    assert np.max(np.abs(by_element - kv)) > 1e-10  # a different polymer
    # three elements, the third merged into the second (r_3 = 1): the two-element model
    three = element_fit_model(3).z(
        t,
        {
            **TRUTH,
            "j0_fext_2": 0.25 * J2,
            "j0_fext_3": 0.75 * J2,
            "relaxation_time_ratio_3": 1.0,
            "cutoff_distance": DC,
        },
        ctx,
    )
    np.testing.assert_allclose(three, by_element, rtol=1e-9, atol=1e-20)
    # the map variant runs and grows too
    zm = element_fit_model(2, "map").z(t, {**TRUTH, "cutoff_distance": DC}, ctx)
    assert np.all(np.isfinite(zm)) and zm[-1] > 0


# ---------------------------------------------------------------- recovery


@pytest.mark.parametrize("seed", [0, 1])
def test_kv2_recovers_each_element_and_beats_the_kv_fit(seed: int) -> None:
    c = _two_element_curve(seed)
    r = fit_curve(c, "kv2", fix={"cutoff_distance": DC})
    assert r.success
    assert 0.8 < r.reduced_chi2 < 1.2
    for name, truth in TRUTH.items():
        assert abs(r.value(name) - truth) < 3 * r.stderr(name), (name, r.value(name))
    # the one-element fit cannot follow the two time scales: its χ² is several times larger
    kv = fit_curve(c, "kv", fix={"cutoff_distance": DC})
    assert kv.reduced_chi2 > 3.0 * r.reduced_chi2
    assert _chi2(kv) - _chi2(r) > 100.0


def test_kv2_on_a_one_element_curve_reduces_to_kv() -> None:
    """kv is kv2 at r = 1 (or J_2 → 0): the two-element fit of a Kelvin-Voigt curve cannot
    do better than the noise allows (Δχ² of two extra parameters below its 99.7 % point,
    11.6) and its total amplitude is kv's within kv's error."""
    c = _one_element_curve(0)
    kv = fit_curve(c, "kv", fix={"cutoff_distance": DC})
    r = fit_curve(c, "kv2", fix={"cutoff_distance": DC})
    gain = _chi2(kv) - _chi2(r)
    assert -0.5 < gain < 11.6, gain
    total = r.value("j0_fext_1") + r.value("j0_fext_2")
    assert abs(total - kv.value("j0_fext")) < 3 * kv.stderr("j0_fext")
    assert abs(total - 14e-9) < 3 * kv.stderr("j0_fext")


# ---------------------------------------------------------------- the CLI


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("elements")
    return {
        "two": write_retract_csv(_two_element_curve(2), d / "two.csv"),
        "one": write_retract_csv(_one_element_curve(2), d / "one.csv"),
    }


def test_cli_fit_kv2_json_and_compare(files: dict[str, Path]) -> None:
    d = _fit_json(files["two"], "--model", "kv2", *COMMON)
    assert d["model"] == "kv2"
    assert set(TRUTH) | {"cutoff_distance"} == set(d["parameters"])
    for name, truth in TRUTH.items():
        par = d["parameters"][name]
        assert abs(par["value"] - truth) < 3 * par["stderr"], (name, par)
    cmp = _fit_json(files["two"], "--compare", "kv,kv2", *COMMON)
    models = {m["model"]: m for m in cmp["curves"][0]["models"]}
    assert cmp["curves"][0]["preferred"] == "kv2"
    assert models["kv"]["bic"] - models["kv2"]["bic"] > 10.0  # "very strong" (Kass-Raftery)
    assert models["kv"]["aic"] - models["kv2"]["aic"] > 10.0


def test_cli_profiles_tell_a_second_element_from_none(files: dict[str, Path]) -> None:
    """Profile verdicts: on the two-element curve every element's parameter is determined
    and its 95 % profile interval holds the truth; on a one-element curve the second
    element is not determined (its ratio unbounded on both sides, its amplitude reaching
    zero: the curve cannot exclude J_2 = 0)."""
    two = _fit_json(files["two"], "--model", "kv2", *COMMON, "--profile")["identifiability"]
    for name, truth in TRUTH.items():
        assert two[name]["verdict"] == "determined", (name, two[name])
        assert two[name]["profile_lower"] < truth < two[name]["profile_upper"], name
    one = _fit_json(files["one"], "--model", "kv2", *COMMON, "--profile")["identifiability"]
    assert one["relaxation_time_ratio_2"]["verdict"] == "not determined", one
    assert one["j0_fext_2"]["verdict"] in ("not determined", "bounded above"), one
    assert not one["j0_fext_2"]["bounded_below"]
    assert one["alpha"]["verdict"] == "determined"


def test_kv2_posterior_sits_at_the_least_squares_optimum() -> None:
    """A short chain of the ordered model from the least-squares optimum (the fast element's
    λ_1 = 80 µs lies near the lower edge of its wide prior, in 1e-6 of its width): the
    walkers start distinct and stay in the one ordered mode, the medians within one
    standard error of the optimum and the truth within 3.5 of them."""
    from tapgrowth.analysis.inference import sample_posterior

    c = _two_element_curve(3)
    fix = {"cutoff_distance": DC}
    fit = fit_curve(c, "kv2", fix=fix)
    post = sample_posterior(c, "kv2", fit=fit, fix=fix, walkers=10, steps=120, burn=40, seed=0)
    q = post.quantiles()
    for name, truth in TRUTH.items():
        se = fit.stderr(name)
        assert abs(q[name]["median"] - fit.value(name)) < se, (name, q[name])
        assert abs(q[name]["median"] - truth) < 3.5 * se, (name, q[name])
    assert np.all(np.isfinite(post.log_prob))


def test_cli_text_output_aligns_long_parameter_names(files: dict[str, Path]) -> None:
    """The text output's columns fit the longest name (relaxation_time_ratio_2 has 23
    characters; the column was 16 wide): every parameter line has its '=' at one place."""
    r = CliRunner().invoke(main, ["fit", str(files["two"]), "--model", "kv2", *COMMON])
    assert r.exit_code == 0, r.output
    lines = [ln for ln in r.output.splitlines() if " = " in ln and ln.startswith("  ")]
    assert {ln.split()[0] for ln in lines} >= set(TRUTH)
    assert len({ln.index(" = ") for ln in lines}) == 1, lines
