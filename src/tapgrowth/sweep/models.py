"""Model adapters: what a sweep can run at each grid point.

An adapter turns one point — a flat ``{parameter name: SI value}`` mapping — into a flat
``{quantity name: scalar}`` mapping, and declares the SI unit of every parameter it accepts and
of every quantity it returns, so that a config can be checked before anything runs and the
final Dataset carries units.  The registry :data:`ADAPTERS` holds one adapter per growth model
of :data:`tapgrowth.growth.MODELS` (``map``, ``kv``, ``linear``) and ``dynamics`` for the
time-domain simulator (an approach–retract curve per point).

A config may also name a user adapter as ``"package.module:attribute"``: the attribute is a
:class:`ModelAdapter` (imported on the driver and in every worker, so the module must be
importable there too).

>>> from tapgrowth.sweep.models import get_adapter
>>> a = get_adapter("kv")
>>> a.parameters["free_amplitude"], a.quantities["min_amplitude"].unit
('m', 'm')
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from tapgrowth.errors import ParameterError, TapgrowthError
from tapgrowth.growth import MODELS

__all__ = [
    "ADAPTERS",
    "ConfigError",
    "ModelAdapter",
    "QuantitySpec",
    "get_adapter",
    "register_adapter",
]

Kind = Literal["float", "bool", "int"]


class ConfigError(TapgrowthError, ValueError):
    """A sweep config cannot be used; the message names the key (a TapgrowthError: the
    command line reports it in one line, exit code 2)."""


@dataclass(frozen=True)
class QuantitySpec:
    """A summary quantity: SI unit (``""`` for dimensionless), kind, one-line description.

    ``kind`` fixes the Dataset dtype: ``float`` (NaN where undefined or failed), ``bool``
    (False where failed) or ``int`` (``fill`` where failed).
    """

    unit: str
    kind: Kind = "float"
    doc: str = ""
    fill: int = -1


def _no_check(_: Mapping[str, Any], options: Mapping[str, Any] | None = None) -> None:
    return None


RunFunction = Callable[[Mapping[str, float], Mapping[str, Any]], Mapping[str, Any]]


@dataclass(frozen=True)
class ModelAdapter:
    """The contract a sweepable model meets.

    Attributes
    ----------
    name : str
        Registry name (the ``model`` key of a config).
    title : str
        What it runs, one line.
    parameters : Mapping[str, str]
        Every parameter a point may set, with its SI unit (``""`` dimensionless).
    quantities : Mapping[str, QuantitySpec]
        Every quantity ``run`` returns.
    run : callable
        ``run(params, options) -> {quantity: scalar}``; ``params`` holds only the parameters
        the config sets (SI floats), the adapter supplies defaults for the rest.  Raises on a
        bad point (the sweep records the reason and goes on).  Must be a module-level function
        (or a ``functools.partial`` of one) so that it pickles to worker processes.
    check_options : callable
        ``check_options(options)`` raises ValueError naming a bad model option; called once
        when a config is read.
    check_fixed : callable
        ``check_fixed(params, options=None)`` raises ValueError if the fixed parameters alone
        (with the config's model options, which may decide what reads them) are invalid (a
        config error, reported before anything runs).
    file_options : tuple of str
        The options whose value is a file name (read by ``run``): a config's hash covers
        each such file's content, not only its name (:class:`tapgrowth.sweep.SweepConfig`).
    """

    name: str
    title: str
    parameters: Mapping[str, str]
    quantities: Mapping[str, QuantitySpec]
    run: RunFunction
    check_options: Callable[[Mapping[str, Any]], None] = field(default=_no_check)
    check_fixed: Callable[..., None] = field(default=_no_check)
    file_options: tuple[str, ...] = ()


# ---------------------------------------------------------------- growth models

GROWTH_QUANTITIES: dict[str, QuantitySpec] = {
    "min_amplitude": QuantitySpec("m", "float", "smallest oscillation amplitude reached"),
    "time_of_min": QuantitySpec("s", "float", "time of the minimum amplitude"),
    "initial_growth_rate": QuantitySpec("m/s", "float", "dh/dt at t = 0+"),
    "slope_10_90": QuantitySpec(
        "m/s", "float", "mean rate of decrease of the amplitude between 10 and 90 %"
    ),
    "recovery_time": QuantitySpec("s", "float", "time at which the amplitude is back at A_f"),
    "collapsed": QuantitySpec("", "bool", "the amplitude collapsed (A <= d_c/2)"),
    "collapse_time": QuantitySpec("s", "float", "time of the collapse"),
    "collapse_cycle": QuantitySpec("", "int", "cycle index of the collapse (-1: none)"),
}


@functools.lru_cache(maxsize=1)
def _growth_parameter_units() -> dict[str, str]:
    from tapgrowth.params import GrowthParameters

    return {k: str(f.metadata["unit"]) for k, f in GrowthParameters.flat_fields().items()}


def _spectrum_options() -> dict[str, str | None]:
    """:data:`tapgrowth.materials.SPECTRUM_OPTIONS`: the options of every growth adapter that
    give the polymer a creep spectrum (fixed shape; the sweepable j0_fext, relaxation_time,
    log10_time_shift and temperature scale and shift it).  File paths are relative to the
    working directory."""
    from tapgrowth.materials import SPECTRUM_OPTIONS

    return SPECTRUM_OPTIONS


def _split_spectrum_options(
    options: Mapping[str, Any],
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(model options, spectrum options with SI values); ConfigError for a bad value."""
    from tapgrowth.units import UnitError, parse_quantity

    model_opts: dict[str, Any] = {}
    spec: dict[str, Any] = {}
    table = _spectrum_options()
    for key, value in options.items():
        if key not in table:
            model_opts[key] = value
            continue
        unit = table[key]
        if unit is None:
            if not isinstance(value, str):
                raise ConfigError(f"options.{key} = {value!r}: must be a string")
            spec[key] = value
        else:
            if isinstance(value, bool) or not isinstance(value, int | float | str):
                raise ConfigError(f"options.{key} = {value!r}: must be a number or a quantity")
            try:
                spec[key] = parse_quantity(value, unit, name=f"options.{key}")
            except UnitError as exc:
                raise ConfigError(str(exc)) from None
    return model_opts, spec


@functools.lru_cache(maxsize=8)
def _load_spectrum(
    prony: str | None,
    equilibrium_modulus: float,
    creep: str | None,
    glassy_compliance: float,
    digest: str | None,
) -> Any:
    """:func:`tapgrowth.materials.load_spectrum`, read once per process and file content:
    ``digest`` (the SHA-256 of the file named) is only part of the key, so that a file edited
    between two sweeps of one process is read again."""
    from tapgrowth.materials import load_spectrum

    return load_spectrum(prony, equilibrium_modulus, creep, glassy_compliance)


def _spectrum_of(spec: Mapping[str, Any]) -> tuple[Any, Any]:
    """(CreepSpectrum or None, WLF or None) of the spectrum options."""
    from tapgrowth.fileio import file_sha256
    from tapgrowth.materials import WLF

    path = spec.get("prony", spec.get("creep_spectrum"))
    try:
        digest = None if path is None else file_sha256(path)
    except OSError:
        digest = None  # load_spectrum names the file that cannot be read
    spectrum = _load_spectrum(
        spec.get("prony"),
        float(spec.get("equilibrium_modulus", 0.0)),
        spec.get("creep_spectrum"),
        float(spec.get("glassy_compliance", 0.0)),
        digest,
    )
    wlf = WLF.parse(spec["wlf"]) if "wlf" in spec else None
    if spectrum is None and (wlf is not None or spec):
        raise ConfigError(
            f"options: {sorted(spec)} need a spectrum: options.prony or options.creep_spectrum"
        )
    return spectrum, wlf


def _check_growth_options(model: str, options: Mapping[str, Any]) -> None:
    """The options of a growth model against its declaration in :data:`tapgrowth.growth.MODELS`
    and :data:`tapgrowth.materials.SPECTRUM_OPTIONS` (the messages start with ``options.``; a
    spectrum file is read once here)."""
    from tapgrowth.growth import MODELS

    options, spec = _split_spectrum_options(options)
    if spec:
        try:
            _spectrum_of(spec)
        except TapgrowthError as exc:
            msg = str(exc)
            raise ConfigError(msg if msg.startswith("options") else f"options: {msg}") from None
    specs = {o.name: o for o in MODELS[model].specs}
    for key, value in options.items():
        if key not in specs:
            raise ConfigError(
                f"options.{key}: model {model!r} takes no option {key!r}; it takes "
                f"{list(specs) + list(_spectrum_options())}"
            )
        try:
            specs[key].check(value)
        except ParameterError as exc:
            raise ConfigError(f"options.{exc}") from None


def _check_growth_fixed(
    params: Mapping[str, float], options: Mapping[str, Any] | None = None
) -> None:
    from tapgrowth.params import GrowthParameters

    GrowthParameters.from_flat(**params)


def run_growth(
    model: str, params: Mapping[str, float], options: Mapping[str, Any]
) -> dict[str, Any]:
    """One growth-model point: ``simulate(GrowthParameters.from_flat(**params), model)``, or
    with :meth:`GrowthParameters.from_flat_spectrum` when the options name a spectrum."""
    from tapgrowth.growth import simulate
    from tapgrowth.params import GrowthParameters

    options, spec = _split_spectrum_options(options)
    if spec:
        spectrum, wlf = _spectrum_of(spec)
        flat: dict[str, Any] = dict(params)
        gp = GrowthParameters.from_flat_spectrum(spectrum, wlf=wlf, **flat)
    else:
        gp = GrowthParameters.from_flat(**params)
    s = simulate(gp, model, **options).summary
    return {k: getattr(s, k) for k in GROWTH_QUANTITIES}


def _growth_adapter(model: Any) -> ModelAdapter:
    """The sweep adapter of growth model ``model`` (a :class:`tapgrowth.growth.GrowthModel`)."""
    from tapgrowth.materials import SPECTRUM_FILE_OPTIONS

    return ModelAdapter(
        name=model.name,
        title=f"{model.title} ({model.equations})",
        parameters=_LazyUnits(),
        quantities=GROWTH_QUANTITIES,
        run=functools.partial(run_growth, model.name),
        check_options=functools.partial(_check_growth_options, model.name),
        check_fixed=_check_growth_fixed,
        file_options=SPECTRUM_FILE_OPTIONS,
    )


class _LazyUnits(Mapping[str, str]):
    """The GrowthParameters field units, read on first use (keeps the import light)."""

    def __getitem__(self, key: str) -> str:
        return _growth_parameter_units()[key]

    def __iter__(self) -> Any:
        return iter(_growth_parameter_units())

    def __len__(self) -> int:
        return len(_growth_parameter_units())

    def __reduce__(self) -> Any:
        return (_LazyUnits, ())


# ---------------------------------------------------------------- time-domain simulator

DYNAMICS_QUANTITIES: dict[str, QuantitySpec] = {
    "min_amplitude": QuantitySpec("m", "float", "smallest first-harmonic amplitude on the curve"),
    "min_amplitude_approach": QuantitySpec("m", "float", "smallest amplitude on the approach"),
    "min_amplitude_retract": QuantitySpec("m", "float", "smallest amplitude on the retract"),
    "max_hysteresis": QuantitySpec("m", "float", "largest |A_retract - A_approach| at the same zc"),
    "hysteresis_width": QuantitySpec(
        "m", "float", "zc range where the branches differ by more than 5 % of the free amplitude"
    ),
    "max_force": QuantitySpec("N", "float", "largest peak tip-sample force"),
    "max_dissipated_energy": QuantitySpec("J", "float", "largest energy dissipated per cycle"),
    "max_height": QuantitySpec("m", "float", "largest protuberance height"),
    "min_gap": QuantitySpec("m", "float", "smallest tip-sample gap"),
}


def _dynamics_parameter_units() -> dict[str, str]:
    from tapgrowth.sweep import _dynamics

    return _dynamics.parameter_units()


class _LazyDynamicsUnits(_LazyUnits):
    def __getitem__(self, key: str) -> str:
        return _dynamics_parameter_units()[key]

    def __iter__(self) -> Any:
        return iter(_dynamics_parameter_units())

    def __len__(self) -> int:
        return len(_dynamics_parameter_units())

    def __reduce__(self) -> Any:
        return (_LazyDynamicsUnits, ())


def run_dynamics(params: Mapping[str, float], options: Mapping[str, Any]) -> dict[str, Any]:
    """One approach–retract curve of :mod:`tapgrowth.dynamics` summarised (see ``_dynamics``)."""
    from tapgrowth.sweep import _dynamics

    return _dynamics.run_point(params, options)


def _check_dynamics_options(options: Mapping[str, Any]) -> None:
    from tapgrowth.sweep import _dynamics

    _dynamics.check_options(options)


def _check_dynamics_fixed(
    params: Mapping[str, float], options: Mapping[str, Any] | None = None
) -> None:
    from tapgrowth.sweep import _dynamics

    _dynamics.check_fixed(params, options or {})


# ---------------------------------------------------------------- registry

ADAPTERS: dict[str, ModelAdapter] = {
    **{name: _growth_adapter(m) for name, m in MODELS.items()},
    "dynamics": ModelAdapter(
        name="dynamics",
        title="time-domain simulator: one approach-retract curve per point",
        parameters=_LazyDynamicsUnits(),
        quantities=DYNAMICS_QUANTITIES,
        run=run_dynamics,
        check_options=_check_dynamics_options,
        check_fixed=_check_dynamics_fixed,
        file_options=("prony",),
    ),
}


def register_adapter(adapter: ModelAdapter, *, replace: bool = False) -> ModelAdapter:
    """Add ``adapter`` to :data:`ADAPTERS` (``replace=True`` to override a name)."""
    if adapter.name in ADAPTERS and not replace:
        raise ParameterError(f"model adapter {adapter.name!r} is already registered")
    ADAPTERS[adapter.name] = adapter
    return adapter


def get_adapter(name: str) -> ModelAdapter:
    """The adapter registered as ``name``, or imported from ``"module:attribute"``."""
    if name in ADAPTERS:
        return ADAPTERS[name]
    if ":" in name:
        module, _, attr = name.partition(":")
        try:
            obj = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError) as exc:
            raise ConfigError(f"model = {name!r}: cannot import it ({exc})") from None
        if not isinstance(obj, ModelAdapter):
            raise ConfigError(f"model = {name!r} is not a tapgrowth.sweep.ModelAdapter")
        return obj
    raise ConfigError(
        f"model = {name!r}: must be one of {list(ADAPTERS)} or 'module:attribute' of a ModelAdapter"
    )


def evaluate_point(
    run: RunFunction,
    quantities: Mapping[str, QuantitySpec],
    options: Mapping[str, Any],
    params: Mapping[str, float],
) -> dict[str, Any]:
    """Run one point and coerce its quantities to their declared kinds.

    Takes the adapter's ``run`` function rather than its name so that a task pickles to a
    worker with everything it needs (a worker never consults the registry).
    """
    out = run(params, options)
    values: dict[str, Any] = {}
    for key, spec in quantities.items():
        if key not in out:
            raise ConfigError(f"the model returned no quantity {key!r}")
        v = out[key]
        if spec.kind == "bool":
            values[key] = bool(v)
        elif spec.kind == "int":
            values[key] = int(v)
        else:
            values[key] = float(v)
    return values
