"""The curve data model: what an instrument file holds once it is read (SI units).

A file (:class:`CurveSet`) holds one or more curves (:class:`Curve`, e.g. the 5 repeated
curves of a WSxM series or the pixels of a force-volume map); a curve holds segments
(:class:`Segment`): sweeps (approach, retract, or a single sweep of unknown direction) and
dwells (pause, modulation: the piezo held while time runs).

Conventions
-----------
* Every array of a segment is in **acquisition order** (time increasing).  A WSxM retract
  line, stored with Z increasing, is reversed on reading so that it runs as it was recorded.
* ``piezo`` is the piezo (sample) displacement as the file gives it [m]; its sign convention
  is the instrument's (WSxM: Z increases towards the tip).  The analysis uses only the
  distance travelled since the start of the segment, :meth:`Segment.travel`, which is
  sign-free.
* ``amplitude`` is in metres once calibrated; an uncalibrated amplitude stays in volts and
  ``amplitude_unit == "V"`` says so.  :meth:`Curve.calibrated` converts V → m with a
  sensitivity [m/V] and records it in ``metadata.calibration``.
* ``time`` [s] is present only where the file has it (a time channel, or a total acquisition
  time in the header).  Without it, the analysis takes t = travel / v_p.
* A **pause** or **modulation** segment (JPK: the piezo at rest, or oscillated, between or
  around the sweeps) has time as its x axis: its ``time`` is required and strictly
  increasing, its ``piezo`` is whatever the piezo channel recorded (held, so nearly
  constant: not monotonic).  Growth rates and fits use the sweeps only (they ask
  :meth:`Curve.segment` for the retract); every channel of a dwell is kept.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.errors import DataError, ParameterError

__all__ = [
    "DWELL_KINDS",
    "SEGMENT_KINDS",
    "SWEEP_KINDS",
    "Curve",
    "CurveMetadata",
    "CurveSet",
    "Segment",
    "estimate_noise",
]

#: Sweep kinds: ``approach`` (sample moving towards the tip), ``retract`` (away), or
#: ``unknown`` (a single monotonic sweep whose direction the file does not state).
SWEEP_KINDS = ("approach", "retract", "unknown")
#: Dwell kinds: ``pause`` (piezo held, time running) and ``modulation`` (piezo held at a mean
#: position and modulated): x axis time, piezo not monotonic.
DWELL_KINDS = ("pause", "modulation")
#: Every segment kind.
SEGMENT_KINDS = SWEEP_KINDS + DWELL_KINDS

#: Fewer points than this in a segment is "too few points" for any analysis.
MIN_POINTS = 8

FloatArray = NDArray[np.float64]


def _as_array(name: str, values: Any, n: int | None = None) -> FloatArray:
    arr = np.ascontiguousarray(values, dtype=np.float64)
    if arr.ndim != 1:
        raise DataError(f"{name}: expected a 1-D array, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise DataError(f"{name}: {arr.size} points, expected {n}")
    return arr


@dataclass(frozen=True)
class Segment:
    """One segment of a curve, arrays in acquisition order: a monotonic sweep of the piezo,
    or a dwell (pause, modulation) against time.

    Attributes
    ----------
    kind : str
        ``approach``, ``retract``, ``unknown`` (sweeps) or ``pause``, ``modulation`` (dwells).
    piezo : ndarray
        Piezo (sample) displacement [m]: strictly monotonic in a sweep; as recorded (held)
        in a dwell.
    amplitude : ndarray
        Oscillation amplitude [m] (or [V] when ``amplitude_unit == "V"``, uncalibrated).
    amplitude_unit : str
        ``"m"`` or ``"V"``.
    time : ndarray or None
        Acquisition time [s] from the start of the segment, if known.
    phase : ndarray or None
        Oscillation phase [rad], if recorded.
    deflection : ndarray or None
        Static deflection / normal force channel, in ``deflection_unit``, if recorded.
    deflection_unit : str
        Unit of ``deflection`` (``"m"``, ``"N"`` or ``"V"``; empty when absent).
    metadata : mapping
        What the file says of the segment (text, no unit conversion): e.g. ``jpk.style``,
        ``jpk.type`` (``constant-force-pause``), ``jpk.segment`` (its number in the file).
    """

    kind: str
    piezo: FloatArray
    amplitude: FloatArray
    amplitude_unit: str = "m"
    time: FloatArray | None = None
    phase: FloatArray | None = None
    deflection: FloatArray | None = None
    deflection_unit: str = ""
    metadata: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in SEGMENT_KINDS:
            raise DataError(f"segment kind {self.kind!r}: expected one of {SEGMENT_KINDS}")
        if self.kind in DWELL_KINDS and self.time is None:
            raise DataError(f"{self.kind} segment without a time axis (its x axis is time)")
        piezo = _as_array("piezo", self.piezo)
        n = piezo.size
        object.__setattr__(self, "piezo", piezo)
        object.__setattr__(self, "amplitude", _as_array("amplitude", self.amplitude, n))
        for name in ("time", "phase", "deflection"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, _as_array(name, v, n))
        if self.amplitude_unit not in ("m", "V"):
            raise DataError(f"amplitude unit {self.amplitude_unit!r}: expected 'm' or 'V'")

    @property
    def is_sweep(self) -> bool:
        """Whether the segment is a sweep of the piezo (approach, retract, unknown)."""
        return self.kind in SWEEP_KINDS

    @property
    def n_points(self) -> int:
        """Number of samples."""
        return int(self.piezo.size)

    def travel(self) -> FloatArray:
        """Distance the piezo has travelled since the first sample, |piezo − piezo[0]| [m]."""
        travel: FloatArray = np.abs(self.piezo - self.piezo[0])
        return travel

    def elapsed(self, piezo_velocity: float | None = None) -> FloatArray | None:
        """Time since the first sample [s]: the time channel, else travel / v_p, else None."""
        if self.time is not None:
            since: FloatArray = self.time - self.time[0]
            return since
        if piezo_velocity is not None and piezo_velocity > 0:
            return self.travel() / piezo_velocity
        return None

    def velocity(self) -> float | None:
        """Mean piezo speed from the time channel [m/s]; None without time or in a dwell."""
        if not self.is_sweep or self.time is None or self.time[-1] == self.time[0]:
            return None
        return float(abs(self.piezo[-1] - self.piezo[0]) / abs(self.time[-1] - self.time[0]))

    def channels(self) -> dict[str, str]:
        """``{channel: unit}`` of the channels present."""
        out = {"piezo": "m", "amplitude": self.amplitude_unit}
        if self.time is not None:
            out["time"] = "s"
        if self.phase is not None:
            out["phase"] = "rad"
        if self.deflection is not None:
            out["deflection"] = self.deflection_unit
        return out

    def summary_dict(self) -> dict[str, Any]:
        """What ``inspect`` shows of the segment: kind, points, channels, piezo range [m],
        amplitude range (in the amplitude's unit), duration [s] (None without a time) and,
        where the file states it, its own type (``type``: JPK ``constant-force-pause``)."""
        d: dict[str, Any] = {
            "kind": self.kind,
            "n_points": self.n_points,
            "channels": self.channels(),
            "piezo_range_m": [float(self.piezo[0]), float(self.piezo[-1])],
            "amplitude_range": [float(np.nanmin(self.amplitude)), float(np.nanmax(self.amplitude))],
            "duration_s": self.duration,
        }
        if "jpk.type" in self.metadata:
            d["type"] = self.metadata["jpk.type"]
        return d

    @property
    def duration(self) -> float | None:
        """Time from the first to the last sample [s] (None without a time axis)."""
        return float(self.time[-1] - self.time[0]) if self.time is not None else None

    def validate(self, source: str = "") -> None:
        """Raise :class:`DataError` for NaN, too few points or a non-monotonic piezo (sweeps),
        a time axis that does not increase (dwells: their x axis)."""
        where = f"{source}: " if source else ""
        if not self.is_sweep:
            self._validate_dwell(where)
            return
        if self.n_points < MIN_POINTS:
            raise DataError(
                f"{where}{self.kind} segment has {self.n_points} points, "
                f"at least {MIN_POINTS} are needed (too few points)"
            )
        for name in ("piezo", "amplitude", "time", "phase", "deflection"):
            v = getattr(self, name)
            if v is not None and not np.all(np.isfinite(v)):
                i = int(np.flatnonzero(~np.isfinite(v))[0])
                raise DataError(f"{where}{self.kind} segment: {name} is NaN/inf at point {i}")
        d = np.diff(self.piezo)
        if not (np.all(d > 0) or np.all(d < 0)):
            i = int(np.flatnonzero(np.sign(d) != np.sign(d[0]))[0]) if np.any(d) else 0
            raise DataError(
                f"{where}{self.kind} segment: piezo displacement is not monotonic "
                f"(direction changes at point {i + 1})"
            )

    def _validate_dwell(self, where: str) -> None:
        if self.n_points < 1:
            raise DataError(f"{where}{self.kind} segment has no point")
        for name in ("piezo", "amplitude", "time", "phase", "deflection"):
            v = getattr(self, name)
            if v is not None and not np.all(np.isfinite(v)):
                i = int(np.flatnonzero(~np.isfinite(v))[0])
                raise DataError(f"{where}{self.kind} segment: {name} is NaN/inf at point {i}")
        assert self.time is not None  # __post_init__
        d = np.diff(self.time)
        if np.any(d <= 0):
            i = int(np.flatnonzero(d <= 0)[0])
            raise DataError(
                f"{where}{self.kind} segment: time does not increase at point {i + 1} "
                "(a dwell's x axis is time)"
            )

    def scaled_amplitude(self, factor: float, unit: str) -> Segment:
        """A copy with the amplitude multiplied by ``factor`` and labelled ``unit``."""
        return dataclasses.replace(self, amplitude=self.amplitude * factor, amplitude_unit=unit)


@dataclass(frozen=True)
class CurveMetadata:
    """What matters here about a curve, from the file header or the user (SI units).

    Attributes
    ----------
    source : str
        Path of the file it came from.
    format : str
        Reader that produced it (``tabular``, ``wsxm``, ...).
    free_amplitude : float or None
        Free amplitude A_f [m] (or [V] while uncalibrated), if stated.
    piezo_velocity : float or None
        Piezo velocity v_p [m/s], if stated or derived from the acquisition time.
    spring_constant : float or None
        Cantilever spring constant k [N/m].
    resonance_frequency : float or None
        Cantilever resonance frequency [Hz].
    quality_factor : float or None
        Cantilever quality factor Q [1].
    set_point : float or None
        Feedback set point, in ``set_point_unit``.
    set_point_unit : str
        Unit of the set point (as in the file).
    sensitivity : float or None
        Amplitude sensitivity [m/V] applied (or found in the file), None if uncalibrated.
    calibration : tuple of str
        What was done to the amplitude, in order (``"sign inverted"``, ``"x 12 nm/V"``).
    header : mapping
        The raw header entries ``{key: text}`` (for ``inspect``).
    deflection_sensitivity : float or None
        Deflection sensitivity (InvOLS) [m/V] of the deflection channel, applied (or found
        in the file); None when the file states none.
    sources : mapping
        Where the calibrations came from: ``{"spring_constant" | "deflection_sensitivity":
        text}``, the header key (``"file: Spring Constant (Deflection Error)"``) or the
        option that set it (``"--spring-constant"``).
    warnings : tuple of str
        What a user should know about the header (two different spring constants, ...).
    """

    source: str = ""
    format: str = ""
    free_amplitude: float | None = None
    piezo_velocity: float | None = None
    spring_constant: float | None = None
    resonance_frequency: float | None = None
    quality_factor: float | None = None
    set_point: float | None = None
    set_point_unit: str = ""
    sensitivity: float | None = None
    calibration: tuple[str, ...] = ()
    header: Mapping[str, str] = field(default_factory=dict)
    deflection_sensitivity: float | None = None
    sources: Mapping[str, str] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    def summary(self) -> dict[str, Any]:
        """The fields that matter, without the raw header (JSON-ready, SI)."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "header"}
        d["calibration"] = list(self.calibration)
        d["sources"] = dict(self.sources)
        d["warnings"] = list(self.warnings)
        return d

    def calibration_record(self) -> dict[str, Any]:
        """The calibration a result used, for its JSON: ``{"spring_constant_N_per_m",
        "deflection_sensitivity_m_per_V", "amplitude_sensitivity_m_per_V", "sources",
        "warnings"}`` (None where the file states none)."""
        return {
            "spring_constant_N_per_m": self.spring_constant,
            "deflection_sensitivity_m_per_V": self.deflection_sensitivity,
            "amplitude_sensitivity_m_per_V": self.sensitivity,
            "sources": dict(self.sources),
            "warnings": list(self.warnings),
        }


@dataclass(frozen=True)
class Curve:
    """One spectroscopy curve: its segments in acquisition order and its metadata.

    Attributes
    ----------
    index : int
        Position of the curve in its file (0-based).
    label : str
        Name of the curve in the file (WSxM: "Index of this Curve"), or ``str(index)``.
    segments : tuple of Segment
        In acquisition order.
    metadata : CurveMetadata
        Header values and calibration history.
    """

    index: int
    segments: tuple[Segment, ...]
    metadata: CurveMetadata = field(default_factory=CurveMetadata)
    label: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "segments", tuple(self.segments))
        if not self.segments:
            raise DataError(f"{self.metadata.source}: curve {self.index} has no segment")
        if not self.label:
            object.__setattr__(self, "label", str(self.index))

    @property
    def amplitude_unit(self) -> str:
        """``"m"`` or ``"V"`` (all segments share it)."""
        return self.segments[0].amplitude_unit

    def summary_dict(self) -> dict[str, Any]:
        """What ``inspect`` shows of the curve: label, amplitude unit, each segment's
        :meth:`Segment.summary_dict` and the metadata summary."""
        return {
            "label": self.label,
            "amplitude_unit": self.amplitude_unit,
            "segments": [seg.summary_dict() for seg in self.segments],
            "metadata": self.metadata.summary(),
        }

    @property
    def sweeps(self) -> tuple[Segment, ...]:
        """The sweeps (approach, retract, unknown), in acquisition order: no dwell."""
        return tuple(s for s in self.segments if s.is_sweep)

    def segment(self, kind: str) -> Segment:
        """The first segment of ``kind``; ``retract`` falls back to a lone ``unknown`` sweep.

        Growth rates and fits ask for ``retract`` (or ``approach``): a curve that holds only
        dwells (pause, modulation) says so.
        """
        for s in self.segments:
            if s.kind == kind:
                return s
        sweeps = self.sweeps
        if kind == "retract" and len(sweeps) == 1 and sweeps[0].kind == "unknown":
            return sweeps[0]
        kinds = ", ".join(s.kind for s in self.segments)
        if not sweeps:
            raise DataError(
                f"{self.metadata.source}: curve {self.label} holds only {kinds} segments "
                f"(no approach or retract sweep): growth rates and fits need a {kind} sweep"
            )
        raise DataError(
            f"{self.metadata.source}: curve {self.label} has no {kind} segment (segments: {kinds})"
        )

    @property
    def retract(self) -> Segment:
        """The retract segment (see :meth:`segment`)."""
        return self.segment("retract")

    def validate(self) -> None:
        """Validate every segment (see :meth:`Segment.validate`)."""
        for s in self.segments:
            s.validate(f"{self.metadata.source} curve {self.label}")

    def with_metadata(self, **changes: Any) -> Curve:
        """A copy with metadata fields changed."""
        return dataclasses.replace(self, metadata=dataclasses.replace(self.metadata, **changes))

    def calibrated(self, sensitivity: float) -> Curve:
        """Amplitude V → m with ``sensitivity`` [m/V]; a curve already in m is returned as is.

        The free amplitude and the record of calibrations follow.
        """
        if not (math.isfinite(sensitivity) and sensitivity > 0):
            raise ParameterError(f"sensitivity = {sensitivity!r} m/V: must be > 0")
        if self.amplitude_unit == "m":
            return self
        segs = tuple(s.scaled_amplitude(sensitivity, "m") for s in self.segments)
        md = self.metadata
        a_f = md.free_amplitude * sensitivity if md.free_amplitude is not None else None
        note = f"x {sensitivity * 1e9:.6g} nm/V"
        return dataclasses.replace(
            self,
            segments=segs,
            metadata=dataclasses.replace(
                md, free_amplitude=a_f, sensitivity=sensitivity, calibration=(*md.calibration, note)
            ),
        )

    def with_calibration(
        self,
        *,
        deflection_sensitivity: float | None = None,
        spring_constant: float | None = None,
    ) -> Curve:
        """A copy with the user's deflection sensitivity [m/V] and spring constant [N/m]
        instead of the file's (CLI ``--deflection-sensitivity``, ``--spring-constant``);
        None keeps the file's.  The deflection is rescaled: V × s, or m × s / (the file's
        sensitivity); both are recorded in ``metadata.sources`` and ``calibration``.

        Raises :class:`ParameterError` naming the option when the curve has no deflection
        channel or one that cannot be recalibrated (in N, or in m with no recorded
        sensitivity).  Growth rates and fits read the amplitude only: neither value
        changes them; they are recorded with the result.
        """
        md = self.metadata
        src = md.source or "the curve"
        sources = dict(md.sources)
        notes = list(md.calibration)
        segs = self.segments
        if deflection_sensitivity is not None:
            s = deflection_sensitivity
            if not (math.isfinite(s) and s > 0):
                raise ParameterError(f"--deflection-sensitivity = {s!r} m/V: must be > 0")
            units = {seg.deflection_unit for seg in segs if seg.deflection is not None}
            if not units:
                raise ParameterError(
                    f"--deflection-sensitivity: {src} has no deflection channel (channels: "
                    f"{', '.join(segs[0].channels())})"
                )
            other = sorted(units - {"V", "m"})
            if other:
                raise ParameterError(
                    f"--deflection-sensitivity: the deflection of {src} is in {other[0]}, not "
                    "in V or m: a deflection sensitivity alone cannot recalibrate it"
                )
            if "m" in units and md.deflection_sensitivity is None:
                raise ParameterError(
                    f"--deflection-sensitivity: the deflection of {src} is in m with no "
                    "sensitivity in the file to replace: it cannot be recalibrated"
                )
            old = md.deflection_sensitivity

            def rescale(seg: Segment) -> Segment:
                if seg.deflection is None:
                    return seg
                f = s if seg.deflection_unit == "V" else s / (old or s)
                return dataclasses.replace(seg, deflection=seg.deflection * f, deflection_unit="m")

            segs = tuple(rescale(seg) for seg in segs)
            was = f"; the file's {old * 1e9:.6g} nm/V" if old is not None else ""
            notes.append(f"deflection x {s * 1e9:.6g} nm/V (--deflection-sensitivity{was})")
            sources["deflection_sensitivity"] = "--deflection-sensitivity"
        if spring_constant is not None:
            k = spring_constant
            if not (math.isfinite(k) and k > 0):
                raise ParameterError(f"--spring-constant = {k!r} N/m: must be > 0")
            was = f"; the file's {md.spring_constant:.6g} N/m" if md.spring_constant else ""
            notes.append(f"spring constant {k:.6g} N/m (--spring-constant{was})")
            sources["spring_constant"] = "--spring-constant"
        new_md = dataclasses.replace(
            md,
            deflection_sensitivity=deflection_sensitivity
            if deflection_sensitivity is not None
            else md.deflection_sensitivity,
            spring_constant=spring_constant if spring_constant is not None else md.spring_constant,
            sources=sources,
            calibration=tuple(notes),
        )
        return dataclasses.replace(self, segments=segs, metadata=new_md)

    def inverted(self) -> Curve:
        """The amplitude with its sign changed (a channel recorded inverted)."""
        segs = tuple(s.scaled_amplitude(-1.0, s.amplitude_unit) for s in self.segments)
        md = self.metadata
        a_f = -md.free_amplitude if md.free_amplitude is not None else None
        return dataclasses.replace(
            self,
            segments=segs,
            metadata=dataclasses.replace(
                md, free_amplitude=a_f, calibration=(*md.calibration, "sign inverted")
            ),
        )


@dataclass(frozen=True)
class CurveSet:
    """Everything read from one file: its curves and the file-level header.

    Attributes
    ----------
    source : str
        Path of the file.
    format : str
        Reader name.
    curves : tuple of Curve
        In file order.
    header : mapping
        File-level header entries ``{key: text}``.
    """

    source: str
    format: str
    curves: tuple[Curve, ...]
    header: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "curves", tuple(self.curves))
        if not self.curves:
            raise DataError(f"{self.source}: no curve found")

    def __len__(self) -> int:
        return len(self.curves)

    def __iter__(self) -> Iterator[Curve]:
        return iter(self.curves)

    def __getitem__(self, i: int) -> Curve:
        return self.curves[i]

    def map(self, func: Any) -> CurveSet:
        """A copy with ``func(curve)`` applied to every curve."""
        return dataclasses.replace(self, curves=tuple(func(c) for c in self.curves))

    def calibrated(self, sensitivity: float) -> CurveSet:
        """Every curve calibrated V → m (see :meth:`Curve.calibrated`)."""
        return self.map(lambda c: c.calibrated(sensitivity))

    def with_metadata(self, **changes: Any) -> CurveSet:
        """Every curve with metadata fields changed (e.g. ``piezo_velocity=4e-7``)."""
        return self.map(lambda c: c.with_metadata(**changes))

    def with_calibration(
        self, *, deflection_sensitivity: float | None = None, spring_constant: float | None = None
    ) -> CurveSet:
        """Every curve with the user's calibration (see :meth:`Curve.with_calibration`)."""
        if deflection_sensitivity is None and spring_constant is None:
            return self
        return self.map(
            lambda c: c.with_calibration(
                deflection_sensitivity=deflection_sensitivity, spring_constant=spring_constant
            )
        )


def estimate_noise(y: FloatArray) -> float:
    """Robust white-noise standard deviation of a smooth signal plus noise.

    From the median absolute second difference: for white noise of s.d. σ the second
    difference has s.d. σ√6; the median absolute deviation is 0.6745 s.d. for Gaussian noise.
    Smooth trends (curvature small over three samples) do not contribute.
    """
    y = np.asarray(y, dtype=np.float64)
    if y.size < 4:
        return float("nan")
    d2 = np.diff(y, 2)
    mad = float(np.median(np.abs(d2 - np.median(d2))))
    return mad / 0.6745 / math.sqrt(6.0)
