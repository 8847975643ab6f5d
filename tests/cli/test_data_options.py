"""Every value option of ``inspect``, ``rates`` and ``fit`` is read and checked as the
simulator's parameters are: a negative value, a zero where the range excludes it, a value
beyond the range and a value of the wrong unit each exit 2 with one line naming the option,
the value and the allowed range, and write nothing.  The options are walked from the click
commands, so an option added later is covered (or fails the first test until it declares its
unit and range with ``tapgrowth.cli.common.checked_option``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import click
import pytest
from click.testing import CliRunner

from tapgrowth.cli import main
from tapgrowth.cli.common import CheckedValue
from tapgrowth.cli.data import fit, inspect, rates
from tapgrowth.params import range_text

DATA = Path(__file__).parents[1] / "data"
FILE = DATA / "wsxm_dynamic" / "WSxM1DReader_spectrocurve_0001_Amplitude.f.curves"
COMMANDS = {"inspect": inspect, "rates": rates, "fit": fit}

#: options whose value is text by design (a label, NAME=VALUE items, model names, an address)
TEXT_OPTIONS = {"which", "fix_items", "prior_items", "compare_text", "scheduler"}


def _value_options(cmd: click.Command) -> list[click.Option]:
    """The options that take a value (not flags, choices or paths)."""
    out = []
    for p in cmd.params:
        if not isinstance(p, click.Option) or p.is_flag or p.is_bool_flag:
            continue
        if isinstance(p.type, click.Choice | click.Path):
            continue
        out.append(p)
    return out


def _flag(p: click.Option) -> str:
    return max(p.opts, key=len)


def _bad_values(kind: CheckedValue) -> list[tuple[str, str]]:
    """(what, text) of the values the option's range refuses."""
    md = kind.field.metadata
    low, high = md["range"]
    unit = kind.unit
    out: list[tuple[str, str]] = []
    if low is not None and low >= 0:
        out.append(("negative", "-5nm" if unit == "m" else "-1"))
    if low is not None and (low > 0 or (low == 0 and not md.get("low_inclusive"))):
        out.append(("zero", "0"))
    if high is not None:
        beyond = high + 1 if kind.integer else high * 10
        out.append(("beyond", f"{int(beyond)}" if kind.integer else f"{beyond:g}"))
    if kind.integer:
        out.append(("wrong unit", "2.5"))
    elif unit:
        out.append(("wrong unit", "3kg"))
    return out


CASES = [
    pytest.param(name, _flag(p), what, text, id=f"{name}{_flag(p)}={what}")
    for name, cmd in COMMANDS.items()
    for p in _value_options(cmd)
    if isinstance(p.type, CheckedValue)
    for what, text in _bad_values(p.type)
]


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_value_option_declares_its_unit_and_range(name: str) -> None:
    opts = _value_options(COMMANDS[name])
    assert opts, "the walk finds the options"
    for p in opts:
        if p.name in TEXT_OPTIONS:
            assert p.type is click.STRING, p.name
            continue
        assert isinstance(p.type, CheckedValue), (
            f"{name} {_flag(p)}: declare it with checked_option (a unit and a range)"
        )
        assert range_text(p.type.field) in (p.help or ""), "the help states the range"


def test_the_walk_covers_the_options_the_issue_names() -> None:
    flags = {c.values[1] for c in CASES}
    assert {
        "--free-amplitude",
        "--piezo-velocity",
        "--sensitivity",
        "--deflection-sensitivity",
        "--spring-constant",
        "--t0",
        "--walkers",
        "--steps",
        "--burn",
        "--seed",
        "--workers",
        "--chunk-size",
    } <= flags
    # every kind of bad value is tried somewhere
    assert {c.values[2] for c in CASES} == {"negative", "zero", "beyond", "wrong unit"}


def _run(args: list[str]) -> Any:
    return CliRunner().invoke(main, args)


@pytest.mark.parametrize("name,flag,what,text", CASES)
def test_a_bad_value_exits_2_naming_option_value_and_range(
    tmp_path: Path, name: str, flag: str, what: str, text: str
) -> None:
    out = tmp_path / "out"
    store = tmp_path / "store"
    args = [name, str(FILE), flag, text]
    if name != "inspect":
        args += ["--out", str(out), "--store", str(store)]
    r = _run(args)
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1, r.output
    line = lines[0]
    assert line.startswith("error: ") and "Traceback" not in r.output
    assert flag in line and text in line
    p = next(p for p in COMMANDS[name].params if p.opts and flag in p.opts)
    assert isinstance(p.type, CheckedValue)
    assert range_text(p.type.field) in line
    assert not out.exists() and not store.exists()


def test_the_issue_examples() -> None:
    r = _run(["fit", str(FILE), "--free-amplitude", "-5nm"])
    assert r.exit_code == 2
    assert r.output.strip() == (
        "error: --free-amplitude = -5nm (-5e-09 m) is out of range: allowed (0, 1e-05] m"
    )
    r = _run(["fit", str(FILE), "--free-amplitude", "20 parsecs"])
    assert r.exit_code == 2 and "only 1 points" not in r.output
    # 20 pc = 6.17e17 m (IAU: 1 pc = 3.0857e16 m), refused by the simulator's bound
    assert "--free-amplitude = 20 parsecs (6.17136e+17 m) is out of range" in r.output


def test_the_messages_match_the_simulators() -> None:
    """The same field refuses the same value in both commands, with the same range."""
    sim = _run(["simulate", "--free-amplitude", "-5nm"])
    data = _run(["fit", str(FILE), "--free-amplitude", "-5nm"])
    assert sim.exit_code == data.exit_code == 2
    allowed = sim.output.strip().split("allowed ")[-1]
    assert data.output.strip().endswith(f"allowed {allowed}")


@pytest.mark.parametrize(
    "flag,text,expected",
    [
        ("--free-amplitude", "36nm", 36e-9),
        ("--piezo-velocity", "0.4um/s", 400e-9),
        ("--deflection-sensitivity", "50nm/V", 50e-9),
        ("--spring-constant", "0.1N/m", 0.1),
        ("--t0", "1.2ms", 1.2e-3),
        ("--t0", "AUTO", "auto"),
        ("--walkers", "8", 8),
    ],
)
def test_good_values_pass_converted_to_si(flag: str, text: str, expected: Any) -> None:
    p = next(p for p in fit.params if p.opts and flag in p.opts)
    got = p.type.convert(text, p, None)
    if isinstance(expected, str):
        assert got == expected
    else:
        assert math.isclose(got, expected, rel_tol=1e-12) and type(got) is type(expected)


def test_the_bounds_themselves_are_accepted() -> None:
    for cmd in COMMANDS.values():
        for p in _value_options(cmd):
            if not isinstance(p.type, CheckedValue):
                continue
            md = p.type.field.metadata
            low, high = md["range"]
            assert p.type.convert(str(high), p, None) == high
            if md.get("low_inclusive"):
                assert p.type.convert(str(low), p, None) == low
