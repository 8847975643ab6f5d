"""The growth-model options are declared once (tapgrowth.growth.OPTIONS / MODELS[...].specs):
simulate() validates against them and every consumer (sweep, CLI, docs) covers them exactly."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import click
import numpy as np
import pytest
from click.testing import CliRunner

from tapgrowth import GrowthParameters
from tapgrowth.cli import main
from tapgrowth.errors import ParameterError
from tapgrowth.growth import MODELS, OPTIONS, ModelOption, options_table, simulate

ROOT = Path(__file__).parents[2]
TAKEN = {n for m in MODELS.values() for n in m.options}


def test_every_declared_option_is_taken_by_some_model() -> None:
    assert set(OPTIONS) == TAKEN


@pytest.mark.parametrize("name", sorted(MODELS))
def test_run_function_defaults_are_the_registry_defaults(name: str) -> None:
    sig = inspect.signature(MODELS[name].run)
    kw = {p.name: p.default for p in sig.parameters.values() if p.kind is p.KEYWORD_ONLY}
    assert kw == {o.name: o.default for o in MODELS[name].specs}


@pytest.mark.parametrize("name", sorted(MODELS))
def test_simulate_refuses_a_bad_value_naming_option_value_and_choices(name: str) -> None:
    for o in MODELS[name].specs:
        bad = {"choice": "nope", "bool": "yes", "int": -1}[o.kind]
        with pytest.raises(ParameterError) as info:
            simulate(GrowthParameters(), name, **{o.name: bad})
        msg = str(info.value)
        assert o.name in msg and repr(bad) in msg
        if o.kind == "choice":
            assert all(c in msg for c in o.choices)


def test_simulate_refuses_an_option_the_model_does_not_take() -> None:
    with pytest.raises(ParameterError, match="variant"):
        simulate(GrowthParameters(), "kv", variant="a9")


# ---------------------------------------------------------------- consumers


def test_sweep_adapters_cover_the_growth_models_exactly() -> None:
    from tapgrowth.sweep import ADAPTERS
    from tapgrowth.sweep.config import ConfigError

    growth = {n for n, a in ADAPTERS.items() if n != "dynamics"}
    assert growth == set(MODELS)
    for name, m in MODELS.items():
        a = ADAPTERS[name]
        a.check_options({o.name: o.default for o in m.specs})  # every option accepted
        for other in sorted(TAKEN - set(m.options)):
            with pytest.raises(ConfigError, match=other):
                a.check_options({other: OPTIONS[other].default})
        for o in m.specs:
            for c in o.choices:
                a.check_options({o.name: c})
        assert set(a.parameters) == set(GrowthParameters.flat_fields())


def test_cli_flags_cover_the_options_exactly() -> None:
    from tapgrowth.cli.simulate import simulate as cmd

    params = {p.name: p for p in cmd.params}
    option_params = {n for n in params if n in OPTIONS}
    assert option_params == TAKEN
    for name in TAKEN:
        o, p = OPTIONS[name], params[name]
        if o.kind == "choice":
            assert isinstance(p.type, click.Choice) and tuple(p.type.choices) == o.choices
        assert str(o.default).lower() in (p.help or "").lower()
    model = params["model"]
    assert isinstance(model.type, click.Choice) and set(model.type.choices) == set(MODELS)
    from tapgrowth.materials import SPECTRUM_OPTIONS

    assert set(params) - TAKEN - {"model", "json", "as_json", "out"} - set(SPECTRUM_OPTIONS) == set(
        GrowthParameters.flat_fields()
    )
    assert set(SPECTRUM_OPTIONS) <= set(params)


def _docs_section() -> str:
    text = (ROOT / "docs" / "models.md").read_text(encoding="utf-8")
    m = re.search(r"<!-- options-table:start -->\n(.*?)<!-- options-table:end -->", text, re.S)
    assert m is not None
    return m.group(1)


def test_committed_docs_table_is_the_generator_output() -> None:
    assert _docs_section() == options_table()


def test_docs_table_covers_the_options_exactly() -> None:
    names = set(re.findall(r"^\| `(\w+)` \|", _docs_section(), re.M))
    assert names == TAKEN
    page = (ROOT / "docs" / "models.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"^\| `(\w+)` \| [^|]+ \| Eq", page, re.M))
    assert listed == set(MODELS)


def test_a_new_option_reaches_the_docs_generator() -> None:
    """The generator reads the registry it is given: a model with an extra option shows it."""
    from dataclasses import replace

    from tapgrowth.growth import ModelOption

    extra = ModelOption("colour", "choice", "red", "a made-up option", ("red", "blue"))
    models = {"kv": replace(MODELS["kv"], specs=(*MODELS["kv"].specs, extra))}
    table = options_table(models)
    assert "| `colour` | `--colour` | `red`, `blue` | `red` | kv | a made-up option |" in table


def test_the_literal_type_hints_list_the_registry_choices() -> None:
    import typing

    import tapgrowth.growth as g

    hints = {
        "reading": g.Reading,
        "static_force": g.StaticForce,
        "continuation": g.Continuation,
        "on_collapse": g.OnCollapse,
    }
    for name, hint in hints.items():
        assert typing.get_args(hint) == OPTIONS[name].choices


# ------------------------------------------------ every option of every model: in effect or refused

#: a retraction in which the amplitude collapses (A ≤ d_c/2), where on_collapse matters
COLLAPSING = {"j0_fext": 60e-9}


def _alternatives(o: ModelOption) -> list[object]:
    """Every value of option ``o`` other than its default (an int option: a fixed step)."""
    if o.kind == "choice":
        return [c for c in o.choices if c != o.default]
    if o.kind == "bool":
        return [not o.default]
    return [64]


def _same(a: object, b: object) -> bool:
    return all(
        np.array_equal(getattr(a, k), getattr(b, k)) for k in ("time", "height", "amplitude")
    )


@pytest.mark.parametrize("option", sorted(OPTIONS))
@pytest.mark.parametrize("name", sorted(MODELS))
def test_every_option_is_in_effect_or_refused(name: str, option: str) -> None:
    """Walked from the registry: an option the model takes changes its trajectory for each
    other value (on_collapse over a retraction that collapses; over one that does not, it
    must not matter); an option it does not take is refused by the API and the CLI, naming
    it and what the model takes."""
    o = OPTIONS[option]
    if option not in MODELS[name].options:
        with pytest.raises(ParameterError, match=option):
            simulate(GrowthParameters(), name, **{option: o.default})
        value = _alternatives(o)[0]
        flag = "--" + option.replace("_", "-")
        args = (
            [flag]
            if value is True
            else [f"--no-{flag[2:]}"]
            if value is False
            else [flag, str(value)]
        )
        r = CliRunner().invoke(main, ["simulate", "--model", name, *args])
        assert r.exit_code == 2 and flag in r.output and "Traceback" not in r.output, r.output
        return
    params = (
        GrowthParameters.from_flat(**COLLAPSING) if option == "on_collapse" else GrowthParameters()
    )
    base = simulate(params, name)
    if option == "on_collapse":
        assert base.summary.collapsed
        assert _same(
            simulate(GrowthParameters(), name),
            simulate(GrowthParameters(), name, on_collapse="saturate"),
        )
    for value in _alternatives(o):
        assert not _same(simulate(params, name, **{option: value}), base), (option, value)
