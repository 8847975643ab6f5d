"""The ``dynamics`` sweep adapter: one stepwise approach–retract curve of the time-domain
simulator (:func:`tapgrowth.dynamics.approach_retract`) per grid point, summarised.

Parameters (flat names, SI): the numeric inputs of
:meth:`tapgrowth.dynamics.TappingSystem.from_flat` — the fields of the cantilever, tip,
contact model, surface and numerics, ``free_amplitude`` and ``j0_fext`` (the paper's product,
mapped to J0 = J0·F_ext / F_ext(a0) when ``compliance`` is not given; ``drive_frequency``
defaults to the resonance, as ``tapgrowth dynamics approach-retract``) — and the curve's
:class:`~tapgrowth.dynamics.system.DistanceRange`: ``zc_start`` (default A_f + 12 nm),
``zc_stop`` (A_f − 4 nm) and ``zc_step`` (0.5 nm).  A field added to a parameter class is a
parameter here with no edit.

Options: ``surface`` (the surface ``kind``; default ``rigid``), ``force_law``,
``sample_force``, ``scheme`` (their choices are those of the fields), ``retrace`` (default
true), ``from_rest`` (default false: every point from rest over an undeformed surface, the
protocol of the published generalized-Maxwell tables); the Prony series of the
generalized-Maxwell surface, ``prony`` (a two-column file τ_i [s], G_i [Pa], as
``--prony``; a relative path is taken from the working directory) or ``prony_times`` and
``prony_moduli`` (comma-separated lists, units allowed: ``"1us,30us"``, ``"3e8,2e7"``);
and the eigenmodes ``mode_frequency``, ``mode_stiffness``, ``mode_quality`` (comma-separated
lists of one length, 1 to 3 modes, the first mode first, as the CLI's options).  The
equilibrium modulus G_e, ``free_amplitude`` and every other numeric field stay grid
parameters.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["check_fixed", "check_options", "parameter_units", "run_point", "summarize_curve"]


HYSTERESIS_THRESHOLD = 0.05  # of the free amplitude

# option name -> the field of TappingSystem.from_flat it sets (the choice fields)
_CHOICE_OPTIONS = {
    "surface": "kind",
    "force_law": "force_law",
    "sample_force": "sample_force",
    "scheme": "scheme",
}
# list options (comma-separated strings) -> the SI unit of their items
_LIST_OPTIONS = {
    "prony_times": "s",
    "prony_moduli": "Pa",
    "mode_frequency": "Hz",
    "mode_stiffness": "N/m",
    "mode_quality": "",
}
_BOOL_OPTIONS = ("retrace", "from_rest")
_OPTIONS = (*_CHOICE_OPTIONS, *_BOOL_OPTIONS, "prony", *_LIST_OPTIONS)


def _choice_fields() -> dict[str, Any]:
    from tapgrowth.dynamics.system import TappingSystem

    fields = TappingSystem.flat_fields()
    return {opt: fields[name] for opt, name in _CHOICE_OPTIONS.items()}


@functools.lru_cache(maxsize=1)
def parameter_units() -> dict[str, str]:
    """``{parameter: SI unit}`` of every numeric input of the simulator: the fields of
    :meth:`~tapgrowth.dynamics.TappingSystem.from_flat` that are not choices, and those of
    :class:`~tapgrowth.dynamics.system.DistanceRange`."""
    import dataclasses

    from tapgrowth.dynamics.system import DistanceRange, TappingSystem

    out: dict[str, str] = {}
    for name, f in TappingSystem.flat_fields().items():
        if f.metadata.get("choices"):  # choices (force_law, kind, scheme...) are options
            continue
        out[name] = str(f.metadata["unit"])
    out.update({f.name: str(f.metadata["unit"]) for f in dataclasses.fields(DistanceRange)})
    return out


def check_options(options: Mapping[str, Any]) -> None:
    """ConfigError naming a bad option."""
    from tapgrowth.sweep.models import ConfigError

    choices: dict[str, tuple[Any, ...]] = {
        opt: tuple(f.metadata["choices"]) for opt, f in _choice_fields().items()
    }
    for key in _BOOL_OPTIONS:
        choices[key] = (True, False)
    for key, value in options.items():
        if key in _LIST_OPTIONS or key == "prony":
            continue
        if key not in choices:
            raise ConfigError(
                f"options.{key}: model 'dynamics' takes no option {key!r}; "
                f"it takes {list(_OPTIONS)}"
            )
        if value not in choices[key] or (key in _BOOL_OPTIONS and not isinstance(value, bool)):
            raise ConfigError(f"options.{key} = {value!r}: must be one of {list(choices[key])}")
    if "prony" in options and ("prony_times" in options or "prony_moduli" in options):
        raise ConfigError("options.prony: give a file or prony_times/prony_moduli, not both")
    if ("prony_times" in options) != ("prony_moduli" in options):
        raise ConfigError("options.prony_times, options.prony_moduli: give both or neither")
    _model_lists(options)  # the lists and the file parse, with their units
    if options.get("surface") == "generalized-maxwell" and not (
        "prony" in options or "prony_times" in options
    ):
        raise ConfigError(
            "options.surface = 'generalized-maxwell': needs options.prony (a file) or "
            "options.prony_times and options.prony_moduli"
        )
    mode_keys = [k for k in ("mode_frequency", "mode_stiffness", "mode_quality") if k in options]
    if mode_keys and len(mode_keys) != 3:
        raise ConfigError(
            "options.mode_frequency, options.mode_stiffness, options.mode_quality: give all "
            "three lists or none"
        )


def _parse_list(key: str, value: Any) -> tuple[float, ...]:
    """A comma-separated list option (``"45kHz,280kHz"``; a bare number is SI) in the SI unit
    of :data:`_LIST_OPTIONS`."""
    from tapgrowth.sweep.models import ConfigError
    from tapgrowth.units import UnitError, parse_quantity

    if isinstance(value, bool) or not isinstance(value, str | int | float):
        raise ConfigError(f"options.{key} = {value!r}: must be a comma-separated string")
    items = [v.strip() for v in str(value).split(",") if v.strip()]
    if not items:
        raise ConfigError(f"options.{key} = {value!r}: an empty list")
    try:
        return tuple(parse_quantity(v, _LIST_OPTIONS[key], name=f"options.{key}") for v in items)
    except UnitError as exc:
        raise ConfigError(str(exc)) from None


@functools.lru_cache(maxsize=8)
def _prony_file(path: str, digest: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(τ_i, G_i) of a Prony file, read once per process and content (``digest``, its SHA-256,
    is only part of the key: a file edited between two sweeps of one process is read again)."""
    from tapgrowth.materials import read_prony_file

    spectrum = read_prony_file(path)
    return tuple(float(t) for t in spectrum.times), tuple(float(g) for g in spectrum.moduli)


def _model_lists(options: Mapping[str, Any]) -> dict[str, tuple[float, ...]]:
    """The flat inputs of :meth:`TappingSystem.from_flat` that the list options and the
    Prony file give: ``prony_times``, ``prony_moduli`` and the mode lists."""
    from tapgrowth.errors import DataError
    from tapgrowth.fileio import file_sha256
    from tapgrowth.sweep.models import ConfigError

    out = {k: _parse_list(k, options[k]) for k in _LIST_OPTIONS if k in options}
    if "prony" in options:
        if not isinstance(options["prony"], str):
            raise ConfigError(f"options.prony = {options['prony']!r}: must be a file name")
        try:
            digest = file_sha256(options["prony"])
            out["prony_times"], out["prony_moduli"] = _prony_file(options["prony"], digest)
        except (DataError, OSError) as exc:
            raise ConfigError(f"options.prony: {exc}") from None
    return out


def check_fixed(params: Mapping[str, float], options: Mapping[str, Any] | None = None) -> None:
    """ParameterError if the fixed parameters alone make no valid system with the model
    ``options`` (the surface and the force law decide which fields are read)."""
    build_system(params, options or {})
    _distances(params)


def _distances(params: Mapping[str, float]) -> Any:
    from tapgrowth.dynamics.system import DistanceRange

    return DistanceRange(
        **{k: params[k] for k in ("zc_start", "zc_stop", "zc_step") if k in params}
    )


def build_system(params: Mapping[str, float], options: Mapping[str, Any]) -> Any:
    """The :class:`~tapgrowth.dynamics.TappingSystem` of one point
    (:meth:`~tapgrowth.dynamics.TappingSystem.from_flat`; the surface is rigid by default)."""
    from tapgrowth.dynamics.params import check_given
    from tapgrowth.dynamics.system import TappingSystem
    from tapgrowth.errors import ParameterError

    p: dict[str, Any] = {
        k: v for k, v in params.items() if k not in ("zc_start", "zc_stop", "zc_step")
    }
    p["kind"] = options.get("surface", "rigid")
    for opt, name in _CHOICE_OPTIONS.items():
        if opt in options and opt != "surface":
            p[name] = options[opt]
    check_given(p["kind"], p)
    lists = _model_lists(options)
    if p["kind"] != "generalized-maxwell" and "prony_times" in lists:  # the arms' surface only
        raise ParameterError(
            f"options.prony: not read by surface = {p['kind']!r} (the Prony series is the "
            "generalized-maxwell surface's); leave it out or set surface = "
            "'generalized-maxwell'"
        )
    return TappingSystem.from_flat(**p, **lists)


def summarize_curve(result: Any, free_amplitude: float, zc_step: float) -> dict[str, float]:
    """The scalar quantities of an approach–retract curve (see ``DYNAMICS_QUANTITIES``)."""
    amp = np.asarray(result.amplitude, dtype=float)
    zc = np.asarray(result.zc, dtype=float)
    direction = np.asarray(result.direction).astype(str)
    app, ret = direction == "approach", direction == "retract"

    def nanmin(a: np.ndarray) -> float:
        return float(np.nanmin(a)) if a.size and np.isfinite(a).any() else math.nan

    def nanmax(a: np.ndarray) -> float:
        return float(np.nanmax(a)) if a.size and np.isfinite(a).any() else math.nan

    key = np.round(zc / abs(zc_step)).astype(np.int64)
    a_by = {int(k): a for k, a in zip(key[app], amp[app], strict=True)}
    diffs = [
        abs(a - a_by[int(k)]) for k, a in zip(key[ret], amp[ret], strict=True) if int(k) in a_by
    ]
    d = np.array(diffs, dtype=float)
    force = np.asarray(result.max_force, dtype=float)
    peak = float(force[np.nanargmax(np.abs(force))]) if np.isfinite(force).any() else math.nan
    return {
        "min_amplitude": nanmin(amp),
        "min_amplitude_approach": nanmin(amp[app]),
        "min_amplitude_retract": nanmin(amp[ret]),
        "max_hysteresis": nanmax(d) if d.size else math.nan,
        "hysteresis_width": (
            float(np.sum(d > HYSTERESIS_THRESHOLD * free_amplitude)) * abs(zc_step)
        )
        if d.size
        else math.nan,
        "max_force": peak,
        "max_dissipated_energy": nanmax(np.asarray(result.dissipated_energy, dtype=float)),
        "max_height": nanmax(np.asarray(result.height, dtype=float)),
        "min_gap": nanmin(np.asarray(result.min_gap, dtype=float)),
    }


def run_point(params: Mapping[str, float], options: Mapping[str, Any]) -> dict[str, Any]:
    """One approach–retract curve and its summary."""
    from tapgrowth.dynamics.spectroscopy import approach_retract

    system = build_system(params, options)
    af = system.free_amplitude
    start, stop, step = _distances(params).resolve(af)
    result = approach_retract(
        system,
        start,
        stop,
        step,
        bool(options.get("retrace", True)),
        from_rest=bool(options.get("from_rest", False)),
    )
    return summarize_curve(result, af, step)
