"""Growth models: the cycle map (Eqs. 12-14), the continuous Kelvin-Voigt model (Eqs. 9-10 with
Eq. 12) and the linearized solution (Eqs. 15-16, A9-A11), all returning :class:`GrowthResult`.

>>> from tapgrowth import GrowthParameters
>>> from tapgrowth.growth import simulate
>>> r = simulate(GrowthParameters(), model="kv")
>>> 4e-9 < r.summary.min_amplitude < 10e-9
True
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from tapgrowth.errors import ParameterError
from tapgrowth.growth.continuous import run_continuous, run_continuous_spectrum
from tapgrowth.growth.cyclemap import READINGS, run_map, run_map_spectrum
from tapgrowth.growth.linear import (
    a9_height,
    a9_variant_z,
    a10_z,
    a11_z,
    coefficients,
    eq16_height,
    p_from_j0fext,
    spectrum_coefficients,
    spectrum_eq16_height,
)
from tapgrowth.growth.options import ModelOption, options_table
from tapgrowth.growth.result import GrowthResult, GrowthSummary, summarize
from tapgrowth.growth.source import CONTINUATIONS, STATIC_FORCES, evaluate_source, pack_source
from tapgrowth.params import GrowthParameters
from tapgrowth.physics.residence import residence_fraction_linear

__all__ = [
    "MODELS",
    "OPTIONS",
    "GrowthModel",
    "GrowthResult",
    "GrowthSummary",
    "ModelOption",
    "a9_height",
    "a9_variant_z",
    "a10_z",
    "a11_z",
    "coefficients",
    "eq16_height",
    "options_table",
    "p_from_j0fext",
    "simulate",
]

Reading = Literal["literal", "elapsed", "kelvin-voigt"]
StaticForce = Literal["rectangular", "exact", "linearized"]
Continuation = Literal["physical", "printed"]
OnCollapse = Literal["stop", "saturate"]
Stiffness = Literal["contact", "cylinder"]

MAX_CYCLES = 50_000_000


# Every option of every growth model, declared once (the choices are the kernels' name tables).
OPTIONS: dict[str, ModelOption] = {
    o.name: o
    for o in (
        ModelOption(
            "reading",
            "choice",
            "elapsed",
            "reading of Eq. 13: as printed, the exponent as the elapsed time, or the exact "
            "Kelvin-Voigt cycle (see `tapgrowth.growth.cyclemap`)",
            tuple(READINGS),
        ),
        ModelOption(
            "static_force",
            "choice",
            "rectangular",
            "F_ext τres/T (Eq. 7), the exact cycle average of Eq. 5, or Eq. 15 linearized",
            tuple(STATIC_FORCES),
        ),
        ModelOption(
            "continuation",
            "choice",
            "physical",
            "below the start (z < 0): free amplitude and real gap, or Eq. 12 as printed",
            tuple(CONTINUATIONS),
        ),
        ModelOption(
            "on_collapse",
            "choice",
            "stop",
            "at A ≤ d_c/2: stop, or go on with τres = T",
            ("stop", "saturate"),
        ),
        ModelOption(
            "derjaguin",
            "bool",
            False,
            "multiply the force by the Derjaguin factor of the protuberance's cap (Sec. IV)",
        ),
        ModelOption(
            "stiffness",
            "choice",
            "contact",
            "the polymer's compliance: the local contact's J0 (Eq. 8), or a cylinder of "
            "diameter Φ = 2R growing from it, J0 (1 + h/Φ) (Sec. IV: GΦ → GΦ²/h past h = Φ)",
            ("contact", "cylinder"),
        ),
        ModelOption(
            "steps_per_cycle",
            "int",
            0,
            "0: adaptive steps of T/64 to 8T with per-cycle samples; n ≥ 1: fixed steps of T/n",
            low=0,
        ),
        ModelOption(
            "variant",
            "choice",
            "a9",
            "Eq. A9/A10, or Eq. 16 (constant residence time)",
            ("a9", "eq16"),
        ),
    )
}


@dataclass(frozen=True)
class GrowthModel:
    """A registered growth model: its name, what it implements, the options it takes
    (``specs``, declared in :data:`OPTIONS`) and the function that runs it."""

    name: str
    title: str
    equations: str
    specs: tuple[ModelOption, ...]
    run: Callable[..., GrowthResult]

    @functools.cached_property
    def options(self) -> tuple[str, ...]:
        """The names of the options the model takes."""
        return tuple(o.name for o in self.specs)

    @functools.cached_property
    def _option_set(self) -> frozenset[str]:
        return frozenset(self.options)


def _specs(*names: str) -> tuple[ModelOption, ...]:
    return tuple(OPTIONS[n] for n in names)


def _common(
    params: GrowthParameters,
    static_force: str,
    continuation: str,
    derjaguin: bool = False,
    stiffness: str = "contact",
) -> dict[str, Any]:
    tip, pol = params.tip, params.polymer
    gain = pol.compliance_for(tip) if static_force == "exact" else pol.j0_fext
    sp = pack_source(
        params.experiment.free_amplitude,
        tip.cutoff_distance,
        tip.contact_distance,
        tip.hamaker_constant * tip.tip_radius,
        gain,
        tip.tip_radius if derjaguin else 0.0,
        cylinder_diameter=2.0 * tip.tip_radius if stiffness == "cylinder" else 0.0,
    )
    return {
        "sp": sp,
        "static_mode": STATIC_FORCES[static_force],
        "continuation": CONTINUATIONS[continuation],
    }


def _n_cycles(params: GrowthParameters) -> tuple[int, bool]:
    exp = params.experiment
    duration = exp.max_duration()
    n = math.ceil(duration / params.cantilever.period - 1e-9)
    if duration < params.cantilever.period * (1 - 1e-9):
        raise ParameterError(f"duration = {duration!r} s is shorter than one drive period")
    if n > MAX_CYCLES:
        raise ParameterError(
            f"duration = {duration!r} s is {n} cycles, more than {MAX_CYCLES}: allowed "
            f"(0, {MAX_CYCLES * params.cantilever.period:.6g}] s at this drive frequency"
        )
    return n, exp.duration is None


def _initial_rate(params: GrowthParameters, c: dict[str, Any]) -> float:
    _, _, src, _ = evaluate_source(
        0.0,
        0.0,
        c["sp"],
        c["static_mode"],
        c["continuation"],
    )
    return src / _relaxation_time(params)


def _relaxation_time(params: GrowthParameters) -> float:
    """τ_N [s] times the polymer's time factor (its log10 shift and WLF a_T; 1 by default)."""
    return params.polymer.relaxation_time * params.polymer.time_factor()


def _finish(
    params: GrowthParameters,
    model: str,
    options: dict[str, Any],
    t: np.ndarray,
    h: np.ndarray,
    z: np.ndarray,
    amp: np.ndarray,
    phi: np.ndarray,
    rate0: float,
    collapse_time: float,
    collapse_cycle: int,
) -> GrowthResult:
    from tapgrowth import __version__

    piezo = params.experiment.piezo_velocity * t
    collapsed = collapse_cycle >= 0
    summary = summarize(
        t, amp, z, params.experiment.free_amplitude, rate0, collapsed, collapse_time, collapse_cycle
    )
    names = ("time", "piezo", "height", "z", "amplitude", "residence_fraction")
    arrays: dict[str, Any] = {}
    for name, a in zip(names, (t, piezo, h, z, amp, phi), strict=True):
        arr = np.ascontiguousarray(a, dtype=np.float64)
        arr.setflags(write=False)
        arrays[name] = arr
    return GrowthResult(
        **arrays,
        parameters=params,
        model=model,
        options=options,
        summary=summary,
        version=__version__,
    )


def _checked(model: str, arguments: dict[str, Any]) -> None:
    """Validate the options of ``model`` (the run function's own arguments, its defaults those
    of the registry: a test checks it) against the registry."""
    for o in MODELS[model].specs:
        o.check(arguments[o.name])


def simulate_map(
    params: GrowthParameters,
    *,
    reading: Reading = "elapsed",
    static_force: StaticForce = "rectangular",
    continuation: Continuation = "physical",
    on_collapse: OnCollapse = "stop",
    derjaguin: bool = False,
    stiffness: Stiffness = "contact",
) -> GrowthResult:
    """The cycle-by-cycle map of Eqs. 12-14 (see :mod:`tapgrowth.growth.cyclemap`).

    A polymer with a creep ``spectrum`` (:class:`tapgrowth.params.SpectrumPolymer`) runs one
    Kelvin-Voigt element per retardation time plus the glassy part
    (:func:`tapgrowth.growth.cyclemap.run_map_spectrum`).

    ``derjaguin=True`` multiplies the force by the sphere-sphere Derjaguin factor of the
    protuberance's cap (Sec. IV, :func:`tapgrowth.physics.derjaguin_factor` with Φ = 2R).
    ``stiffness="cylinder"`` multiplies the compliance by 1 + h/Φ, Φ = 2R (Sec. IV, see
    :func:`tapgrowth.growth.source.cylinder_compliance_factor`).
    """
    _checked("map", locals())
    saturate = on_collapse == "saturate"
    c = _common(params, static_force, continuation, derjaguin, stiffness)
    n_max, stop = _n_cycles(params)
    T = params.cantilever.period
    pol = params.polymer
    if getattr(pol, "spectrum", None) is None:
        n, h, z, amp, phi, kc = run_map(
            n_max,
            T,
            _relaxation_time(params),
            params.experiment.piezo_velocity,
            c["sp"],
            c["static_mode"],
            c["continuation"],
            READINGS[reading],
            stop,
            saturate,
        )
    else:
        w, lam, wg = pol.creep_elements()
        n, h, z, amp, phi, kc = run_map_spectrum(
            n_max,
            T,
            np.asarray(w),
            np.asarray(lam),
            wg,
            params.experiment.piezo_velocity,
            c["sp"],
            c["static_mode"],
            c["continuation"],
            READINGS[reading],
            stop,
            saturate,
        )
    sl = slice(0, n + 1)
    t = np.arange(n + 1) * T
    # dh/dt at 0+: the map's first increment over one period
    rate0 = float(h[1] / T) if n >= 1 else _initial_rate(params, c)
    opts = {
        "reading": reading,
        "static_force": static_force,
        "continuation": continuation,
        "on_collapse": on_collapse,
        "derjaguin": derjaguin,
        "stiffness": stiffness,
    }
    return _finish(
        params,
        "map",
        opts,
        t,
        h[sl],
        z[sl],
        amp[sl],
        phi[sl],
        rate0,
        kc * T if kc >= 0 else math.nan,
        int(kc),
    )


def simulate_continuous(
    params: GrowthParameters,
    *,
    static_force: StaticForce = "rectangular",
    continuation: Continuation = "physical",
    on_collapse: OnCollapse = "stop",
    steps_per_cycle: int = 0,
    derjaguin: bool = False,
    stiffness: Stiffness = "contact",
) -> GrowthResult:
    """The Kelvin-Voigt equation with the exact residence time
    (see :mod:`tapgrowth.growth.continuous`).

    ``steps_per_cycle``: 0 (default) adaptive steps of T/64 to 8T with per-cycle samples; n ≥ 1
    fixed steps of T/n.  ``derjaguin``: as in :func:`simulate_map`.
    """
    _checked("kv", locals())
    saturate = on_collapse == "saturate"
    c = _common(params, static_force, continuation, derjaguin, stiffness)
    n_max, stop = _n_cycles(params)
    T = params.cantilever.period
    pol = params.polymer
    if getattr(pol, "spectrum", None) is None:
        n, t, h, z, amp, phi, tc, _n_steps = run_continuous(
            n_max,
            int(steps_per_cycle),
            T,
            _relaxation_time(params),
            params.experiment.piezo_velocity,
            c["sp"],
            c["static_mode"],
            c["continuation"],
            stop,
            saturate,
        )
        rate0 = _initial_rate(params, c)
    else:
        w, lam, wg = pol.creep_elements()
        n, t, h, z, amp, phi, tc, _n_steps, rate0 = run_continuous_spectrum(
            n_max,
            int(steps_per_cycle),
            T,
            np.asarray(w, dtype=np.float64),
            np.asarray(lam, dtype=np.float64),
            float(wg),
            params.experiment.piezo_velocity,
            c["sp"],
            c["static_mode"],
            c["continuation"],
            stop,
            saturate,
        )
    sl = slice(0, n + 1)
    kc = math.floor(tc / T) + 1 if tc >= 0 else -1
    opts = {
        "static_force": static_force,
        "continuation": continuation,
        "on_collapse": on_collapse,
        "steps_per_cycle": steps_per_cycle,
        "derjaguin": derjaguin,
        "stiffness": stiffness,
    }
    return _finish(
        params,
        "kv",
        opts,
        t[sl],
        h[sl],
        z[sl],
        amp[sl],
        phi[sl],
        float(rate0),
        tc if tc >= 0 else math.nan,
        kc,
    )


def simulate_linear(
    params: GrowthParameters,
    *,
    variant: Literal["a9", "eq16"] = "a9",
    on_collapse: OnCollapse = "stop",
) -> GrowthResult:
    """The linearized solution: Eq. A9/A10 (``variant="a9"``) or Eq. 16 (``"eq16"``,
    constant residence time).  Sampled once per cycle like the other models.

    The solution is valid while c = P/(2A_f) < 1; for c ≥ 1, β_e ≤ 0 and h grows
    exponentially (the linear avalanche): it is flagged as a collapse where A reaches d_c/2.
    It ends at the recovery (z back to 0) whatever the duration: beyond it the tip no longer
    reaches the sample and Eq. 15 does not describe the residence.
    """
    _checked("linear", locals())
    saturate = on_collapse == "saturate"
    n_max, _ = _n_cycles(params)
    T = params.cantilever.period
    exp, tip, pol = params.experiment, params.tip, params.polymer
    af, vp, dc = exp.free_amplitude, exp.piezo_velocity, tip.cutoff_distance
    p = p_from_j0fext(pol.j0_fext, dc)
    t = np.arange(n_max + 1) * T
    if getattr(pol, "spectrum", None) is not None:
        # the Laplace route for a creep spectrum (see tapgrowth.growth.linear); sample 0 is
        # the state before the tip acts, as in the other models
        w, lam, wg = pol.creep_elements()
        P = p / math.sqrt(af)
        if variant == "a9":
            sol = spectrum_coefficients(P, af, vp, w, lam, wg)
            h = sol.height(t)
            rate0 = sol.rate()
        else:
            h = spectrum_eq16_height(t, P, w, lam, wg)
            rate0 = float(P * sum(wi / li for wi, li in zip(w, lam, strict=True)))
        h[0] = 0.0
    elif variant == "a9":
        beta = 1.0 / _relaxation_time(params)
        h = a9_height(t, p, beta, af, vp)
        co = coefficients(p, beta, af, vp)
        rate0 = co.s_e * co.beta_e - co.c * co.beta / co.beta_e * vp
    else:
        tau = _relaxation_time(params)
        h = eq16_height(t, pol.j0_fext, dc, af, tau)
        rate0 = p / math.sqrt(af) * (1.0 / tau)
    z = h - vp * t
    amp = np.where(z > 0, af - z, af)
    phi = np.clip(residence_fraction_linear(z, af, dc), 0.0, 1.0)
    n = n_max
    kc = -1
    bad = np.flatnonzero(~np.isfinite(amp) | (amp <= dc / 2))
    if bad.size:
        kc = int(bad[0])
        if not saturate:
            n = kc
        amp = np.where(np.isfinite(amp), np.maximum(amp, dc / 2), dc / 2)
        phi = np.where(amp <= dc / 2, 1.0, phi)
    # Eq. A9 describes the growth while the tip reaches the sample (z >= 0, Eq. 15); past the
    # recovery its drift term -c(beta/beta_e) v_p t would drive h negative: it ends there,
    # whatever the duration.
    pos = np.flatnonzero(z[: n + 1] > 0)
    if pos.size:
        rec = np.flatnonzero(z[pos[0] : n + 1] <= 0)
        if rec.size:
            n = min(n, int(pos[0] + rec[0]))
    sl = slice(0, n + 1)
    opts = {"variant": variant, "on_collapse": on_collapse}
    return _finish(
        params,
        "linear",
        opts,
        t[sl],
        h[sl],
        z[sl],
        amp[sl],
        phi[sl],
        rate0,
        kc * T if kc >= 0 else math.nan,
        kc,
    )


MODELS: dict[str, GrowthModel] = {
    "map": GrowthModel(
        "map",
        "cycle-by-cycle map",
        "Eqs. 12-14",
        _specs("reading", "static_force", "continuation", "on_collapse", "derjaguin", "stiffness"),
        simulate_map,
    ),
    "kv": GrowthModel(
        "kv",
        "continuous Kelvin-Voigt model, exact residence time",
        "Eqs. 9-10 with Eq. 12",
        _specs(
            "static_force",
            "continuation",
            "on_collapse",
            "steps_per_cycle",
            "derjaguin",
            "stiffness",
        ),
        simulate_continuous,
    ),
    "linear": GrowthModel(
        "linear",
        "linearized analytical solution",
        "Eqs. 15-16, A9-A10",
        _specs("variant", "on_collapse"),
        simulate_linear,
    ),
}


def simulate(
    params: GrowthParameters | None = None, model: str = "kv", **options: Any
) -> GrowthResult:
    """Run growth model ``model`` (``"map"``, ``"kv"``, ``"linear"``) on ``params``.

    Options by model: see :data:`MODELS` and :data:`OPTIONS` (``reading`` for the map;
    ``static_force``, ``continuation``, ``on_collapse``, ``derjaguin`` for map and kv;
    ``steps_per_cycle`` for kv; ``variant`` for linear).  An unknown model, an option the
    model does not take or a bad value raises :class:`~tapgrowth.errors.ParameterError`
    naming it and what is allowed.
    """
    if params is None:
        params = GrowthParameters()
    if model not in MODELS:
        raise ParameterError(f"model = {model!r}: must be one of {list(MODELS)}")
    m = MODELS[model]
    if options and not m._option_set.issuperset(options):
        unknown = set(options).difference(m.options)
        raise ParameterError(
            f"model {model!r} takes no option {sorted(unknown)}; it takes {list(m.options)}"
        )
    return m.run(params, **options)  # the run function validates against the registry
