"""Parameters: frozen dataclasses in SI units, the unit of each field in its metadata.

Every field carries ``metadata={"unit", "symbol", "doc", "range"}``; ``range`` is a pair
``(low, high)`` of bounds (``None`` for unbounded; ``low`` open unless ``low_inclusive``,
``high`` closed) checked in ``__post_init__``; the doc gives the reason of each bound, chosen
generous enough for every real instrument.  An invalid value raises
:class:`~tapgrowth.errors.ParameterError` (a ValueError) naming the parameter, its value and
the allowed range.

Defaults are the paper's: cantilever of Sec. II.B (ν_r = 293.23 kHz, Q = 450, ν = 292.57 kHz),
the force of Sec. III.B (H = 5e-20 J, R = 10 nm, contact distance 0.165 nm), and the
Fig. 7 set (J0·F_ext = 15 nm, τN = 143 µs, d_c = 3 nm) with A_f = 10 nm and v_p = 400 nm/s.
The paper does not state the spring constant; 40 N/m (a common tapping-mode lever at
300 kHz) is the default and no growth model uses it.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from typing import Any

from tapgrowth.errors import ParameterError
from tapgrowth.materials import WLF, CreepSpectrum

__all__ = [
    "Calibration",
    "Cantilever",
    "Experiment",
    "GrowthParameters",
    "Polymer",
    "SpectrumPolymer",
    "Tip",
    "check_field",
    "describe",
    "field_unit",
    "flat_fields",
    "param_field",
    "range_text",
    "split_flat",
    "validate_fields",
]


def param_field(
    default: Any,
    unit: str,
    symbol: str,
    doc: str,
    low: float | None = None,
    high: float | None = None,
    *,
    low_inclusive: bool = False,
    choices: tuple[str, ...] | None = None,
    integer: bool = False,
) -> Any:
    """A dataclass field with its unit, symbol, doc and allowed range (or choices) in metadata.

    ``(low, high)`` are bounds (``None``: unbounded), ``low`` inclusive when ``low_inclusive``,
    ``high`` always inclusive; ``choices`` restricts a string field; ``integer`` requires an
    integral value.  The doc states the reason for each bound.
    """
    return field(
        default=default,
        metadata={
            "unit": unit,
            "symbol": symbol,
            "doc": doc,
            "range": (low, high),
            "low_inclusive": low_inclusive,
            "choices": choices,
            "integer": integer,
        },
    )


_f = param_field


def range_text(f: dataclasses.Field[Any]) -> str:
    """The allowed range of field ``f`` as text: ``(0, 1e-05] m`` (or its choices)."""
    md = f.metadata
    if md.get("choices"):
        return "one of " + ", ".join(md["choices"])
    low, high = md.get("range", (None, None))
    lo = "-inf" if low is None else f"{low:g}"
    hi = "+inf" if high is None else f"{high:g}"
    bra = "[" if md.get("low_inclusive") else "("
    ket = "]" if high is not None else ")"
    unit = md.get("unit", "")
    return f"{bra}{lo}, {hi}{ket}" + (f" {unit}" if unit else "")


def check_field(f: dataclasses.Field[Any], value: Any, owner: str = "") -> Any:
    """``value`` checked against the metadata of field ``f``, returned as stored (float, int
    for ``integer`` fields, the string for a choice).  Raises :class:`ParameterError` naming
    the field, the value and the allowed range or choices."""
    md = f.metadata
    if md.get("choices"):
        if value not in md["choices"]:
            raise ParameterError(f"{f.name} = {value!r}: must be one of {list(md['choices'])}")
        return value
    if value is None or "range" not in md:
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        where = f"{owner}." if owner else ""
        raise ParameterError(f"{where}{f.name} = {value!r}: must be a number")
    if md.get("integer"):
        if not math.isfinite(value) or float(value) != int(value):
            raise ParameterError(f"{f.name} = {value!r}: must be an integer")
    low, high = md.get("range", (None, None))
    ok = math.isfinite(value)
    if ok and low is not None:
        ok = value >= low if md.get("low_inclusive") else value > low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        unit = md.get("unit", "")
        shown = f"{value!r} {unit}" if unit else f"{value!r}"
        raise ParameterError(f"{f.name} = {shown} is out of range: allowed {range_text(f)}")
    return int(value) if md.get("integer") else float(value)


def validate_fields(obj: Any) -> None:
    """Check every field of a frozen parameter dataclass against its metadata.

    Raises :class:`~tapgrowth.errors.ParameterError` (a ValueError) naming the field, its value
    and the allowed range (or choices); stores numbers as float (int for ``integer`` fields).
    """
    owner = type(obj).__name__
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        checked = check_field(f, value, owner)
        if checked is not value:
            object.__setattr__(obj, f.name, checked)


@functools.lru_cache(maxsize=64)
def flat_fields(*classes: type) -> dict[str, tuple[type, dataclasses.Field[Any]]]:
    """``{field name: (class, field)}`` of the parameter fields of ``classes`` (nested
    dataclass fields are not parameters); a name in two classes is an error of the package.
    Cached: do not modify the returned dict."""
    out: dict[str, tuple[type, dataclasses.Field[Any]]] = {}
    for cls in classes:
        for f in dataclasses.fields(cls):
            if "unit" not in f.metadata or f.metadata.get("flat") is False:
                continue
            if f.name in out:  # pragma: no cover - a design error, caught by the tests
                raise TypeError(f"parameter {f.name!r} is in {out[f.name][0].__name__} and {cls}")
            out[f.name] = (cls, f)
    return out


def split_flat(
    classes: tuple[type, ...], values: dict[str, Any], what: str
) -> dict[type, dict[str, Any]]:
    """Sort flat ``{name: value}`` into ``{class: {name: value}}``; an unknown name raises
    :class:`ParameterError` listing the known ones."""
    table = flat_fields(*classes)
    parts: dict[type, dict[str, Any]] = {cls: {} for cls in classes}
    for key, value in values.items():
        if key not in table:
            raise ParameterError(f"unknown parameter {key!r} of {what}; known: {sorted(table)}")
        parts[table[key][0]][key] = value
    return parts


_validate = validate_fields


def field_unit(cls: type, name: str) -> str:
    """The SI unit of field ``name`` of dataclass ``cls`` (from its metadata)."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            return str(f.metadata.get("unit", ""))
    raise ParameterError(f"{cls.__name__} has no parameter {name!r}")


def describe(obj: Any) -> dict[str, dict[str, Any]]:
    """``{field: {"value", "unit", "symbol", "doc"}}`` for a parameter dataclass (nested)."""
    out: dict[str, dict[str, Any]] = {}
    for f in dataclasses.fields(obj):
        if f.metadata.get("flat") is False:  # a structured field, not a flat parameter
            continue
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            for k, d in describe(v).items():
                out[k] = d
        else:
            out[f.name] = {
                "value": v,
                "unit": f.metadata.get("unit", ""),
                "symbol": f.metadata.get("symbol", ""),
                "doc": f.metadata.get("doc", ""),
            }
    return out


@dataclass(frozen=True)
class Cantilever:
    """The vibrating microlever (Sec. II.A-B, Eq. 1)."""

    resonance_frequency: float = _f(
        293.23e3,
        "Hz",
        "ν_r",
        "resonance frequency; from 1 Hz (macroscopic model oscillators, used in checks) to "
        "1 GHz (above the fastest nanomechanical AFM probes, tens of MHz)",
        1.0,
        1e9,
        low_inclusive=True,
    )
    quality_factor: float = _f(
        450.0,
        "",
        "Q",
        "quality factor; above 0.5 (an underdamped lever oscillates) and at most 1e7 (levers "
        "in ultra-high vacuum at low temperature reach 1e6)",
        0.5,
        1e7,
    )
    drive_frequency: float = _f(
        292.57e3,
        "Hz",
        "ν",
        "drive frequency (T = 1/ν); the same bounds as the resonance frequency",
        1.0,
        1e9,
        low_inclusive=True,
    )
    spring_constant: float = _f(
        40.0,
        "N/m",
        "k_c",
        "spring constant (not stated by the paper); from 1e-3 N/m (the softest contact levers, "
        "0.01 N/m) to 1e5 N/m (above qPlus sensors, 1800 N/m)",
        1e-3,
        1e5,
        low_inclusive=True,
    )

    def __post_init__(self) -> None:
        _validate(self)

    @property
    def period(self) -> float:
        """Drive period T = 1/ν [s] (3.418 µs for ν = 292.57 kHz; the paper's 'T = 3.4 µs')."""
        return 1.0 / self.drive_frequency

    @property
    def angular_resonance(self) -> float:
        """ω_r = 2π ν_r [rad/s]."""
        return 2.0 * math.pi * self.resonance_frequency

    @property
    def angular_drive(self) -> float:
        """ω = 2π ν [rad/s]."""
        return 2.0 * math.pi * self.drive_frequency

    @property
    def damping_rate(self) -> float:
        """β = ω_r/(2Q) [1/s], the damping factor of Eq. 1 (see paper notes: not ν_r/2Q)."""
        return self.angular_resonance / (2.0 * self.quality_factor)

    @property
    def ring_down_time(self) -> float:
        """Amplitude relaxation time τ = 1/β = 2Q/ω_r [s] (4.88e-4 s for the paper's lever)."""
        return 1.0 / self.damping_rate

    @property
    def mass(self) -> float:
        """Effective mass m = k/ω_r² [kg]."""
        return self.spring_constant / self.angular_resonance**2


@dataclass(frozen=True)
class Tip:
    """The tip and its van der Waals force on the sample (Sec. III.B, Eqs. 4-6)."""

    hamaker_constant: float = _f(
        5e-20,
        "J",
        "H",
        "Hamaker constant; positive (an attraction) and at most 1e-17 J (metals reach "
        "4e-19 J: two decades of margin)",
        0.0,
        1e-17,
    )
    tip_radius: float = _f(
        10e-9,
        "m",
        "R",
        "tip radius of curvature; positive and at most 1 mm (colloidal probes are tens of µm)",
        0.0,
        1e-3,
    )
    contact_distance: float = _f(
        0.165e-9,
        "m",
        "a_0",
        "contact distance of Eq. 5; positive and at most 10 nm (interatomic distances are "
        "0.1-0.4 nm)",
        0.0,
        10e-9,
    )
    cutoff_distance: float = _f(
        3e-9,
        "m",
        "d_c",
        "distance beyond which the force is neglected; positive and at most 1 µm (van der "
        "Waals forces are negligible beyond some 10 nm)",
        0.0,
        1e-6,
    )

    def __post_init__(self) -> None:
        _validate(self)

    @property
    def force_at_contact(self) -> float:
        """F_ext = HR/(6 a_0²) [N], Eq. 4 at the contact distance (3.06 nN by default):
        :func:`tapgrowth.physics.forces.vdw_force_scalar` at d = a_0, the compiled scalar the
        growth and time-domain kernels use (imported here because :mod:`tapgrowth.physics`
        imports this module)."""
        from tapgrowth.physics.forces import vdw_force_scalar

        return float(
            vdw_force_scalar(
                float(self.contact_distance), float(self.hamaker_constant), float(self.tip_radius)
            )
        )

    def compliance_from_product(self, j0_fext: float) -> float:
        """J0 = J0·F_ext / F_ext(a_0) [m/N]: the paper's product (Sec. III.C) mapped to a
        compliance with the force at contact of Eq. 4 (15 nm gives 4.9 m/N by default).  The
        one place this mapping is written; the growth models and the time-domain simulator
        use it."""
        return j0_fext / self.force_at_contact


@dataclass(frozen=True)
class Polymer:
    """The local viscoelastic response (Sec. III.C, Eqs. 8-9).

    The growth models need only the product J0·F_ext (the paper varies it, not its
    factors).  ``compliance`` J0 may be given too; it is needed only when the static force is
    the exact cycle average of Eq. 5, and defaults there to J0·F_ext / F_ext(a_0).
    """

    j0_fext: float = _f(
        15e-9,
        "m",
        "J_0 F_ext",
        "creep amplitude times the tip force; from 0 (no creep) to 10 µm (a protuberance "
        "larger than any tip amplitude)",
        0.0,
        10e-6,
        low_inclusive=True,
    )
    relaxation_time: float = _f(
        143e-6,
        "s",
        "τ_N",
        "relaxation time of the creep function; positive and at most 1e6 s (some ten days, "
        "longer than any experiment)",
        0.0,
        1e6,
    )
    compliance: float | None = _f(
        None,
        "m/N",
        "J_0",
        "creep compliance (optional); positive and at most 1e6 m/N (a stiffness of 1 µN/m, "
        "far softer than any polymer under a tip)",
        0.0,
        1e6,
    )
    log10_time_shift: float = _f(
        0.0,
        "",
        "log10 a",
        "decades by which every retardation time (τ_N, or each λ_i of a spectrum) is "
        "multiplied: the time shift of a fixed creep shape; from −20 to 20 (a factor 1e20 "
        "spans the whole glass transition of a polymer, some 15 decades)",
        -20.0,
        20.0,
        low_inclusive=True,
    )
    temperature: float | None = _f(
        None,
        "K",
        "T",
        "sample temperature: the times are shifted by the WLF factor a_T of a "
        "SpectrumPolymer's ``wlf`` (None: the reference temperature); positive and at most "
        "1000 K (polymers decompose below 700 K)",
        0.0,
        1000.0,
    )

    def __post_init__(self) -> None:
        _validate(self)

    def time_factor(self) -> float:
        """The factor a = 10^log10_time_shift · a_T [1] multiplying every retardation time; a
        temperature needs a WLF (:class:`SpectrumPolymer`), else ParameterError."""
        if self.temperature is not None:
            raise ParameterError(
                f"temperature = {self.temperature!r} K: the Kelvin-Voigt polymer has no WLF "
                "shift; give a SpectrumPolymer with wlf (CLI: --wlf C1,C2,T_REF)"
            )
        return float(10.0**self.log10_time_shift)

    def creep_elements(self) -> tuple[tuple[float, ...], tuple[float, ...], float]:
        """``(weights w_i, retardation times λ_i [s], glassy weight w_g)`` with
        w_g + Σ w_i = 1: J(t)·F_ext = j0_fext [w_g + Σ w_i (1 − e^{−t/λ_i})].  Kelvin-Voigt
        (Eq. 9): ((1,), (a τ_N,), 0), a = :meth:`time_factor`; see :class:`SpectrumPolymer`."""
        return (1.0,), (self.relaxation_time * self.time_factor(),), 0.0

    @classmethod
    def from_compliance(
        cls, compliance: float, external_force: float, relaxation_time: float
    ) -> Polymer:
        """Build from J0 [m/N] and F_ext [N] given separately."""
        return cls(
            j0_fext=compliance * external_force,
            relaxation_time=relaxation_time,
            compliance=compliance,
        )

    def compliance_for(self, tip: Tip) -> float:
        """J0 [m/N]: the given one, else J0·F_ext / F_ext(a_0)."""
        if self.compliance is not None:
            return self.compliance
        return tip.compliance_from_product(self.j0_fext)


@dataclass(frozen=True)
class SpectrumPolymer(Polymer):
    """A :class:`Polymer` whose creep function has the shape of a creep spectrum
    (:class:`tapgrowth.materials.CreepSpectrum`) instead of Eq. 9's single element.

    ``spectrum`` is a shape (any unit): the growth models scale it so that its equilibrium
    compliance times F_ext is ``j0_fext`` and its mean retardation time Σ J_i λ_i / Σ J_i is
    ``relaxation_time`` — the shape fixed, an amplitude and a shift free.  It is not a flat
    parameter (no CLI flag, not in ``GrowthParameters.flat()``).
    """

    spectrum: CreepSpectrum | None = field(
        default=None,
        metadata={"flat": False, "doc": "shape of the creep spectrum (None: Eq. 9)"},
    )
    """The shape of the creep spectrum (a :class:`tapgrowth.materials.CreepSpectrum`, any
    unit; None: the Kelvin-Voigt solid of Eq. 9).  The growth models scale it so that its
    equilibrium compliance times F_ext is ``j0_fext`` and its mean retardation time
    Σ J_i λ_i / Σ J_i is ``relaxation_time``: the shape fixed, an amplitude and a shift free."""

    wlf: WLF | None = field(
        default=None,
        metadata={"flat": False, "doc": "WLF shift of the spectrum's times (None: none)"},
    )
    """The WLF shift (:class:`tapgrowth.materials.WLF`: C_1, C_2, T_ref) of the spectrum's
    times: at ``temperature`` T every retardation time is multiplied by a_T (time-temperature
    superposition, Williams, Landel, Ferry 1955).  None: no temperature dependence."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.wlf is not None and not isinstance(self.wlf, WLF):
            raise ParameterError(f"wlf = {self.wlf!r}: must be a tapgrowth.materials.WLF or None")
        sp = self.spectrum
        if sp is not None:
            if not isinstance(sp, CreepSpectrum):
                raise ParameterError(f"spectrum = {sp!r}: must be a CreepSpectrum or None")
            if sp.fluidity > 0 or not sp.compliances:
                raise ParameterError(
                    "spectrum: a growth polymer needs a solid with at least one retardation "
                    f"element (fluidity 0), got {sp!r}"
                )

    def creep_elements(self) -> tuple[tuple[float, ...], tuple[float, ...], float]:
        """``(weights w_i, retardation times λ_i [s], glassy weight w_g)`` with
        w_g + Σ w_i = 1: J(t)·F_ext = j0_fext [w_g + Σ w_i (1 − e^{−t/λ_i})].  Kelvin-Voigt:
        ((1,), (τ_N,), 0)."""
        sp = self.spectrum
        if sp is None:
            return super().creep_elements()
        je = sp.equilibrium_compliance
        a = self.time_factor()
        if len(sp.compliances) == 1:  # the mean retardation time is the element's own
            return (
                (sp.compliances[0] / je,),
                (self.relaxation_time * a,),
                sp.glassy_compliance / je,
            )
        shift = self.relaxation_time / sp.mean_retardation_time * a
        return (
            tuple(j / je for j in sp.compliances),
            tuple(t * shift for t in sp.times),
            sp.glassy_compliance / je,
        )

    def time_factor(self) -> float:
        """a = 10^log10_time_shift · a_T(temperature) [1] (a_T of :attr:`wlf`; 1 without a
        temperature).  A temperature without a WLF raises ParameterError."""
        base = float(10.0**self.log10_time_shift)
        if self.temperature is None:
            return base
        if self.wlf is None:
            raise ParameterError(
                f"temperature = {self.temperature!r} K needs the spectrum's WLF shift "
                "(SpectrumPolymer.wlf; CLI: --wlf C1,C2,T_REF)"
            )
        return base * self.wlf.shift_factor(self.temperature)

    @classmethod
    def from_spectrum(
        cls, spectrum: CreepSpectrum, external_force: float, diameter: float
    ) -> SpectrumPolymer:
        """A polymer of material creep spectrum ``spectrum`` [1/Pa] under a tip of force
        F_ext [N] and contact diameter Φ [m]: local compliance J/Φ (Eq. 8), j0_fext =
        J_e F_ext/Φ, relaxation_time the mean retardation time."""
        total = math.fsum(spectrum.compliances)
        mean = (
            math.fsum(j * t for j, t in zip(spectrum.compliances, spectrum.times, strict=True))
            / total
            if total > 0
            else 0.0
        )
        return cls(
            j0_fext=spectrum.equilibrium_compliance * external_force / diameter,
            relaxation_time=mean,
            compliance=spectrum.equilibrium_compliance / diameter,
            spectrum=spectrum,
        )


@dataclass(frozen=True)
class Experiment:
    """The retraction (Sec. II.A): free amplitude, piezo velocity, how long."""

    free_amplitude: float = _f(
        10e-9,
        "m",
        "A_f",
        "free oscillation amplitude; positive and at most 10 µm (tapping-mode amplitudes "
        "are at most a few µm)",
        0.0,
        10e-6,
    )
    piezo_velocity: float = _f(
        400e-9,
        "m/s",
        "v_p",
        "retraction velocity of the sample; from 0 (no retraction) to 1 mm/s (above the "
        "fastest z piezos of high-speed AFMs)",
        0.0,
        1e-3,
        low_inclusive=True,
    )
    duration: float | None = _f(
        None,
        "s",
        "t_max",
        "simulated time; None: until recovery, at most the scan; positive and at most 1e6 s "
        "(some ten days)",
        0.0,
        1e6,
    )
    retract_distance: float = _f(
        20e-9,
        "m",
        "",
        "scan size bounding the default duration; positive and at most 1 mm (z piezo ranges "
        "are at most some 100 µm)",
        0.0,
        1e-3,
    )

    def __post_init__(self) -> None:
        _validate(self)

    def max_duration(self) -> float:
        """The simulated time [s]: ``duration`` or the time to retract ``retract_distance``."""
        if self.duration is not None:
            return self.duration
        if self.piezo_velocity == 0.0:
            raise ParameterError("piezo_velocity = 0 m/s needs an explicit duration")
        return self.retract_distance / self.piezo_velocity


@dataclass(frozen=True)
class Calibration:
    """Calibrations of a measured curve that a user may give instead of the file's (CLI
    ``--sensitivity``, ``--deflection-sensitivity``; the app's data page).  None: the file's
    own.  The spring constant is :attr:`Cantilever.spring_constant`'s range."""

    sensitivity: float | None = _f(
        None,
        "m/V",
        "",
        "amplitude sensitivity, the length per volt of the amplitude channel; positive and "
        "at most 1 mm/V (optical levers give 1-1000 nm/V)",
        0.0,
        1e-3,
    )
    deflection_sensitivity: float | None = _f(
        None,
        "m/V",
        "InvOLS",
        "deflection sensitivity (inverse optical lever sensitivity), the deflection per "
        "volt of the deflection channel; positive and at most 1 mm/V (optical levers give "
        "10-1000 nm/V)",
        0.0,
        1e-3,
    )

    def __post_init__(self) -> None:
        _validate(self)


@dataclass(frozen=True)
class GrowthParameters:
    """Everything a growth model needs; defaults are the paper's Fig. 7 set with A_f = 10 nm."""

    cantilever: Cantilever = field(default_factory=Cantilever)
    tip: Tip = field(default_factory=Tip)
    polymer: Polymer = field(default_factory=Polymer)
    experiment: Experiment = field(default_factory=Experiment)

    def replace(self, **changes: float | None) -> GrowthParameters:
        """A copy with flat field names changed: ``p.replace(free_amplitude=8e-9)``.

        An unknown name raises :class:`~tapgrowth.errors.ParameterError`."""
        parts = split_flat(_GROWTH_PARTS, changes, "the growth models")
        sub = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        new = {}
        for name, value in sub.items():
            kw = parts[next(c for c in _GROWTH_PARTS if isinstance(value, c))]
            new[name] = dataclasses.replace(value, **kw) if kw else value
        return dataclasses.replace(self, **new)

    @classmethod
    def from_flat(cls, **values: float | None) -> GrowthParameters:
        """The paper's defaults with flat field names set (``free_amplitude=8e-9``,
        ``j0_fext=20e-9``...): the one constructor the CLI and the sweeps use."""
        return _default_growth().replace(**values) if values else _default_growth()

    @classmethod
    def from_flat_spectrum(
        cls,
        spectrum: CreepSpectrum,
        *,
        wlf: WLF | None = None,
        material: bool = True,
        **values: float | None,
    ) -> GrowthParameters:
        """:meth:`from_flat` with a :class:`SpectrumPolymer` of creep spectrum ``spectrum``
        (and its WLF shift).  With ``material`` the spectrum is the material's creep
        compliance [1/Pa]: ``j0_fext``, ``relaxation_time`` and ``compliance`` not given in
        ``values`` come from it (J_e F_ext/Φ, the mean retardation time, J_e/Φ: Eq. 8 with
        Φ = 2R and F_ext of Eq. 4; :meth:`SpectrumPolymer.from_spectrum`); given, they scale
        and shift the fixed shape.  Used by ``tapgrowth simulate --prony`` and the sweeps."""
        if spectrum.fluidity > 0:
            raise ParameterError(
                "spectrum: a fluid (a relaxation spectrum with G_e = 0) has no equilibrium "
                "compliance, the protuberance would flow without bound; give G_e > 0 "
                "(--equilibrium-modulus)"
            )
        base = cls.from_flat(**values)
        pol = base.polymer
        fields = {f.name: getattr(pol, f.name) for f in dataclasses.fields(Polymer)}
        if material:
            mat = SpectrumPolymer.from_spectrum(
                spectrum, base.tip.force_at_contact, 2.0 * base.tip.tip_radius
            )
            for name in ("j0_fext", "relaxation_time", "compliance"):
                if name not in values:
                    fields[name] = getattr(mat, name)
        new = SpectrumPolymer(**fields, spectrum=spectrum, wlf=wlf)
        return dataclasses.replace(base, polymer=new)

    @classmethod
    def flat_fields(cls) -> dict[str, dataclasses.Field[Any]]:
        """``{flat name: field}`` of every parameter (the names of :meth:`from_flat`)."""
        return {k: f for k, (_, f) in flat_fields(*_GROWTH_PARTS).items()}

    def flat(self) -> dict[str, float | None]:
        """All fields, flat, SI values."""
        return {k: d["value"] for k, d in describe(self).items()}


_GROWTH_PARTS: tuple[type, ...] = (Cantilever, Tip, Polymer, Experiment)


@functools.lru_cache(maxsize=1)
def _default_growth() -> GrowthParameters:
    return GrowthParameters()
