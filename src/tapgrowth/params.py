"""Parameters: frozen dataclasses in SI units, the unit of each field in its metadata.

Every field carries ``metadata={"unit", "symbol", "doc", "range"}``; ``range`` is a pair
``(low, high)`` of open bounds (``None`` for unbounded) checked in ``__post_init__``.  An
invalid value raises :class:`ValueError` naming the parameter, its value and the allowed range.

Defaults are the paper's: cantilever of Sec. II.B (ν_r = 293.23 kHz, Q = 450, ν = 292.57 kHz),
the force of Sec. III.B (H = 5e-20 J, R = 10 nm, contact distance 0.165 nm), and the
Fig. 7 set (J0·F_ext = 15 nm, τN = 143 µs, d_c = 3 nm) with A_f = 10 nm and v_p = 400 nm/s.
The paper does not state the spring constant; 40 N/m (a common tapping-mode lever at
300 kHz) is the default and no growth model uses it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "Cantilever",
    "Experiment",
    "GrowthParameters",
    "Polymer",
    "Tip",
    "describe",
    "field_unit",
    "param_field",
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

    ``(low, high)`` are bounds (``None``: unbounded), ``low`` inclusive when ``low_inclusive``;
    ``choices`` restricts a string field; ``integer`` requires an integral value.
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


def validate_fields(obj: Any) -> None:
    """Check every field of a frozen parameter dataclass against its metadata.

    Raises :class:`ValueError` naming the field, its value and the allowed range (or choices);
    stores numbers as float (int for ``integer`` fields).
    """
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        md = f.metadata
        if md.get("choices"):
            if value not in md["choices"]:
                raise ValueError(f"{f.name} = {value!r}: must be one of {list(md['choices'])}")
            continue
        if value is None or "range" not in md:
            continue
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{type(obj).__name__}.{f.name} = {value!r}: must be a number")
        if md.get("integer"):
            if not math.isfinite(value) or float(value) != int(value):
                raise ValueError(f"{f.name} = {value!r}: must be an integer")
        low, high = md.get("range", (None, None))
        unit = md.get("unit", "")
        ok = math.isfinite(value)
        if ok and low is not None:
            ok = value >= low if md.get("low_inclusive") else value > low
        if ok and high is not None:
            ok = value < high
        if not ok:
            lo = "-inf" if low is None else f"{low:g}"
            hi = "+inf" if high is None else f"{high:g}"
            bra = "[" if md.get("low_inclusive") else "("
            raise ValueError(
                f"{f.name} = {value!r} {unit} is out of range: allowed {bra}{lo}, {hi}) {unit}"
            )
        object.__setattr__(obj, f.name, int(value) if md.get("integer") else float(value))


_validate = validate_fields


def field_unit(cls: type, name: str) -> str:
    """The SI unit of field ``name`` of dataclass ``cls`` (from its metadata)."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            return str(f.metadata.get("unit", ""))
    raise KeyError(name)


def describe(obj: Any) -> dict[str, dict[str, Any]]:
    """``{field: {"value", "unit", "symbol", "doc"}}`` for a parameter dataclass (nested)."""
    out: dict[str, dict[str, Any]] = {}
    for f in dataclasses.fields(obj):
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

    resonance_frequency: float = _f(293.23e3, "Hz", "ν_r", "resonance frequency", 0.0)
    quality_factor: float = _f(450.0, "", "Q", "quality factor", 0.5)
    drive_frequency: float = _f(292.57e3, "Hz", "ν", "drive frequency (T = 1/ν)", 0.0)
    spring_constant: float = _f(
        40.0, "N/m", "k_c", "spring constant (not stated by the paper)", 0.0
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

    hamaker_constant: float = _f(5e-20, "J", "H", "Hamaker constant", 0.0)
    tip_radius: float = _f(10e-9, "m", "R", "tip radius of curvature", 0.0)
    contact_distance: float = _f(0.165e-9, "m", "a_0", "contact distance of Eq. 5", 0.0)
    cutoff_distance: float = _f(
        3e-9, "m", "d_c", "distance beyond which the force is neglected", 0.0
    )

    def __post_init__(self) -> None:
        _validate(self)

    @property
    def force_at_contact(self) -> float:
        """F_ext = HR/(6 a_0²) [N], Eq. 4 at the contact distance (3.06 nN by default)."""
        return self.hamaker_constant * self.tip_radius / (6.0 * self.contact_distance**2)


@dataclass(frozen=True)
class Polymer:
    """The local viscoelastic response (Sec. III.C, Eqs. 8-9).

    The growth models need only the product J0·F_ext (the paper varies it, not its
    factors).  ``compliance`` J0 may be given too; it is needed only when the static force is
    the exact cycle average of Eq. 5, and defaults there to J0·F_ext / F_ext(a_0).
    """

    j0_fext: float = _f(
        15e-9, "m", "J_0 F_ext", "creep amplitude times the tip force", 0.0, low_inclusive=True
    )
    relaxation_time: float = _f(143e-6, "s", "τ_N", "relaxation time of the creep function", 0.0)
    compliance: float | None = _f(None, "m/N", "J_0", "creep compliance (optional)", 0.0)

    def __post_init__(self) -> None:
        _validate(self)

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
        return self.j0_fext / tip.force_at_contact


@dataclass(frozen=True)
class Experiment:
    """The retraction (Sec. II.A): free amplitude, piezo velocity, how long."""

    free_amplitude: float = _f(10e-9, "m", "A_f", "free oscillation amplitude", 0.0)
    piezo_velocity: float = _f(
        400e-9, "m/s", "v_p", "retraction velocity of the sample", 0.0, low_inclusive=True
    )
    duration: float | None = _f(
        None, "s", "t_max", "simulated time; None: until recovery, at most the scan", 0.0
    )
    retract_distance: float = _f(20e-9, "m", "", "scan size bounding the default duration", 0.0)

    def __post_init__(self) -> None:
        _validate(self)

    def max_duration(self) -> float:
        """The simulated time [s]: ``duration`` or the time to retract ``retract_distance``."""
        if self.duration is not None:
            return self.duration
        if self.piezo_velocity == 0.0:
            raise ValueError("piezo_velocity = 0 m/s needs an explicit duration")
        return self.retract_distance / self.piezo_velocity


@dataclass(frozen=True)
class GrowthParameters:
    """Everything a growth model needs; defaults are the paper's Fig. 7 set with A_f = 10 nm."""

    cantilever: Cantilever = field(default_factory=Cantilever)
    tip: Tip = field(default_factory=Tip)
    polymer: Polymer = field(default_factory=Polymer)
    experiment: Experiment = field(default_factory=Experiment)

    def replace(self, **changes: float | None) -> GrowthParameters:
        """A copy with flat field names changed: ``p.replace(free_amplitude=8e-9)``."""
        parts: dict[str, dict[str, float | None]] = {}
        names = {f.name: f.name for f in dataclasses.fields(self)}
        for key, value in changes.items():
            for part in names:
                sub = getattr(self, part)
                if key in {f.name for f in dataclasses.fields(sub)}:
                    parts.setdefault(part, {})[key] = value
                    break
            else:
                raise ValueError(f"unknown parameter {key!r}")
        return dataclasses.replace(
            self, **{k: dataclasses.replace(getattr(self, k), **v) for k, v in parts.items()}
        )

    def flat(self) -> dict[str, float | None]:
        """All fields, flat, SI values."""
        return {k: d["value"] for k, d in describe(self).items()}
