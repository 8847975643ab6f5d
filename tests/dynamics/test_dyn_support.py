"""No option of the time-domain simulator is silently ignored.

Every combination of surface × force law × number of eigenmodes × scheme × protocol, walked
from the registries (a new entry is covered with no edit here), either runs with every option
in effect — changing one option to another value that runs changes the result — or is refused
before any kernel runs, with a ParameterError naming the options and what is supported (the
declaration :data:`tapgrowth.dynamics.params.KERNELS`).  The same for the fields that only some
laws and surfaces read (:data:`tapgrowth.dynamics.params.FIELD_READERS`), and through the CLI
(exit 2, one line, nothing written).  Tiny runs: two points of 8 periods of 128 steps.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner

from tapgrowth.cli import main
from tapgrowth.dynamics import spectroscopy
from tapgrowth.dynamics.params import (
    FIELD_READERS,
    FORCE_LAWS,
    KERNELS,
    MAX_MODES,
    MAXWELL,
    PROTOCOLS,
    SCHEMES,
    SURFACE_KINDS,
    SURFACES,
    check_given,
    check_supported,
)
from tapgrowth.dynamics.system import TappingSystem
from tapgrowth.errors import ParameterError
from tapgrowth.materials import read_prony_file
from tapgrowth.params import Cantilever

DATA = Path(__file__).resolve().parents[1] / "data" / "prony"
PIB = read_prony_file(DATA / "PIB.txt")

A_F = 10e-9
ZC = (9e-9, 7e-9)  # two points, both tapping (zc < A_f)
FAST = {"steps_per_period": 128, "periods_per_point": 8, "free_amplitude": A_F}
Q1 = 8.0  # a low-Q lever: from rest it is tapping within the 8 periods of a point

# what a surface or a law needs to run, or to differ from the others (inputs of from_flat)
SURFACE_INPUTS: dict[str, dict[str, Any]] = {
    "sls": {"glassy_compliance": 1.0},  # J_g = 0 would be the Kelvin-Voigt solid
    MAXWELL: {"prony_times": PIB.times, "prony_moduli": PIB.moduli, "min_arm_time": 3.6e-9},
}
LAW_INPUTS: dict[str, dict[str, Any]] = {"vdw-dmt-viscous": {"contact_damping": 5.0}}

_LEVER = Cantilever()
_RATIOS = (1.0, 6.27, 17.6)  # the free-beam frequency ratios of the first three modes


def _modes(n: int) -> dict[str, Any]:
    """The mode lists of an n-mode lever whose first mode is the default cantilever at Q1."""
    if n == 1:
        return {"quality_factor": Q1}
    f, k = _LEVER.resonance_frequency, _LEVER.spring_constant
    return {
        "mode_frequency": [f * r for r in _RATIOS[:n]],
        "mode_stiffness": [k * r * r for r in _RATIOS[:n]],
        "mode_quality": [Q1 * (1 + j) for j in range(n)],
    }


def _inputs(surface: str, law: str, n_modes: int, scheme: str) -> dict[str, Any]:
    return {
        **FAST,
        "kind": surface,
        "force_law": law,
        "scheme": scheme,
        **SURFACE_INPUTS.get(surface, {}),
        **LAW_INPUTS.get(law, {}),
        **_modes(n_modes),
    }


def _curve(values: dict[str, Any], protocol: str) -> np.ndarray:
    """Every float channel of a tiny run, one array (ParameterError for a refused input)."""
    system = TappingSystem.from_flat(**values)
    if protocol == "ramp":
        r: Any = spectroscopy.ramp(system, ZC[1], 2e-4, 4 * system.cantilever.period)
        assert r.zc[-1] > r.zc[0]  # the ramp moves the sample
    else:
        r = spectroscopy.approach_retract(
            system, ZC[0], ZC[1], ZC[0] - ZC[1], retrace=False, from_rest=protocol == "from-rest"
        )
    chans = [v for v in vars(r).values() if isinstance(v, np.ndarray) and v.dtype.kind == "f"]
    out = np.concatenate([np.ravel(c) for c in chans])
    assert np.all(np.isfinite(out))
    return out


_RESULTS: dict[tuple[Any, ...], Any] = {}


def _result(surface: str, law: str, n_modes: int, scheme: str, protocol: str) -> Any:
    """The channels of a combination (computed once per session) or its ParameterError."""
    key = (surface, law, n_modes, scheme, protocol)
    if key not in _RESULTS:
        try:
            _RESULTS[key] = _curve(_inputs(surface, law, n_modes, scheme), protocol)
        except ParameterError as exc:
            _RESULTS[key] = exc
    return _RESULTS[key]


def _declared(surface: str, law: str, n_modes: int, scheme: str, protocol: str) -> bool:
    return any(k.covers(law, surface, n_modes, scheme, protocol) for k in KERNELS)


COMBOS = list(itertools.product(SURFACES, FORCE_LAWS, range(1, MAX_MODES + 1), SCHEMES, PROTOCOLS))
DIMENSIONS = (SURFACES, tuple(FORCE_LAWS), tuple(range(1, MAX_MODES + 1)), SCHEMES, PROTOCOLS)
AXES = ("kind", "force_law", "modes", "scheme", "protocol")


@pytest.fixture
def kernel_calls(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The names of the kernels called (spectroscopy's run_segments and run_maxwell)."""
    calls: list[str] = []
    for name in ("run_segments", "run_maxwell"):
        real = getattr(spectroscopy, name)

        def spy(*args: Any, _real: Any = real, _name: str = name, **kw: Any) -> Any:
            calls.append(_name)
            return _real(*args, **kw)

        monkeypatch.setattr(spectroscopy, name, spy)
    return calls


def test_the_declaration_covers_every_registry_entry() -> None:
    """Each surface, law, scheme and protocol of the registries runs in some family, and
    every family's entries are registry entries (a typo in a declaration is caught)."""
    for dim, key in zip(
        (SURFACES, tuple(FORCE_LAWS), SCHEMES, PROTOCOLS),
        ("surfaces", "laws", "schemes", "protocols"),
        strict=True,
    ):
        declared = {v for k in KERNELS for v in getattr(k, key)}
        assert declared == set(dim), key
    assert {m for k in KERNELS for m in k.modes} == set(range(1, MAX_MODES + 1))


@pytest.mark.parametrize(("surface", "law", "n_modes", "scheme", "protocol"), COMBOS)
def test_every_combination_runs_or_is_refused_before_running(
    surface: str, law: str, n_modes: int, scheme: str, protocol: str, kernel_calls: list[str]
) -> None:
    _RESULTS.pop((surface, law, n_modes, scheme, protocol), None)  # run it here, spied on
    got = _result(surface, law, n_modes, scheme, protocol)
    if _declared(surface, law, n_modes, scheme, protocol):
        assert isinstance(got, np.ndarray), f"declared but refused: {got}"
        assert kernel_calls
        return
    assert isinstance(got, ParameterError), "runs although no kernel family declares it"
    assert not kernel_calls, "refused only after a kernel ran"
    msg = str(got)
    assert "\n" not in msg and "allowed" in msg
    assert repr(surface) in msg and repr(law) in msg, msg
    if any(k.covers(law, surface, n_modes, scheme, p) for k in KERNELS for p in PROTOCOLS):
        assert repr(protocol) in msg
    elif any(k.covers(law, surface, n_modes, s, protocol) for k in KERNELS for s in SCHEMES):
        assert repr(scheme) in msg
    with pytest.raises(ParameterError) as direct:
        check_supported(law, surface, n_modes, scheme, protocol)
    assert str(direct.value) == msg  # the one check, whoever calls it


@pytest.mark.parametrize(("surface", "law", "n_modes", "scheme", "protocol"), COMBOS)
def test_every_option_of_a_running_combination_is_in_effect(
    surface: str, law: str, n_modes: int, scheme: str, protocol: str
) -> None:
    """Each option changed alone to another value that runs changes the result (the
    protocol: stepwise against from rest; a ramp is its own kind of result, checked to move)."""
    combo = (surface, law, n_modes, scheme, protocol)
    if not _declared(*combo):
        pytest.skip("refused (the test above)")
    base = _result(*combo)
    for axis, values in enumerate(DIMENSIONS):
        for other in values:
            alt = list(combo)
            alt[axis] = other
            if other == combo[axis] or not _declared(*alt):
                continue
            if "ramp" in (protocol, alt[4]):
                continue  # a ramp and a stepwise curve are not the same kind of result
            got = _result(*alt)
            assert isinstance(got, np.ndarray)
            assert got.shape != base.shape or not np.array_equal(got, base), (
                f"{AXES[axis]} = {combo[axis]!r} and {other!r} give the same result at {combo}"
            )


def test_jkr_over_the_generalized_maxwell_surface_is_refused_naming_both() -> None:
    """The bug of issue 18: the generalized-Maxwell kernel ran with --force-law jkr and no JKR."""
    with pytest.raises(ParameterError) as info:
        TappingSystem.from_flat(**_inputs(MAXWELL, "jkr", 1, "ifrk4"))
    msg = str(info.value)
    assert "'jkr'" in msg and "'generalized-maxwell'" in msg and "'vdw-dmt'" in msg
    assert all(repr(k) in msg for k in SURFACE_KINDS)  # where jkr runs


def test_jkr_changes_the_force_of_a_contacting_point() -> None:
    """JKR and DMT differ at a tapping point: the JKR neck pulls harder on retraction."""
    jkr, dmt = (
        spectroscopy.approach_retract(
            TappingSystem.from_flat(**_inputs("rigid", law, 1, "ifrk4")), ZC[1], ZC[1], 1e-9
        )
        for law in ("jkr", "vdw-dmt")
    )
    assert jkr.contact_fraction[0] > 0 and dmt.contact_fraction[0] > 0
    assert jkr.dissipated_energy[0] > dmt.dissipated_energy[0] + 1e-21  # the neck's hysteresis
    assert jkr.amplitude[0] != dmt.amplitude[0]


# ---------------------------------------------------------------- fields of one model only

# a value other than the default of each field (kwargs of from_flat; the Prony pair together)
ALTERNATIVES: dict[str, dict[str, Any]] = {
    "effective_modulus": {"effective_modulus": 3e9},
    "work_of_adhesion": {"work_of_adhesion": 0.2},
    "step_force": {"step_force": 1e-9},
    "compliance": {"compliance": 2.0},
    "relaxation_time": {"relaxation_time": 50e-6},
    "sample_force": {"sample_force": "attractive"},
    "glassy_compliance": {"glassy_compliance": 0.5},
    "equilibrium_modulus": {"equilibrium_modulus": 1e7},
    "min_arm_time": {"min_arm_time": 3e-7},
    "prony_times": {"prony_times": tuple(2 * t for t in PIB.times), "prony_moduli": PIB.moduli},
    "prony_moduli": {"prony_times": PIB.times, "prony_moduli": tuple(g / 2 for g in PIB.moduli)},
    "j0_fext": {"j0_fext": 25e-9},  # from_flat's input: sets the compliance
}
# the fields the rigid surface is declared to read, which it does not (FIELD_READERS' note)
RIGID_EXEMPT = {"compliance", "relaxation_time", "sample_force", "j0_fext"}
PAIRS = [
    (s, law) for s in SURFACES for law in FORCE_LAWS if _declared(s, law, 1, "ifrk4", "stepwise")
]


def test_every_field_of_one_model_has_an_alternative() -> None:
    assert set(FIELD_READERS) | {"j0_fext"} == set(ALTERNATIVES)


@pytest.mark.parametrize("name", sorted(ALTERNATIVES))
@pytest.mark.parametrize(("surface", "law"), PAIRS)
def test_a_field_is_read_or_refused(surface: str, law: str, name: str) -> None:
    readers = FIELD_READERS.get(name, FIELD_READERS["compliance"])
    values = {**_inputs(surface, law, 1, "ifrk4"), **ALTERNATIVES[name]}
    if surface in readers or law in readers:
        if surface == "rigid" and name in RIGID_EXEMPT:
            # from_flat fills it (the app passes every field); the edges refuse it by name
            with pytest.raises(ParameterError) as refused:
                check_given(surface, ALTERNATIVES[name])
            assert name in str(refused.value) and "'rigid'" in str(refused.value)
            return
        got = _curve(values, "stepwise")
        assert not np.array_equal(got, _result(surface, law, 1, "ifrk4", "stepwise")), name
        return
    with pytest.raises(ParameterError) as info:
        _curve(values, "stepwise")
    msg = str(info.value)
    assert (name in msg or "--prony" in msg) and repr(surface) in msg and "\n" not in msg


# ---------------------------------------------------------------- the CLI


def _cli(args: list[str], tmp_path: Path) -> Any:
    out = tmp_path / "out"
    res = CliRunner().invoke(
        main,
        ["dynamics", "approach-retract", "--periods-per-point", "8", "--steps-per-period",
         "128", "--zc-start", "9nm", "--zc-stop", "8nm", "--zc-step", "1nm", "--out", str(out),
         *args],
    )  # fmt: skip
    return res, out


@pytest.mark.parametrize(
    ("args", "named"),
    [
        (["--surface", "generalized-maxwell", "--force-law", "jkr"], ("'jkr'", "generalized")),
        (["--surface", "generalized-maxwell", "--scheme", "rk4"], ("'rk4'", "generalized")),
        (["--surface", "generalized-maxwell", "--effective-modulus", "2GPa"], ("effective",)),
        (["--surface", "generalized-maxwell", "--j0-fext", "20nm"], ("j0_fext",)),
        (["--surface", "kelvin-voigt"], ("--prony", "kelvin-voigt")),
        (["--work-of-adhesion", "0.2J/m^2"], ("work_of_adhesion", "'jkr'")),
        (["--surface", "kelvin-voigt", "--glassy-compliance", "1m/N"], ("glassy",)),
        (["--compliance", "2m/N"], ("compliance", "'rigid'")),
        (["--surface", "rigid", "--relaxation-time", "50us"], ("relaxation_time", "'rigid'")),
        (["--sample-force", "attractive", "--j0-fext", "20nm"], ("sample_force", "j0_fext")),
    ],
)
def test_cli_refuses_an_option_the_model_does_not_use(
    args: list[str], named: tuple[str, ...], tmp_path: Path
) -> None:
    prony = ["--prony", str(DATA / "PIB.txt")] if "generalized-maxwell" in args else []
    if args == ["--surface", "kelvin-voigt"]:
        prony = ["--prony", str(DATA / "PIB.txt")]
    res, out = _cli([*args, *prony], tmp_path)
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.output
    assert all(n in lines[0] for n in named), lines[0]
    assert not out.exists()
