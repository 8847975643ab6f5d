"""The ``dynamics`` sweep adapter: one stepwise approach–retract curve of the time-domain
simulator (:func:`tapgrowth.dynamics.approach_retract`) per grid point, summarised.

Parameters (flat names, SI): the fields of :class:`tapgrowth.dynamics.TappingSystem` —
``resonance_frequency``, ``quality_factor``, ``drive_frequency`` (default: the resonance, as
``tapgrowth dynamics approach-retract``), ``spring_constant``, ``hamaker_constant``,
``tip_radius``, ``contact_distance``, ``cutoff_distance``, ``effective_modulus``,
``contact_damping``, ``step_force``, ``compliance`` (J0 of the surface), ``relaxation_time``,
``glassy_compliance``, ``steps_per_period``, ``periods_per_point``, ``averaging_periods``,
``free_amplitude`` — plus ``j0_fext`` (the paper's product, mapped to J0 = J0·F_ext / F_ext(a0)
when ``compliance`` is not given) and the curve's ``zc_start`` (default A_f + 12 nm),
``zc_stop`` (A_f − 4 nm) and ``zc_step`` (0.5 nm).

Options: ``surface`` (``rigid``, ``kelvin-voigt``, ``sls``; default ``rigid``),
``force_law``, ``sample_force``, ``retrace`` (default true), ``scheme`` (``ifrk4``, ``rk4``).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["check_fixed", "check_options", "parameter_units", "run_point", "summarize_curve"]

_EXTRA_UNITS = {"j0_fext": "m", "zc_start": "m", "zc_stop": "m", "zc_step": "m"}
_OPTIONS = ("surface", "force_law", "sample_force", "retrace", "scheme")
HYSTERESIS_THRESHOLD = 0.05  # of the free amplitude


def _require() -> Any:
    try:
        import tapgrowth.dynamics as dyn
    except ImportError:  # pragma: no cover - the package ships it
        raise ValueError(
            "model 'dynamics' needs tapgrowth.dynamics, which is not available here"
        ) from None
    return dyn


@functools.lru_cache(maxsize=1)
def parameter_units() -> dict[str, str]:
    """``{parameter: SI unit}`` of every numeric input of the simulator."""
    dyn = _require()
    out: dict[str, str] = {}
    for name, d in dyn.TappingSystem().describe().items():
        if isinstance(d["value"], str):  # choices (force_law, kind, scheme...) are options
            continue
        out[name] = str(d["unit"])
    out.update(_EXTRA_UNITS)
    return out


def check_options(options: Mapping[str, Any]) -> None:
    """ValueError naming a bad option."""
    from tapgrowth.dynamics.integrator import SCHEMES
    from tapgrowth.dynamics.params import FORCE_LAWS, SAMPLE_FORCES, SURFACE_KINDS

    choices: dict[str, tuple[Any, ...]] = {
        "surface": tuple(SURFACE_KINDS),
        "force_law": tuple(FORCE_LAWS),
        "sample_force": tuple(SAMPLE_FORCES),
        "retrace": (True, False),
        "scheme": SCHEMES,
    }
    for key, value in options.items():
        if key not in choices:
            raise ValueError(
                f"options.{key}: model 'dynamics' takes no option {key!r}; "
                f"it takes {list(_OPTIONS)}"
            )
        if value not in choices[key] or (key == "retrace" and not isinstance(value, bool)):
            raise ValueError(f"options.{key} = {value!r}: must be one of {list(choices[key])}")


def check_fixed(params: Mapping[str, float]) -> None:
    """ValueError if the fixed parameters alone make no valid system."""
    build_system(params, {})


def build_system(params: Mapping[str, float], options: Mapping[str, Any]) -> Any:
    """The :class:`~tapgrowth.dynamics.TappingSystem` of one point."""
    import dataclasses

    dyn = _require()
    from tapgrowth.params import Cantilever, Tip

    p = dict(params)
    for k in ("zc_start", "zc_stop", "zc_step"):
        p.pop(k, None)
    j0_fext = p.pop("j0_fext", None)

    def take(cls: type) -> dict[str, Any]:
        names = {f.name for f in dataclasses.fields(cls)}
        return {k: p.pop(k) for k in list(p) if k in names}

    cant_kw = take(Cantilever)
    cant_kw.setdefault(
        "drive_frequency", cant_kw.get("resonance_frequency", Cantilever().resonance_frequency)
    )
    cant = Cantilever(**cant_kw)
    tip = Tip(**take(Tip))
    contact_kw = take(dyn.ContactModel)
    if "force_law" in options:
        contact_kw["force_law"] = options["force_law"]
    contact = dyn.ContactModel(**contact_kw)
    surf_kw = take(dyn.Surface)
    surf_kw["kind"] = options.get("surface", "rigid")
    if "sample_force" in options:
        surf_kw["sample_force"] = options["sample_force"]
    if "compliance" not in surf_kw:
        surf_kw["compliance"] = (15e-9 if j0_fext is None else j0_fext) / tip.force_at_contact
    elif j0_fext is not None:
        raise ValueError("give compliance or j0_fext, not both")
    surface = dyn.Surface(**surf_kw)
    numerics_kw = take(dyn.Numerics)
    if "scheme" in options:
        numerics_kw["scheme"] = options["scheme"]
    numerics = dyn.Numerics(**numerics_kw)
    free_amplitude = p.pop("free_amplitude", 10e-9)
    if p:
        raise ValueError(f"model 'dynamics' has no parameter {sorted(p)[0]!r}")
    return dyn.TappingSystem(
        cantilever=cant,
        tip=tip,
        contact=contact,
        surface=surface,
        free_amplitude=free_amplitude,
        numerics=numerics,
    )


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
    dyn = _require()
    system = build_system(params, options)
    af = system.free_amplitude
    start = params.get("zc_start", af + 12e-9)
    stop = params.get("zc_stop", af - 4e-9)
    step = params.get("zc_step", 0.5e-9)
    result = dyn.approach_retract(system, start, stop, step, bool(options.get("retrace", True)))
    return summarize_curve(result, af, step)
