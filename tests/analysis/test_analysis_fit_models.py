"""The fit-model registry: its contract, every consumer derived from it, and the FitProblem a
sampler uses (vectorised residuals that agree with the scalar model functions)."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import click
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tapgrowth.analysis import fit_models
from tapgrowth.analysis.batch import columns, map_dataset, nest_fit_row
from tapgrowth.analysis.fit_models import (
    FIT_MODELS,
    FitContext,
    FitModel,
    FitProblem,
    fit_model,
    fit_model_names,
    fit_models_markdown,
    register_fit_model,
)
from tapgrowth.analysis.fitting import PARAMETERS, fit_curve, fit_problem, model_z
from tapgrowth.analysis.synthetic import curve_from_function
from tapgrowth.errors import ParameterError
from tapgrowth.growth.linear import a9_variant_z, a11_z

DOCS = Path(__file__).parents[2] / "docs" / "data.md"
AF, VP = 36e-9, 400e-9
TRUTH = {"p": 15e-9 / math.pi * math.sqrt(2 * 3e-9), "beta": 1 / 143e-6, "alpha": 0.6}
CTX = FitContext(free_amplitude=AF, piezo_velocity=VP, span=0.01)


def test_the_paper_models_are_registered() -> None:
    assert fit_model_names() == ("a11", "a9", "kv", "map", "kv-spectrum", "kv2")
    assert fit_model("kv").names == ("j0_fext", "relaxation_time", "cutoff_distance", "alpha")
    with pytest.raises(ParameterError, match="a11, a9, kv, map"):
        fit_model("bogus")


@pytest.mark.parametrize("name", list(FIT_MODELS))
def test_every_model_meets_the_contract(name: str) -> None:
    from tapgrowth.units import parse_quantity

    m = fit_model(name)
    for p in m.parameters:
        u = p.unit.replace("^", "**")
        assert parse_quantity(f"2 {u}" if u else "2", u) == pytest.approx(2.0)  # SI unit
        lo, hi = p.bounds(CTX)
        assert lo < hi and p.scale(CTX) > 0 and p.description and p.bounds_doc
        v0 = p.scaled_start(math.nan, CTX)
        slo, shi = p.scaled_bounds(CTX)
        assert slo <= v0 <= shi
    # the model function runs at a point inside the bounds and gives z(0) = 0 (t from t0)
    t = np.linspace(0.0, 2e-3, 7)
    values = {**TRUTH, "j0_fext": 15e-9, "relaxation_time": 143e-6, "cutoff_distance": 3e-9}
    # the by-element model (kv2): two elements a decade apart sharing kv's J0·F_ext
    values |= {"j0_fext_1": 7.5e-9, "relaxation_time_1": 45e-6, "j0_fext_2": 7.5e-9}
    values |= {"relaxation_time_ratio_2": 10.0}
    z = m.z(t, {n: values[n] for n in m.names}, CTX)
    assert z.shape == t.shape and np.all(np.isfinite(z)) and abs(z[0]) < 1e-12
    assert z[3] > 0  # the protuberance grows: z = A_f − A rises after t0


def test_register_refuses_duplicates_and_bad_parameters() -> None:
    m = fit_model("a11")
    with pytest.raises(ParameterError, match="already registered"):
        register_fit_model(m)
    dup = FitModel("dup", "x", "x", (m.parameters[0], m.parameters[0]), m.function, m.guess)
    with pytest.raises(ParameterError, match="not unique"):
        register_fit_model(dup)
    assert "dup" not in FIT_MODELS
    with pytest.raises(ParameterError, match="has parameters"):
        m.check_fixed({"tau": 1.0})


def test_cli_choices_and_fix_cover_the_registry_exactly() -> None:
    from tapgrowth.cli.data import _parse_fix, fit

    opt = next(o for o in fit.params if o.name == "model")
    assert isinstance(opt.type, click.Choice)
    assert tuple(opt.type.choices) == fit_model_names()
    for name, m in FIT_MODELS.items():
        for p in m.parameters:
            unit = p.unit.replace("^", "**")
            assert _parse_fix((f"{p.name}=2 {unit}" if unit else f"{p.name}=2",), name) == {
                p.name: pytest.approx(2.0)
            }
        with pytest.raises(click.BadParameter, match=", ".join(m.names)):
            _parse_fix(("not_a_parameter=1",), name)


def test_batch_columns_rows_and_maps_cover_the_registry_exactly() -> None:
    from tapgrowth.analysis.batch import MapInfo

    for name, m in FIT_MODELS.items():
        cols = columns("fit", name)
        pars = [c for c in cols if c.removesuffix("_stderr") in m.names]
        assert pars == [k for n in m.names for k in (n, f"{n}_stderr")]
        row = {c: 1.0 for c in cols} | {"status": "ok", "y": 0, "x": 0}
        assert list(nest_fit_row(row, name)["parameters"]) == list(m.names)
        ds = map_dataset([row], MapInfo((1, 1)), "fit", name)
        for p in m.parameters:
            assert ds[p.name].attrs["units"] == (p.unit.replace("^", "**") or "1")
        assert dict(PARAMETERS[name]) == m.units
    assert list(PARAMETERS) == list(FIT_MODELS)


def test_docs_table_is_the_generated_one() -> None:
    text = DOCS.read_text(encoding="utf-8")
    found = re.search(r"<!-- fit-models:start[^>]*-->\n(.*?)<!-- fit-models:end -->", text, re.S)
    assert found, "docs/data.md lost its fit-models markers"
    assert found.group(1) == fit_models_markdown(), (
        "regenerate: the text between the markers of docs/data.md is "
        "tapgrowth.analysis.fit_models.fit_models_markdown()"
    )
    table = found.group(1)
    for name, m in FIT_MODELS.items():
        assert f"| `{name}` |" in table
        for p in m.parameters:
            assert f"`{p.name}`" in table


def test_model_z_is_the_growth_linear_formula() -> None:
    """The registry's a11/a9 are Eqs. A11/A9 of tapgrowth.growth.linear, nothing else."""
    t = np.linspace(0, 5e-3, 40)
    args = (TRUTH["p"], TRUTH["beta"], TRUTH["alpha"], AF, VP)
    np.testing.assert_array_equal(model_z("a11", t, TRUTH, AF, VP), a11_z(t, *args))
    np.testing.assert_array_equal(model_z("a9", t, TRUTH, AF, VP), a9_variant_z(t, *args))


@settings(max_examples=40, deadline=None)
@given(
    p_rel=st.floats(0.01, 1.9),
    beta=st.floats(1e2, 1e5),
    alpha=st.floats(-3.0, 3.0),
    model=st.sampled_from(["a11", "a9"]),
)
def test_vectorised_linear_models_equal_the_scalar_ones(
    p_rel: float, beta: float, alpha: float, model: str
) -> None:
    m = fit_model(model)
    assert m.vector_function is not None
    t = np.linspace(0, 3e-3, 25)
    values = {"p": p_rel * AF**1.5, "beta": beta, "alpha": alpha}
    one = m.z(t, values, CTX)
    many = m.vector_function(t, {k: np.array([v, v]) for k, v in values.items()}, CTX)
    np.testing.assert_allclose(many, np.stack([one, one]), rtol=1e-13, atol=1e-22)


def _curve(seed: int = 0) -> Any:
    return curve_from_function(
        lambda t: model_z("a11", t, TRUTH, AF, VP),
        AF,
        VP,
        0.02,
        n_points=800,
        noise=0.05e-9,
        seed=seed,
        lead=30,
    )


def test_fit_problem_residual_is_the_fit_residual_at_the_best_values() -> None:
    c = _curve()
    t0 = 30 * 0.02 / 799
    r = fit_curve(c, "a11", t0=t0, fix={"alpha": 0.6})
    prob = fit_problem(c, "a11", t0=t0, fix={"alpha": 0.6})
    assert prob.free == ("p", "beta") and prob.fixed == {"alpha": 0.6}
    best = [r.value("p"), r.value("beta")]
    np.testing.assert_allclose(prob.residual(best), (r.z - r.z_fit) / r.noise, atol=1e-9)
    chi2 = float(prob.chi2(best))
    assert chi2 / (r.n_points - 2) == pytest.approx(r.reduced_chi2, rel=1e-9)
    b = prob.bounds()
    assert b.shape == (2, 2) and np.all(b[:, 0] < best) and np.all(best < b[:, 1])


@pytest.mark.parametrize("model", ["a11", "kv"])
def test_fit_problem_residual_over_a_batch_of_parameter_sets(model: str) -> None:
    """Shape (walkers, n_free) gives (walkers, n_points), each row the single evaluation."""
    c = _curve(1)
    fix = {"cutoff_distance": 3e-9} if model == "kv" else {}
    prob = fit_problem(c, model, fix=fix)
    lo, hi = prob.bounds().T
    centre = (
        np.array([TRUTH[n] for n in prob.free])
        if model == "a11"
        else np.array([15e-9, 143e-6, 0.6])
    )
    rng = np.random.default_rng(0)
    theta = centre * (1 + 0.05 * rng.standard_normal((3, centre.size)))
    assert np.all((lo < theta) & (theta < hi))
    batch = prob.residual(theta)
    assert batch.shape == (3, prob.t.size) and np.all(np.isfinite(batch))
    for k in range(3):
        np.testing.assert_allclose(batch[k], prob.residual(theta[k]), rtol=1e-12, atol=1e-9)
    assert prob.residual(theta.reshape(3, 1, -1)).shape == (3, 1, prob.t.size)
    with pytest.raises(ParameterError, match="theta"):
        prob.residual(np.zeros(centre.size + 1))


def test_a_model_added_to_the_registry_is_fitted_by_fit_curve() -> None:
    """Adding a fit model is one function and one entry: fit_curve, batch columns and the
    docs table pick it up (here: a pure exponential rise, z = S(1 − e^{−t/τ}))."""

    def z(t: Any, values: Any, ctx: Any) -> Any:
        return values["size"] * -np.expm1(-t / values["tau"])

    def guess(t: Any, zz: Any, ctx: Any, fix: Any) -> Any:
        return {"size": float(np.max(zz)), "tau": float(t[-1]) / 5}

    pars = (
        fit_models.FitParameter(
            "size", "m", "S", scale=lambda c: c.free_amplitude, scale_doc="A_f", lower=0.0
        ),
        fit_models.FitParameter(
            "tau", "s", "τ", scale=lambda c: c.span, scale_doc="span", lower=1e-6
        ),
    )
    model = FitModel("expo", "z = S(1 − e^{−t/τ})", "test", pars, z, guess)
    truth = {"size": 2e-9, "tau": 1e-3}
    c = curve_from_function(
        lambda t: z(t, truth, None), AF, VP, 0.01, n_points=600, noise=0.02e-9, seed=3, lead=20
    )
    register_fit_model(model)
    try:
        r = fit_curve(c, "expo", t_end=0.008)
        for k, v in truth.items():
            assert abs(r.value(k) - v) < 4 * r.stderr(k), (k, r.value(k), r.stderr(k))
        assert columns("fit", "expo")[-4:] == ["size", "size_stderr", "tau", "tau_stderr"]
        assert "| `expo` |" in fit_models_markdown()
        assert isinstance(fit_problem(c, "expo"), FitProblem)
    finally:
        del FIT_MODELS["expo"]
