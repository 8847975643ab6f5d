"""The registry of fit models: each model's parameters (name, unit, bounds, scale, starting
value), its model function z(t), and what it needs from the curve.

Everything that offers a choice of fit model is derived from :data:`FIT_MODELS`: the fit
itself (:func:`tapgrowth.analysis.fitting.fit_curve`), ``tapgrowth fit --model`` and its
``--fix`` validation, the batch columns (:mod:`tapgrowth.analysis.batch`), and the table of
``docs/data.md`` (:func:`fit_models_markdown`).  A test walks the registry and checks every
consumer covers it exactly.

A model (:class:`FitModel`) observes z = A_f − A(t) on the retract segment, t measured from
the start of the growth t0.  Its parameters (:class:`FitParameter`) are fitted in scaled form
(value / scale, order 1); bounds are stated on the scaled value, the role of lmfit's parameter
hints.  :class:`FitProblem` is a model bound to prepared data (times, z, noise σ): the
parameter list, SI bounds and a residual vectorised over parameter sets — what a fit, a
profile-likelihood scan or a posterior sampler needs.

Adding a model: one function ``z(t, values, context) -> ndarray`` (SI), one :class:`FitModel`
entry passed to :func:`register_fit_model`; see ``docs/development.md``.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import functools
import hashlib
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.errors import ParameterError

if TYPE_CHECKING:
    from tapgrowth.materials import CreepSpectrum

__all__ = [
    "FIT_MODELS",
    "FitContext",
    "FitModel",
    "FitParameter",
    "FitProblem",
    "element_fit_model",
    "fit_model",
    "fit_model_names",
    "fit_models_markdown",
    "register_fit_model",
    "spectrum_digest",
    "spectrum_fit_model",
    "spectrum_models",
    "spectrum_record",
    "spectrum_shape",
    "takes_spectrum",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FitContext:
    """What a fit knows about its data besides the points.

    Attributes
    ----------
    free_amplitude : float
        A_f [m].
    piezo_velocity : float
        v_p [m/s].
    span : float
        The last fitted time t − t0 [s] (1 s when no point lies after t0); sets time scales.
    """

    free_amplitude: float
    piezo_velocity: float
    span: float = 1.0


@dataclass(frozen=True)
class FitParameter:
    """One fitted parameter.

    Attributes
    ----------
    name : str
        Its name in results, rows (``NAME``, ``NAME_stderr``) and ``--fix NAME=VALUE``.
    unit : str
        Its SI unit ("" dimensionless; ``^`` for powers: ``m^1.5``).
    description : str
        What it is, with the paper's symbol.
    scale : callable
        ``scale(context) -> float`` [unit]: the fit varies value / scale (order 1).
    scale_doc : str
        The scale in words (for the docs table).
    lower, upper : float or callable
        Bounds of the *scaled* value (a callable takes the :class:`FitContext`).
    bounds_doc : str
        The bounds in words, SI (for the docs table).
    start_clip : (float, float) or None
        A starting scaled value is moved into this interval (a guess at a bound is useless).
    """

    name: str
    unit: str
    description: str
    scale: Callable[[FitContext], float]
    scale_doc: str
    lower: float | Callable[[FitContext], float] = -math.inf
    upper: float | Callable[[FitContext], float] = math.inf
    bounds_doc: str = "unbounded"
    start_clip: tuple[float, float] | None = None

    def scaled_bounds(self, context: FitContext) -> tuple[float, float]:
        """(lower, upper) of value / scale."""
        lo = self.lower(context) if callable(self.lower) else self.lower
        hi = self.upper(context) if callable(self.upper) else self.upper
        return float(lo), float(hi)

    def bounds(self, context: FitContext) -> tuple[float, float]:
        """(lower, upper) in SI [unit]."""
        lo, hi = self.scaled_bounds(context)
        s = self.scale(context)
        return lo * s, hi * s

    def scaled_start(self, value: float, context: FitContext) -> float:
        """A starting value [SI] as the scaled value the minimiser starts from: 1 when not
        finite, then moved inside the bounds (and ``start_clip``)."""
        lo, hi = self.scaled_bounds(context)
        v0 = float(value) / self.scale(context)
        if not math.isfinite(v0):
            v0 = 1.0
        v0 = min(max(v0, lo if math.isfinite(lo) else v0), hi if math.isfinite(hi) else v0)
        if self.start_clip is not None:
            v0 = min(max(v0, self.start_clip[0]), self.start_clip[1])
        return v0


#: ``z(t, values, context) -> z`` [m] at times t − t0 [s]; ``values``: {name: SI value}
ModelFunction = Callable[[FloatArray, Mapping[str, float], FitContext], FloatArray]
#: ``guess(t, z, context, fix) -> {name: SI value}`` from the points with t ≥ t0
GuessFunction = Callable[
    [FloatArray, FloatArray, FitContext, Mapping[str, float]], dict[str, float]
]


@dataclass(frozen=True)
class FitModel:
    """A fit model: its parameters, model function and starting values.

    Attributes
    ----------
    name : str
        ``--model NAME``.
    title : str
        One line: what the model is.
    source : str
        The equation it evaluates (paper equation or module).
    parameters : tuple of FitParameter
        In the order of results and rows.
    function : callable
        ``z(t, values, context)`` [m] (:data:`ModelFunction`).
    guess : callable
        Starting values [SI] (:data:`GuessFunction`); the parameters held fixed are given.
    vector_function : callable or None
        Optional ``z(t, values, context)`` where each value is an array of parameter sets
        (shape ``(n,)``); returns shape ``(n, len(t))``.  Without it :class:`FitProblem`
        evaluates the sets one by one.
    requires : tuple of str
        What the model needs from the curve and its metadata.
    spectrum : CreepSpectrum or None
        The creep-spectrum shape the model uses (a model of :func:`spectrum_fit_model`),
        None for a model without one.
    with_spectrum : callable or None
        ``with_spectrum(shape) -> FitModel``: the same model for another creep-spectrum shape
        (what :func:`spectrum_shape` uses); None for a model that takes no spectrum.
    growth_model : str or None
        ``"kv"`` or ``"map"`` for a model whose function is that growth model run through
        :func:`tapgrowth.growth.simulate` with parameters (J0·F_ext, τN, d_c, α) (kv, map and
        the models of :func:`spectrum_fit_model`): a posterior sampler then evaluates all its
        walkers in one compiled call (:mod:`tapgrowth.analysis.kv_likelihood`).  None: the
        model's own function.
    creep_sets : callable or None
        For a model of a growth model whose parameters are not (J0·F_ext, τN, d_c, α) (the
        element models): ``creep_sets(theta) -> (core, elements)``, for parameter sets θ
        (n, k) in the model's order the compiled likelihood's inputs — ``core`` (n, 4) =
        (J0·F_ext [m], τN [s], d_c [m], α), NaN in a set the model has no value for, and
        ``elements`` (:data:`tapgrowth.analysis.kv_likelihood.CreepSets`).
    """

    name: str
    title: str
    source: str
    parameters: tuple[FitParameter, ...]
    function: ModelFunction
    guess: GuessFunction
    vector_function: Callable[..., FloatArray] | None = None
    requires: tuple[str, ...] = (
        "retract segment, amplitude calibrated [m]",
        "free amplitude A_f",
        "piezo velocity v_p (metadata or time channel)",
    )
    spectrum: CreepSpectrum | None = None
    with_spectrum: Callable[[CreepSpectrum], FitModel] | None = None
    growth_model: str | None = None
    creep_sets: Callable[[FloatArray], tuple[FloatArray, Any]] | None = None

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names, in order."""
        return tuple(p.name for p in self.parameters)

    @property
    def units(self) -> dict[str, str]:
        """``{name: SI unit}``."""
        return {p.name: p.unit for p in self.parameters}

    def parameter(self, name: str) -> FitParameter:
        """The parameter ``name`` (:class:`ParameterError` naming the choices otherwise)."""
        for p in self.parameters:
            if p.name == name:
                return p
        raise ParameterError(
            f"parameter {name!r}: model {self.name} has parameters {', '.join(self.names)}"
        )

    def check_fixed(self, fix: Mapping[str, float]) -> None:
        """Raise :class:`ParameterError` for a fixed name that is not a parameter."""
        unknown = sorted(set(fix) - set(self.names))
        if unknown:
            raise ParameterError(
                f"--fix {unknown}: model {self.name} has parameters {list(self.names)}"
            )

    def z(self, t: FloatArray, values: Mapping[str, float], context: FitContext) -> FloatArray:
        """The model z(t) [m] at parameter ``values`` [SI]."""
        return self.function(np.asarray(t, dtype=np.float64), values, context)


FIT_MODELS: dict[str, FitModel] = {}


def register_fit_model(model: FitModel) -> FitModel:
    """Add ``model`` to :data:`FIT_MODELS` after checking its contract (a new name, unique
    parameter names, positive scales and a lower bound below the upper at a typical context;
    the test suite also parses every unit and runs every model function)."""
    if not model.name or model.name in FIT_MODELS:
        raise ParameterError(f"fit model {model.name!r}: empty or already registered")
    if len(set(model.names)) != len(model.names) or not model.names:
        raise ParameterError(f"fit model {model.name}: parameter names {model.names} not unique")
    ctx = FitContext(free_amplitude=30e-9, piezo_velocity=400e-9, span=5e-3)
    for p in model.parameters:
        lo, hi = p.scaled_bounds(ctx)
        if not (p.scale(ctx) > 0 and lo < hi):
            raise ParameterError(f"fit model {model.name}: parameter {p.name} has bad scale/bounds")
    FIT_MODELS[model.name] = model
    return model


def fit_model_names() -> tuple[str, ...]:
    """The registered model names, in registration order."""
    return tuple(FIT_MODELS)


def fit_model(name: str) -> FitModel:
    """The registered model ``name`` (:class:`ParameterError` naming the choices otherwise).

    Inside a :func:`spectrum_shape` block a model that takes a creep spectrum
    (:func:`takes_spectrum`) is returned for the block's shape instead of its registered one.
    """
    try:
        model = FIT_MODELS[name]
    except KeyError:
        raise ParameterError(
            f"model = {name!r}: must be one of {', '.join(fit_model_names())}"
        ) from None
    shape = _SHAPE.get()
    if shape is not None and model.with_spectrum is not None:
        return _shaped(model, shape)
    return model


# ---------------------------------------------------------------- a shape for a block of work

#: the creep-spectrum shape of the current :func:`spectrum_shape` block (None: the registry's)
_SHAPE: contextvars.ContextVar[CreepSpectrum | None] = contextvars.ContextVar(
    "tapgrowth_fit_spectrum_shape", default=None
)


@functools.lru_cache(maxsize=16)
def _shaped(model: FitModel, shape: CreepSpectrum) -> FitModel:
    """``model`` rebuilt for ``shape`` (one build per model and shape)."""
    assert model.with_spectrum is not None
    return model.with_spectrum(shape)


def takes_spectrum(name: str) -> bool:
    """Whether the registered model ``name`` takes a creep-spectrum shape (kv-spectrum)."""
    return fit_model(name).with_spectrum is not None


def spectrum_models() -> tuple[str, ...]:
    """The registered models that take a creep-spectrum shape, in registration order."""
    return tuple(n for n, m in FIT_MODELS.items() if m.with_spectrum is not None)


@contextlib.contextmanager
def spectrum_shape(shape: CreepSpectrum | None) -> Iterator[None]:
    """Within the block, every model that takes a creep spectrum (:func:`takes_spectrum`) is
    fitted with the shape ``shape`` (a :class:`tapgrowth.materials.CreepSpectrum`, any unit;
    None: the registered shapes): :func:`fit_model` returns it rebuilt with
    :func:`spectrum_fit_model`, so that every consumer of the registry — fits, posteriors,
    profiles, comparisons — uses that shape.  The setting is local to the thread (and to the
    process: a batch passes the shape to its workers in its options, ``spectrum``).

    >>> from tapgrowth.materials import read_creep_file           # doctest: +SKIP
    >>> with spectrum_shape(read_creep_file("shape.txt")):        # doctest: +SKIP
    ...     fit_curve(curve, "kv-spectrum")
    """
    if shape is not None:
        _check_shape(shape)
    token = _SHAPE.set(shape)
    try:
        yield
    finally:
        _SHAPE.reset(token)


def _check_shape(shape: Any) -> None:
    """ParameterError unless ``shape`` is a solid creep spectrum with an element."""
    from tapgrowth.materials import CreepSpectrum

    if not isinstance(shape, CreepSpectrum):
        raise ParameterError(f"shape = {shape!r}: must be a tapgrowth.materials.CreepSpectrum")
    if shape.fluidity > 0:
        raise ParameterError(
            "spectrum: a fluid (a relaxation spectrum with G_e = 0) has no equilibrium "
            "compliance, the protuberance would flow without bound; give G_e > 0 "
            "(--equilibrium-modulus)"
        )
    if not shape.compliances:
        raise ParameterError("spectrum: no retardation element (a glassy compliance alone)")


def spectrum_record(shape: CreepSpectrum) -> dict[str, Any]:
    """The shape as a fit result records it (normalised, what reproduces the fit with the
    fitted amplitude J0·F_ext and time shift τ_N): ``retardation_times_s`` λ_i [s] as given,
    ``weights`` w_i = J_i/J_e and ``glassy_weight`` w_g = J_g/J_e (w_g + Σ w_i = 1),
    ``mean_retardation_time_s`` Σ J_i λ_i/Σ J_i [s] (the fitted τ_N multiplies every λ_i by
    τ_N over it) and ``digest`` (:func:`spectrum_digest`)."""
    je = shape.equilibrium_compliance
    return {
        "elements": len(shape.times),
        "retardation_times_s": list(shape.times),
        "weights": [j / je for j in shape.compliances],
        "glassy_weight": shape.glassy_compliance / je,
        "mean_retardation_time_s": shape.mean_retardation_time,
        "digest": spectrum_digest(shape),
    }


def spectrum_digest(shape: CreepSpectrum) -> str:
    """A short hash (16 hex digits of SHA-256) of the shape's exact numbers (times,
    compliances, J_g, φ): two fits with the same digest used the same shape."""
    text = repr(
        (tuple(shape.times), tuple(shape.compliances), shape.glassy_compliance, shape.fluidity)
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# ---------------------------------------------------------------- fit problems


@dataclass(frozen=True)
class FitProblem:
    """A model bound to data: what a minimiser or a sampler needs.

    Attributes
    ----------
    model : FitModel
        The model.
    t : ndarray
        Times t − t0 of the points [s].
    z : ndarray
        z = A_f − A of the points [m].
    sigma : float
        Noise of z [m] (the residuals' weight 1/σ).
    context : FitContext
        A_f, v_p, span.
    fixed : dict
        ``{name: SI value}`` held fixed; the others are :attr:`free`.
    """

    model: FitModel
    t: FloatArray
    z: FloatArray
    sigma: float
    context: FitContext
    fixed: dict[str, float] = field(default_factory=dict)

    @property
    def free(self) -> tuple[str, ...]:
        """The varied parameters, in model order (the columns of ``theta``)."""
        return tuple(n for n in self.model.names if n not in self.fixed)

    def bounds(self) -> FloatArray:
        """SI bounds of the free parameters, shape ``(len(free), 2)``."""
        ps = [self.model.parameter(n) for n in self.free]
        return np.array([p.bounds(self.context) for p in ps], dtype=np.float64)

    def values(self, theta: Sequence[float] | FloatArray) -> dict[str, float]:
        """``{name: SI value}`` of every parameter for one free-parameter vector."""
        th = np.asarray(theta, dtype=np.float64)
        return {**dict(zip(self.free, (float(v) for v in th), strict=True)), **self.fixed}

    def residual(self, theta: Sequence[float] | FloatArray) -> FloatArray:
        """(z − z_model)/σ for ``theta`` [SI, the :attr:`free` parameters in order].

        ``theta`` of shape ``(len(free),)`` gives shape ``(len(t),)``; shape ``(..., len(free))``
        gives ``(..., len(t))`` (a batch of parameter sets: walkers of a sampler).  A non-finite
        model value gives a residual of 1e6 (as the fit does), never NaN.
        """
        th = np.asarray(theta, dtype=np.float64)
        if th.shape[-1:] != (len(self.free),):
            raise ParameterError(
                f"theta: shape {th.shape}, expected (..., {len(self.free)}) for {self.free}"
            )
        flat = th.reshape(-1, len(self.free))
        if self.model.vector_function is not None:
            vals: dict[str, Any] = {n: flat[:, k] for k, n in enumerate(self.free)}
            vals.update({n: np.full(flat.shape[0], v) for n, v in self.fixed.items()})
            zm = np.asarray(self.model.vector_function(self.t, vals, self.context))
        else:
            zm = np.stack([self.model.z(self.t, self.values(row), self.context) for row in flat])
        r = (self.z - zm) / self.sigma
        r = np.where(np.isfinite(r), r, 1e6)
        return r.reshape(*th.shape[:-1], self.t.size)

    def chi2(self, theta: Sequence[float] | FloatArray) -> FloatArray:
        """Σ residual² over the points (shape of ``theta`` without its last axis)."""
        return np.asarray(np.sum(self.residual(theta) ** 2, axis=-1), dtype=np.float64)


# ---------------------------------------------------------------- the models of the paper


def _linear_z(which: str) -> ModelFunction:
    def z(t: FloatArray, values: Mapping[str, float], ctx: FitContext) -> FloatArray:
        from tapgrowth.growth.linear import a9_variant_z, a11_z

        fn = a11_z if which == "a11" else a9_variant_z
        with np.errstate(over="ignore", invalid="ignore"):
            return np.asarray(
                fn(
                    t,
                    values["p"],
                    values["beta"],
                    values["alpha"],
                    ctx.free_amplitude,
                    ctx.piezo_velocity,
                ),
                dtype=np.float64,
            )

    z.__doc__ = f"Eq. {'A11' if which == 'a11' else 'A9 (variant)'} of the Appendix [m]."
    return z


def _linear_vector_z(which: str) -> Callable[..., FloatArray]:
    def z(t: FloatArray, values: Mapping[str, FloatArray], ctx: FitContext) -> FloatArray:
        """The Appendix's coefficients (below Eq. A9) and Eq. A11 / A9 for arrays of
        parameter sets, the same floating-point operations as
        :class:`tapgrowth.growth.linear.LinearCoefficients`."""
        af, vp = ctx.free_amplitude, ctx.piezo_velocity
        p = np.asarray(values["p"], dtype=np.float64)[:, None]
        beta = np.asarray(values["beta"], dtype=np.float64)[:, None]
        alpha = np.asarray(values["alpha"], dtype=np.float64)[:, None]
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            P = p / math.sqrt(af)
            c = P / (2.0 * af)
            beta_e = beta * (1.0 - c)
            s_e = np.where(
                beta_e == 0.0, np.inf, P * beta / beta_e * (1.0 + vp / (2.0 * af * beta_e))
            )
            exp_part = s_e * -np.expm1(-beta_e * t)
            if which == "a11":
                out = exp_part - alpha * (1.0 + c * beta / beta_e) * vp * t
            else:
                out = exp_part - (c * beta / beta_e + alpha) * vp * t
        return np.asarray(out, dtype=np.float64)

    return z


def _nonlinear_z(which: str) -> ModelFunction:
    def z(t: FloatArray, values: Mapping[str, float], ctx: FitContext) -> FloatArray:
        from tapgrowth.growth import simulate
        from tapgrowth.params import GrowthParameters

        span = float(max(np.max(t), 0.0))
        try:
            params = GrowthParameters().replace(
                free_amplitude=ctx.free_amplitude,
                piezo_velocity=ctx.piezo_velocity,
                j0_fext=values["j0_fext"],
                relaxation_time=values["relaxation_time"],
                cutoff_distance=values["cutoff_distance"],
                duration=max(span, 2.0 * GrowthParameters().cantilever.period),
            )
        except ParameterError:
            # outside the core's ranges (J0·F_ext > 10 µm): no model there — NaN, which the
            # least-squares residual turns into a rejected step (as the spectrum models do)
            return np.full(np.shape(t), np.nan)
        opts: dict[str, Any] = {"on_collapse": "saturate"}
        if which == "map":
            opts["reading"] = "elapsed"
        r = simulate(params, model=which, **opts)
        h = np.interp(t, r.time, r.height)
        return np.asarray(h - values["alpha"] * ctx.piezo_velocity * t, dtype=np.float64)

    z.__doc__ = (
        "z = h − α v_p t with h of the core's " + which + " model [m]; NaN outside the core's "
        "parameter ranges."
    )
    return z


def observables_start(t: FloatArray, z: FloatArray) -> tuple[float, float, float]:
    """(S_e, β_e, slope) of z = S_e[1 − e^{−β_e t}] − slope·t by a grid over β_e with the
    linear parameters solved exactly (least squares)."""
    span = float(t[-1] - t[0]) if t.size > 1 else 1.0
    best = (math.inf, 0.0, 1.0, 0.0)
    for b in np.geomspace(0.3 / span, 3000.0 / span, 160):
        X = np.column_stack([-np.expm1(-b * t), -t])
        coef, *_ = np.linalg.lstsq(X, z, rcond=None)
        sse = float(np.sum((X @ coef - z) ** 2))
        if sse < best[0] and coef[0] > 0:
            best = (sse, float(coef[0]), float(b), float(coef[1]))
    return best[1], best[2], best[3]


def invert_linear_observables(
    model: str,
    s_e: float,
    beta_e: float,
    slope: float,
    free_amplitude: float,
    piezo_velocity: float,
) -> dict[str, float]:
    """(p, β, α) from the observables of z = S_e[1 − e^{−β_e t}] − slope·t (exact inverse).

    S_e = P/(1 − c) · (1 + v_p/(2A_f β_e)) gives c = K/(2A_f + K) with
    K = S_e/(1 + v_p/(2A_f β_e)); then P = 2A_f c, β = β_e/(1 − c), p = P√A_f, and α from
    the slope: A11: slope = α v_p/(1 − c); A9: slope = (c/(1 − c) + α) v_p.
    """
    af, vp = free_amplitude, piezo_velocity
    k = s_e / (1.0 + vp / (2.0 * af * beta_e))
    c = k / (2.0 * af + k)
    P = 2.0 * af * c
    beta = beta_e / (1.0 - c)
    alpha = slope * (1.0 - c) / vp if model == "a11" else slope / vp - c / (1.0 - c)
    return {"p": P * math.sqrt(af), "beta": beta, "alpha": alpha}


def _linear_guess(which: str) -> GuessFunction:
    def guess(
        t: FloatArray, z: FloatArray, ctx: FitContext, fix: Mapping[str, float]
    ) -> dict[str, float]:
        s_e, beta_e, slope = observables_start(t, z)
        return invert_linear_observables(
            which, s_e, beta_e, slope, ctx.free_amplitude, ctx.piezo_velocity
        )

    return guess


def _nonlinear_guess(
    t: FloatArray, z: FloatArray, ctx: FitContext, fix: Mapping[str, float]
) -> dict[str, float]:
    """From the A9 start: J0·F_ext = πp/√(2d_c) (p of Fig. 11(a)), τN = 1/β, d_c fixed or 3 nm."""
    lin = _linear_guess("a9")(t, z, ctx, fix)
    dc = fix.get("cutoff_distance", 3e-9)
    return {
        "j0_fext": lin["p"] * math.pi / math.sqrt(2.0 * dc),
        "relaxation_time": 1.0 / lin["beta"],
        "cutoff_distance": dc,
        "alpha": lin["alpha"],
    }


ALPHA = FitParameter(
    "alpha",
    "",
    "α: the observed sample velocity over v_p (z = h − α v_p t)",
    scale=lambda ctx: 1.0,
    scale_doc="1",
    lower=-10.0,
    upper=10.0,
    bounds_doc="−10 … 10",
)

_LINEAR_PARAMETERS = (
    FitParameter(
        "p",
        "m^1.5",
        "p = (J0 F_ext/π)√(2d_c), the first parameter of Fig. 11(a)",
        scale=lambda ctx: ctx.free_amplitude**1.5,
        scale_doc="A_f^1.5",
        lower=1e-9,
        upper=2.0 * 0.999,  # c = P/(2A_f) < 1, i.e. β_e > 0
        bounds_doc="1e-9 A_f^1.5 … 1.998 A_f^1.5 (c = P/2A_f < 1: β_e > 0)",
        start_clip=(1e-6, 1.9),
    ),
    FitParameter(
        "beta",
        "1/s",
        "β = 1/τN",
        scale=lambda ctx: 1.0 / ctx.span,
        scale_doc="1/span",
        lower=1e-9,
        bounds_doc="> 1e-9/span",
    ),
    ALPHA,
)

_NONLINEAR_PARAMETERS = (
    FitParameter(
        "j0_fext",
        "m",
        "J0·F_ext: compliance times the static force",
        scale=lambda ctx: ctx.free_amplitude,
        scale_doc="A_f",
        lower=1e-9,
        bounds_doc="> 1e-9 A_f",
    ),
    FitParameter(
        "relaxation_time",
        "s",
        "τN: the Kelvin-Voigt relaxation time",
        scale=lambda ctx: ctx.span,
        scale_doc="span",
        lower=1e-9,
        bounds_doc="> 1e-9 span",
    ),
    FitParameter(
        "cutoff_distance",
        "m",
        "d_c: range of the rectangular force law (Eq. 7)",
        scale=lambda ctx: 1e-9,
        scale_doc="1 nm",
        lower=1e-9,
        upper=lambda ctx: 0.999 * 2.0 * ctx.free_amplitude / 1e-9,  # arccos defined at A = A_f
        bounds_doc="1e-18 m … 1.998 A_f (the arccos of Eq. 12 defined at A = A_f)",
    ),
    ALPHA,
)

register_fit_model(
    FitModel(
        "a11",
        "Eq. A11 as printed: z = S_e[1 − e^{−β_e t}] − α(1 + cβ/β_e) v_p t",
        "Eq. A11",
        _LINEAR_PARAMETERS,
        _linear_z("a11"),
        _linear_guess("a11"),
        vector_function=_linear_vector_z("a11"),
    )
)
register_fit_model(
    FitModel(
        "a9",
        "Eq. A9 with z = h − α v_p t: z = S_e[1 − e^{−β_e t}] − (cβ/β_e + α) v_p t",
        "Eq. A9",
        _LINEAR_PARAMETERS,
        _linear_z("a9"),
        _linear_guess("a9"),
        vector_function=_linear_vector_z("a9"),
    )
)
register_fit_model(
    FitModel(
        "kv",
        "the continuous Kelvin-Voigt model (exact residence time), z = h − α v_p t",
        "tapgrowth.growth.continuous",
        _NONLINEAR_PARAMETERS,
        _nonlinear_z("kv"),
        _nonlinear_guess,
        growth_model="kv",
    )
)
register_fit_model(
    FitModel(
        "map",
        "the cycle map of Eqs. 12-14 (elapsed reading), z = h − α v_p t",
        "Eqs. 12-14",
        _NONLINEAR_PARAMETERS,
        _nonlinear_z("map"),
        _nonlinear_guess,
        growth_model="map",
    )
)


# ---------------------------------------------------------------- a creep spectrum of fixed shape


def _spectrum_z(
    shape: CreepSpectrum,
    j0_fext: float,
    relaxation_time: float,
    cutoff_distance: float,
    alpha: float,
    t: FloatArray,
    ctx: FitContext,
    model: str,
) -> FloatArray:
    """z = h − α v_p t [m] at times ``t`` [s] with h of growth model ``model`` ("kv" or
    "map", elapsed reading) for a :class:`tapgrowth.params.SpectrumPolymer` of creep shape
    ``shape`` scaled to equilibrium amplitude ``j0_fext`` (J_e·F_ext [m]) and mean retardation
    time ``relaxation_time`` [s]; NaN where the values lie outside the parameters' ranges."""
    from tapgrowth.growth import simulate
    from tapgrowth.params import GrowthParameters

    span = float(max(np.max(t), 0.0))
    try:
        params = GrowthParameters.from_flat_spectrum(
            shape,
            material=False,
            free_amplitude=ctx.free_amplitude,
            piezo_velocity=ctx.piezo_velocity,
            j0_fext=j0_fext,
            relaxation_time=relaxation_time,
            cutoff_distance=cutoff_distance,
            duration=max(span, 2.0 * GrowthParameters().cantilever.period),
        )
    except ParameterError:  # outside the parameters' ranges: no model value
        return np.full(np.shape(t), np.nan)
    opts: dict[str, Any] = {"on_collapse": "saturate"}
    if model == "map":
        opts["reading"] = "elapsed"
    r = simulate(params, model=model, **opts)
    h = np.interp(t, r.time, r.height)
    return np.asarray(h - alpha * ctx.piezo_velocity * t, dtype=np.float64)


def spectrum_fit_model(
    shape: Any,
    name: str = "kv-spectrum",
    title: str | None = None,
    model: str = "kv",
) -> FitModel:
    """A fit model of growth model ``model`` ("kv" or "map") for a polymer whose creep
    function has the fixed shape of ``shape`` (a :class:`tapgrowth.materials.CreepSpectrum`,
    e.g. ``read_prony_file(path, G_e).to_creep()``; any unit): only an amplitude (J0·F_ext,
    the equilibrium compliance times F_ext) and a time shift (τ_N, the mean retardation time:
    log10 a = log10(τ_N/τ_shape)) are free besides d_c and α, so that the fit stays
    identifiable (:class:`tapgrowth.params.SpectrumPolymer`).  Register it with
    :func:`register_fit_model`."""
    _check_shape(shape)
    if model not in ("kv", "map"):
        raise ParameterError(f"model = {model!r}: must be one of kv, map")

    def z(t: FloatArray, values: Mapping[str, float], ctx: FitContext) -> FloatArray:
        return _spectrum_z(
            shape,
            values["j0_fext"],
            values["relaxation_time"],
            values["cutoff_distance"],
            values["alpha"],
            t,
            ctx,
            model,
        )

    z.__doc__ = f"z = h − α v_p t with h of the {model} model for a fixed creep shape [m]."
    amplitude, shift, *rest = _NONLINEAR_PARAMETERS
    parameters = (
        dataclasses.replace(
            amplitude,
            description="J0·F_ext: the equilibrium compliance times F_ext (amplitude)",
            upper=lambda ctx: 0.999 * 10e-6 / ctx.free_amplitude,  # Polymer.j0_fext's range
            bounds_doc="1e-9 A_f … 9.99 µm",
        ),
        dataclasses.replace(
            shift,
            description="τN: the mean retardation time Σ J_i λ_i/Σ J_i (the shape's time shift)",
        ),
        *rest,
    )
    n = len(shape.times)
    return FitModel(
        name,
        title
        or f"the {model} model for a creep spectrum of fixed shape ({n} elements), z = h − α v_p t",
        "tapgrowth.growth.continuous" if model == "kv" else "Eqs. 12-14",
        parameters,
        z,
        _nonlinear_guess,
        spectrum=shape,
        with_spectrum=functools.partial(spectrum_fit_model, name=name, model=model),
        growth_model=model,
    )


def _default_spectrum_shape() -> Any:
    from tapgrowth.materials import CreepSpectrum

    return CreepSpectrum((1.0, 1.0), (1.0, 10.0))


register_fit_model(
    spectrum_fit_model(
        _default_spectrum_shape(),
        "kv-spectrum",
        "the kv model for a creep spectrum of fixed shape (registered: two equal elements a "
        "decade apart, a second slow relaxation; tapgrowth fit --prony / --creep-spectrum "
        "or spectrum_shape give it another, spectrum_fit_model builds one from any "
        "spectrum), z = h − α v_p t",
    )
)


# ---------------------------------------------------------------- a creep spectrum by element

#: the scale of a ratio of successive retardation times r_i = λ_i/λ_{i−1} (a decade)
RATIO_SCALE = 10.0


def element_fit_model(n: int, model: str = "kv", name: str | None = None) -> FitModel:
    """A fit model of growth model ``model`` ("kv", or "map" in its elapsed reading) for a
    polymer of ``n`` Kelvin-Voigt elements in series, J(t)·F_ext = Σ_i J_i F_ext
    [1 − e^{−t/λ_i}] (the generalized Kelvin-Voigt creep function, Tschoegl Eq. 3.4-15, no
    glassy part; Eq. 9 for n = 1), with every element's amplitude and time free: the
    parameters are ``j0_fext_1 … j0_fext_n`` (J_i·F_ext [m], each bounded and scaled as kv's
    ``j0_fext``), ``relaxation_time_1`` (λ_1 [s], the fastest element, as kv's
    ``relaxation_time``), ``relaxation_time_ratio_2 … relaxation_time_ratio_n``
    (r_i = λ_i/λ_{i−1} ≥ 1 [1]), and kv's ``cutoff_distance`` and ``alpha``.

    Ordering: the model is symmetric under a swap of two elements, so with the times
    themselves free the likelihood would have n! equal modes (label switching), a profile
    of one element's time would find the other's optimum, and a sampler's intervals would
    mix the elements.  The ratios r_i ≥ 1 keep the elements ordered by retardation time
    inside plain box bounds (what the least-squares fit, the priors of the sampler and the
    profile scans take): λ_i = λ_1 r_2 ⋯ r_i, element 1 the fastest.  At r_i = 1 the two
    elements merge into one of amplitude J_{i−1} + J_i (the limit of the creep function).
    Identifiability: two elements are told apart only when both contribute and their times
    differ enough (about a decade) within the fitted span; otherwise the second element's
    amplitude or ratio is not determined (a profile of it is flat down to its bound), and
    a creep shape known from rheometry is better fitted with :func:`spectrum_fit_model`.

    The growth model is the same as :func:`spectrum_fit_model`'s for the shape
    (J_i F_ext, λ_i): a :class:`tapgrowth.params.SpectrumPolymer` of amplitude Σ J_i F_ext
    and mean time Σ J_i λ_i/Σ J_i, which it reproduces.  Starting values: kv's (from the A9
    start), its amplitude split equally over elements a decade apart centred (in log time)
    on its τN.  Register it with :func:`register_fit_model` (``kv2``: n = 2 is registered).
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError(f"n = {n!r}: the number of elements must be an integer ≥ 1")
    if model not in ("kv", "map"):
        raise ParameterError(f"model = {model!r}: must be one of kv, map")
    amplitudes = tuple(f"j0_fext_{i}" for i in range(1, n + 1))
    ratios = tuple(f"relaxation_time_ratio_{i}" for i in range(2, n + 1))

    def shape_of(values: Mapping[str, float]) -> CreepSpectrum | None:
        js = [float(values[a]) for a in amplitudes]
        lam = [float(values["relaxation_time_1"])]
        for r in ratios:
            lam.append(lam[-1] * float(values[r]))
        return _element_shape(js, lam)

    def z(t: FloatArray, values: Mapping[str, float], ctx: FitContext) -> FloatArray:
        shape = shape_of(values)
        if shape is None:
            return np.full(np.shape(t), np.nan)
        return _spectrum_z(
            shape,
            math.fsum(shape.compliances),
            shape.mean_retardation_time,
            values["cutoff_distance"],
            values["alpha"],
            t,
            ctx,
            model,
        )

    def creep_sets(theta: FloatArray) -> tuple[FloatArray, Any]:
        """(core, elements) of parameter sets θ for the compiled likelihood: each set's
        shape as ``z`` builds it, its elements as the growth model's SpectrumPolymer
        computes them (amplitude Σ J_i F_ext, mean time Σ J_i λ_i/Σ J_i)."""
        from tapgrowth.params import SpectrumPolymer

        th = np.atleast_2d(np.asarray(theta, dtype=np.float64))
        k = th.shape[0]
        core = np.full((k, 4), np.nan)
        w, lam, wg = np.zeros((k, n)), np.ones((k, n)), np.zeros(k)
        counts = np.zeros(k, dtype=np.int64)
        names = [p.name for p in parameters]
        for row in range(k):
            values = dict(zip(names, (float(v) for v in th[row]), strict=True))
            shape = shape_of(values)
            if shape is None:
                continue
            total, mean = math.fsum(shape.compliances), shape.mean_retardation_time
            try:
                pol = SpectrumPolymer(spectrum=shape, j0_fext=total, relaxation_time=mean)
            except ParameterError:  # outside the polymer's ranges: no model value
                continue
            ws, ls, g = pol.creep_elements()
            m = len(ws)
            w[row, :m], lam[row, :m], wg[row], counts[row] = ws, ls, g, m
            core[row] = (total, mean, values["cutoff_distance"], values["alpha"])
        return core, (w, lam, wg, counts)

    z.__doc__ = f"z = h − α v_p t with h of the {model} model for {n} free creep elements [m]."

    def guess(
        t: FloatArray, zz: FloatArray, ctx: FitContext, fix: Mapping[str, float]
    ) -> dict[str, float]:
        base = _nonlinear_guess(t, zz, ctx, fix)
        out = {a: base["j0_fext"] / n for a in amplitudes}
        out["relaxation_time_1"] = base["relaxation_time"] * 10.0 ** (-(n - 1) / 2.0)
        out.update({r: RATIO_SCALE for r in ratios})
        out["cutoff_distance"] = base["cutoff_distance"]
        out["alpha"] = base["alpha"]
        return out

    amplitude, shift, *rest = _NONLINEAR_PARAMETERS
    parameters: list[FitParameter] = []
    for i in range(1, n + 1):
        parameters.append(
            dataclasses.replace(
                amplitude,
                name=f"j0_fext_{i}",
                description=f"J_{i}·F_ext: element {i}'s compliance times F_ext "
                + ("(element 1: the fastest)" if i == 1 else f"(λ_{i} = r_{i} λ_{i - 1})"),
                upper=lambda ctx: 0.999 * 10e-6 / n / ctx.free_amplitude,
                bounds_doc=f"1e-9 A_f … 9.99 µm/{n} (the sum in Polymer.j0_fext's range)",
            )
        )
        if i == 1:
            parameters.append(
                dataclasses.replace(
                    shift,
                    name="relaxation_time_1",
                    description="λ_1: the retardation time of element 1, the fastest",
                )
            )
        else:
            parameters.append(
                FitParameter(
                    f"relaxation_time_ratio_{i}",
                    "",
                    f"r_{i} = λ_{i}/λ_{i - 1} ≥ 1: element {i}'s retardation time over element "
                    f"{i - 1}'s (keeps the elements ordered)",
                    scale=lambda ctx: RATIO_SCALE,
                    scale_doc="10",
                    lower=1.0 / RATIO_SCALE,
                    upper=1e6 / RATIO_SCALE,
                    bounds_doc="1 … 1e6",
                    start_clip=(1.01 / RATIO_SCALE, 1e5 / RATIO_SCALE),
                )
            )
    parameters.extend(rest)
    return FitModel(
        name or f"{model}{n}",
        f"the {model} model for a creep spectrum of {n} Kelvin-Voigt element(s), each "
        "element's amplitude and retardation time free (ordered: λ_i = r_i λ_{i−1}, r_i ≥ 1), "
        "z = h − α v_p t",
        "tapgrowth.growth.continuous" if model == "kv" else "Eqs. 12-14",
        tuple(parameters),
        z,
        guess,
        growth_model=model,
        creep_sets=creep_sets,
    )


def _element_shape(compliances: Sequence[float], times: Sequence[float]) -> CreepSpectrum | None:
    """The creep spectrum of elements (J_i, λ_i) ordered by λ_i, equal times merged into one
    element (J_i + J_{i+1}); None when a value is not finite and positive."""
    from tapgrowth.materials import CreepSpectrum

    js: list[float] = []
    lam: list[float] = []
    for j, x in zip(compliances, times, strict=True):
        if not (math.isfinite(j) and math.isfinite(x) and j > 0 and x > 0):
            return None
        if lam and x <= lam[-1]:
            js[-1] += j
        else:
            js.append(j)
            lam.append(x)
    return CreepSpectrum(tuple(js), tuple(lam))


register_fit_model(element_fit_model(2, "kv", "kv2"))


# ---------------------------------------------------------------- docs


def fit_models_markdown() -> str:
    """The table of fit models and their parameters in ``docs/data.md`` (generated)."""
    lines = [
        "| model | source | parameter | unit | bounds | scale | meaning |",
        "|---|---|---|---|---|---|---|",
    ]
    for m in FIT_MODELS.values():
        for k, p in enumerate(m.parameters):
            head = f"`{m.name}` | {m.source}" if k == 0 else " | "
            unit = p.unit or "1"
            lines.append(
                f"| {head} | `{p.name}` | {unit} | {p.bounds_doc} | {p.scale_doc} | "
                f"{p.description} |"
            )
    lines.append("")
    for m in FIT_MODELS.values():
        lines.append(f"* `{m.name}`: {m.title}. Needs: {'; '.join(m.requires)}.")
    return "\n".join(lines) + "\n"
