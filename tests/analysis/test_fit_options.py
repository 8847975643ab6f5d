"""No option of ``tapgrowth fit`` is silently ignored: walked over the registered fit models
(a new model is covered with no edit here), the spectrum flags are refused by every model that
takes no creep-spectrum shape, ``--fix`` is refused for a name the model does not have and in
effect (held at its value) for one it has, the sampling options are refused without
``--method mcmc`` and a prior on a held parameter is refused — each with exit 2 and one line
naming the option."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner, Result

from tapgrowth.analysis.fit_models import fit_model, fit_model_names, takes_spectrum
from tapgrowth.analysis.fitting import model_z
from tapgrowth.cli import main

PIB = Path(__file__).parents[1] / "data" / "prony" / "PIB.txt"
TRUE = {"p": 15e-9 / math.pi * math.sqrt(6e-9), "beta": 1 / 143e-6, "alpha": 0.6}
COMMON = ("--free-amplitude", "36nm", "--piezo-velocity", "400nm/s")
ALL_NAMES = sorted({n for m in fit_model_names() for n in fit_model(m).names})


@pytest.fixture(scope="module")
def curve(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An Eq. A11 retract curve with noise (an instrument export in nm and ms)."""
    af, vp = 36e-9, 400e-9
    t = np.linspace(0, 0.02, 400)
    z = np.maximum(model_z("a11", np.maximum(t - t[20], 0), TRUE, af, vp), 0)
    a = af - z + 0.05e-9 * np.random.default_rng(7).standard_normal(t.size)
    rows = "\n".join(
        f"{ti * 1e3:.9g},{zi * 1e9:.9g},{ai * 1e9:.9g}"
        for ti, zi, ai in zip(t, 5e-9 - vp * t, a, strict=True)
    )
    p = tmp_path_factory.mktemp("fit_options") / "curve.csv"
    p.write_text("# segment: retract\ntime [ms],z [nm],amplitude [nm]\n" + rows + "\n")
    creep = p.parent / "creep.txt"
    creep.write_text("1e-4 1e-9\n1e-3 2e-9\n")
    return p


def run(*args: object) -> Result:
    return CliRunner().invoke(main, [str(a) for a in args])


def _refused(r: Result, *named: str) -> str:
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in r.output
    assert all(n in lines[0] for n in named), lines[0]
    return lines[0]


@pytest.mark.parametrize("model", fit_model_names())
@pytest.mark.parametrize("flag", ["--prony", "--creep-spectrum"])
def test_spectrum_flags_with_a_model_that_takes_no_spectrum(
    curve: Path, model: str, flag: str
) -> None:
    if takes_spectrum(model):
        pytest.skip("takes a shape: tests/analysis/test_fit_spectrum_cli.py fits with it")
    value = PIB if flag == "--prony" else curve.parent / "creep.txt"
    _refused(run("fit", curve, "--model", model, flag, value, *COMMON), flag, model)


@pytest.mark.parametrize("model", fit_model_names())
def test_fix_a_name_the_model_does_not_have(curve: Path, model: str) -> None:
    for name in ALL_NAMES:
        if name not in fit_model(model).names:
            r = run("fit", curve, "--model", model, "--fix", f"{name}=1", *COMMON)
            _refused(r, "--fix", repr(name))


@pytest.mark.parametrize("model", ["a11", "a9"])
def test_fix_holds_each_parameter_at_its_value(curve: Path, model: str) -> None:
    """In effect: the held parameter is reported at its value with no error bar, the others
    are fitted (with one)."""
    for name in fit_model(model).names:
        value = TRUE[name] * 1.1
        r = run("fit", curve, "--model", model, "--fix", f"{name}={value!r}", *COMMON, "--json")
        assert r.exit_code == 0, r.output
        pars = json.loads(r.output)["parameters"]
        assert pars[name] == {"value": value, "stderr": None}
        assert all(p["stderr"] is not None for n, p in pars.items() if n != name)


@pytest.mark.parametrize(
    "option",
    [("--walkers", "16"), ("--steps", "500"), ("--burn", "100"), ("--seed", "3"),
     ("--prior", "beta=1e3:1e5")],
)  # fmt: skip
def test_sampling_options_without_mcmc_are_refused(curve: Path, option: tuple[str, str]) -> None:
    r = run("fit", curve, "--model", "a11", *option, *COMMON)
    _refused(r, option[0], "--method mcmc")


def test_prior_on_a_held_parameter_is_refused(curve: Path) -> None:
    pytest.importorskip("emcee")
    r = run(
        "fit", curve, "--model", "a11", "--method", "mcmc", "--fix", "beta=7000/s",
        "--prior", "beta=1e3:1e4", *COMMON,
    )  # fmt: skip
    _refused(r, "--prior", "beta")
