"""Asylum Research force curves saved as Igor binary waves (``.ibw``), through ``igor2``.

Install the extra: ``pip install 'tapgrowth[igor]'`` (the maintained ``igor2`` package).

What an Asylum force-curve ``.ibw`` holds (checked on real files, and on the layout that
``igor2.binarywave`` declares):

* One 2-D wave: rows are the samples, columns the channels, named by the dimension labels
  of the columns (``Raw``, ``Defl``, ``ZSnsr``, ``Amp``, ``Phase``, ``LVDT``, ...).  The row
  scaling is the sampling interval (``sfA[0]`` in s when the row unit is ``s``).
* A wave note of ``key:value`` lines separated by CR: ``Indexes: 0,N1,N2`` gives the last
  row of each segment and ``Direction: NaN,1,-1,`` its direction (1 = extend = approach,
  -1 = retract, 0 = dwell); calibrations ``SpringConstant`` [N/m], ``InvOLS`` and
  ``AmpInvOLS`` [m/V], ``DriveFrequency`` [Hz], ``ThermalQ``, ``FreeAirAmplitude`` [V];
  velocities ``ApproachVelocity``, ``RetractVelocity``, ``Velocity`` [m/s].

Mapping to the curve model (:mod:`tapgrowth.io.curves`):

* **piezo** from ``ZSnsr`` (the Z sensor), else ``LVDT``, else ``Raw`` (in m; a ``Raw`` in
  volts is multiplied by ``ZPiezoSens`` [m/V] from the note).  A measured sensor is noisy and
  need not be strictly monotonic; with ``piezo="auto"`` (default) such a segment gets the
  least-squares straight line of the sensor against the sample index (the ramp, driven at
  constant velocity), and the header entry ``tapgrowth.piezo`` says so.  ``piezo="sensor"``
  keeps the recorded values (and fails on a non-monotonic segment), ``piezo="fit"`` always
  fits.
* **amplitude** from ``Amp``/``Amplitude`` (``AmpV``/``AmpVolts``: volts).  The wave has one
  data unit for all columns, so the unit of the amplitude is told from its size: values
  below 1e-4 in magnitude are metres (Asylum saves ``Amp`` already multiplied by
  ``AmpInvOLS``), larger ones volts, converted with ``AmpInvOLS`` when the note has it
  (recorded in ``metadata.calibration`` and ``metadata.sensitivity``); without it the
  amplitude stays in V.
* **phase** from ``Phase`` (degrees in Asylum files) → rad; **deflection** from
  ``Defl``/``Deflection`` (m; ``DeflV``/``DeflVolts`` or values above 1e-3: V).
* **time** from the row scaling when its unit is ``s``.
* **metadata**: spring constant, resonance frequency (``DriveFrequency``, else
  ``ThermalFrequency``), Q (``ThermalQ``), piezo velocity (``RetractVelocity``, else
  ``Velocity``: growth rates are read on the retract), free amplitude (``FreeAirAmplitude``,
  V in the note, × ``AmpInvOLS`` when the amplitude is in m); the whole note in
  ``metadata.header``.

One ``.ibw`` is one curve.  Force maps (3-D waves) and images are refused.

AC mode (tapping): Asylum writes the lock-in's ``Amp`` (in m: already × ``AmpInvOLS``, or in
V as ``AmpV``/``Amp`` with values in volts) and ``Phase`` (degrees) as columns of the same
wave as ``Raw``/``Defl``/``ZSnsr``; both are read as above.  A contact-mode file (no
amplitude column) is refused as a growth curve ("no amplitude channel; channels found:
Raw, Defl, ZSnsr") but :func:`read_ibw_channels` reads its columns (what ``inspect``,
:func:`describe_ibw`, and the comparison with afmformats use).  Asylum's ARDF force maps
are another format (:mod:`tapgrowth.io.ardf`: recognised and refused with the advice to
export ``.ibw``).

:data:`READER` is the :class:`~tapgrowth.io.reader.Reader` of this format; its ``sniff``
recognises an Igor binary wave from its header (version 1, 2, 3 or 5 and a valid header
checksum), not its suffix.
"""

from __future__ import annotations

import itertools
import logging
import math
import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tapgrowth.errors import DataError, MissingExtraError, ParameterError
from tapgrowth.io.curves import Curve, CurveMetadata, CurveSet, FloatArray, Segment

__all__ = [
    "PIEZO_CHANNELS",
    "READER",
    "IbwChannels",
    "IgorReader",
    "read_ibw",
    "read_ibw_channels",
    "read_ibw_note",
    "sniff_ibw",
]

#: channel labels tried for each quantity, in order (compared case-insensitively)
PIEZO_CHANNELS = ("ZSnsr", "ZSensor", "LVDT", "ZLVDT", "Raw", "RawZSensor", "Height")
_AMP_M = ("amp", "amplitude", "amp1", "amplitude1")
_AMP_V = ("ampv", "ampvolts", "amplitudev", "amplitudevolts", "amp1v", "amp1volts")
_PHASE = ("phase", "phase1")
_DEFL_M = ("defl", "deflection")
_DEFL_V = ("deflv", "deflvolts", "deflectionv")

#: largest magnitude [m] an amplitude (or deflection) in metres can have; above: volts
_AMP_MAX_M = 1e-4
_DEFL_MAX_M = 1e-3
_PIEZO_MAX_M = 1e-3


def _load_wave(p: Path) -> dict[str, Any]:
    try:
        from igor2 import binarywave
    except ImportError:
        raise MissingExtraError("igor2", "igor") from None
    if p.is_dir():
        raise DataError(f"{p}: is a directory, not a data file")
    if not p.exists():
        raise DataError(f"{p}: no such file")
    if p.stat().st_size == 0:
        raise DataError(f"{p}: empty file")
    log = logging.getLogger("igor2")
    level = log.level
    log.setLevel(logging.CRITICAL)  # igor2 logs a dump of the bytes before it raises
    try:
        ibw = binarywave.load(str(p))
        wave = ibw["wave"]
        data = wave["wData"]
        npnts = int(wave["wave_header"]["npnts"])
    except Exception as exc:  # igor2 raises struct/numpy/assertion errors on bad files
        text = str(exc)
        if "version" in text:
            why = f"not an Igor binary wave (.ibw) ({text.splitlines()[0][:60]})"
        elif any(s in text for s in ("not enough data", "buffer", "unpack_from")):
            why = "truncated file, or not an Igor binary wave (.ibw): it ends too early"
        else:
            why = f"not a readable Igor binary wave (.ibw) ({type(exc).__name__})"
        raise DataError(f"{p}: {why}") from None
    finally:
        log.setLevel(level)
    if int(np.asarray(data).size) != npnts:
        raise DataError(
            f"{p}: truncated file: the header announces {npnts} values, {np.asarray(data).size} "
            "were read"
        )
    out: dict[str, Any] = dict(wave)
    out["version"] = ibw.get("version")
    return out


def _decode(b: Any) -> str:
    if isinstance(b, bytes):
        return b.decode("latin-1")
    return str(b)


def _parse_note(note: Any) -> dict[str, str]:
    text = _decode(note).replace("\r\n", "\r").replace("\n", "\r")
    out: dict[str, str] = {}
    for line in text.split("\r"):
        if ":" in line:
            key, val = line.split(":", 1)
            key = key.strip()
            if key and key not in out:
                out[key] = val.strip()
    return out


def read_ibw_note(path: str | Path) -> dict[str, str]:
    """The wave note of an ``.ibw`` file as ``{key: text}`` (needs igor2)."""
    return _parse_note(_load_wave(Path(path)).get("note", b""))


def _num(note: Mapping[str, str], *keys: str) -> float | None:
    """The first of ``keys`` in the note that is a finite number, else None."""
    for k in keys:
        try:
            v = float(note[k].split()[0].rstrip(",;"))
        except (KeyError, ValueError, IndexError):
            continue
        if math.isfinite(v):
            return v
    return None


def _labels(wave: Mapping[str, Any], ncols: int) -> list[str]:
    labels = wave.get("labels") or []
    if len(labels) < 2:
        return []
    names = [_decode(b).strip("\0").strip() for b in labels[1]]
    # the first label of a dimension names the dimension as a whole
    if len(names) == ncols + 1:
        names = names[1:]
    return names if len(names) == ncols and any(names) else []


def _find(names: Sequence[str], wanted: Sequence[str]) -> int | None:
    low = [n.lower() for n in names]
    for w in wanted:
        if w.lower() in low:
            return low.index(w.lower())
    return None


def _segment_bounds(
    note: Mapping[str, str], nrows: int, src: str
) -> list[tuple[int, int, float | None]]:
    """``[(first row, last row, direction or None), ...]`` from ``Indexes``/``Direction``."""
    if "Indexes" not in note:
        raise DataError(
            f"{src}: the wave note has no 'Indexes' (segment boundaries): not an Asylum force curve"
        )
    try:
        idx = [round(float(t)) for t in note["Indexes"].replace(";", ",").split(",") if t]
    except (ValueError, OverflowError):  # not a number, or NaN/inf
        raise DataError(
            f"{src}: unreadable 'Indexes: {note['Indexes']}' in the wave note"
        ) from None
    if len(idx) < 2 or any(b < a for a, b in itertools.pairwise(idx)) or idx[0] < 0:
        raise DataError(f"{src}: 'Indexes: {note['Indexes']}' are not increasing row numbers")
    if idx[-1] > nrows - 1:
        raise DataError(
            f"{src}: truncated file: the note's Indexes reach row {idx[-1]} "
            f"but the wave has {nrows} rows"
        )
    directions: list[float | None] = []
    if "Direction" in note:
        for t in note["Direction"].replace(";", ",").split(","):
            t = t.strip()
            if not t:
                continue
            try:
                directions.append(float(t))
            except ValueError:
                directions.append(None)
    bounds = []
    for k in range(1, len(idx)):
        start = idx[0] if k == 1 else idx[k - 1] + 1
        d = directions[k] if k < len(directions) else None
        if d is not None and not math.isfinite(d):
            d = None
        bounds.append((start, idx[k], d))
    return bounds


def _straight(y: FloatArray) -> FloatArray:
    """Least-squares straight line of ``y`` against the sample index."""
    i = np.arange(y.size, dtype=np.float64)
    slope, intercept = np.polyfit(i, y, 1)
    return np.asarray(intercept + slope * i, dtype=np.float64)


def _monotonic(y: FloatArray) -> bool:
    d = np.diff(y)
    return bool(np.all(d > 0) or np.all(d < 0))


def read_ibw(path: str | Path, *, apply_amp_invols: bool = True, piezo: str = "auto") -> CurveSet:
    """Read an Asylum Research force curve ``.ibw`` with an amplitude channel (needs igor2).

    Parameters
    ----------
    path : path
        The ``.ibw`` file.
    apply_amp_invols : bool
        Convert an amplitude in V to m with the note's ``AmpInvOLS`` (default).  False keeps
        it in V (to calibrate it with another sensitivity).
    piezo : {"auto", "sensor", "fit"}
        The piezo displacement: the sensor as recorded where it is strictly monotonic, else
        its straight-line fit (``auto``); always as recorded (``sensor``); always the fit
        (``fit``).

    Raises
    ------
    DataError
        Not an ``.ibw``, truncated, not a force curve (no channel labels, not 2-D, no
        ``Indexes``), no amplitude channel (the message lists the channels found).
    MissingExtraError
        igor2 is not installed (extra ``igor``).
    """
    if piezo not in ("auto", "sensor", "fit"):
        raise ParameterError(f"piezo={piezo!r}: expected 'auto', 'sensor' or 'fit'")
    p = Path(path)
    src = str(p)
    wave = _load_wave(p)
    data = np.asarray(wave["wData"])
    if data.dtype.kind not in "fiu":
        raise DataError(f"{src}: a {data.dtype.kind!r} (text or complex) wave, not a force curve")
    if data.ndim != 2:
        what = "force map or image" if data.ndim == 3 else "single channel"
        raise DataError(
            f"{src}: a {data.ndim}-D wave of shape {data.shape} ({what}), not a force curve "
            "(expected a 2-D wave: samples × channels)"
        )
    nrows, ncols = data.shape
    names = _labels(wave, ncols)
    if not names:
        raise DataError(f"{src}: the columns have no channel labels: not an Asylum force curve")
    found = ", ".join(names)
    note = _parse_note(wave.get("note", b""))

    ia = _find(names, _AMP_M + _AMP_V)
    if ia is None:
        raise DataError(f"{src}: no amplitude channel; channels found: {found}")
    iz = _find(names, PIEZO_CHANNELS)
    if iz is None:
        raise DataError(
            f"{src}: no piezo channel ({', '.join(PIEZO_CHANNELS)}); channels found: {found}"
        )
    cols = data.astype(np.float64)

    # piezo [m]
    zname = names[iz]
    z = cols[:, iz]
    header = dict(note)
    if np.nanmax(np.abs(z)) > _PIEZO_MAX_M:
        zsens = _num(note, "ZPiezoSens") if zname.lower().startswith("raw") else None
        if zsens is None:
            raise DataError(
                f"{src}: piezo channel {zname} looks like volts (|values| up to "
                f"{np.nanmax(np.abs(z)):.3g}) and the note has no ZPiezoSens to convert it"
            )
        z = z * zsens
        header["tapgrowth.piezo"] = f"{zname} x ZPiezoSens {zsens:g} m/V"

    # amplitude
    a = cols[:, ia]
    in_volts = names[ia].lower() in _AMP_V or np.nanmax(np.abs(a)) > _AMP_MAX_M
    amp_invols = _num(note, "AmpInvOLS")
    calibration: tuple[str, ...] = ()
    sensitivity = amp_invols if amp_invols is not None and amp_invols > 0 else None
    a_unit = "m"
    if in_volts:
        if apply_amp_invols and sensitivity is not None:
            a = a * sensitivity
            calibration = (f"x {sensitivity * 1e9:.6g} nm/V (AmpInvOLS from the wave note)",)
        else:
            a_unit = "V"
            sensitivity = None

    ip = _find(names, _PHASE)
    phase = np.deg2rad(cols[:, ip]) if ip is not None else None
    idf = _find(names, _DEFL_M + _DEFL_V)
    defl, d_unit = None, ""
    if idf is not None:
        defl = cols[:, idf]
        volts = names[idf].lower() in _DEFL_V or np.nanmax(np.abs(defl)) > _DEFL_MAX_M
        d_unit = "V" if volts else "m"

    hdr = wave.get("wave_header", {})
    time = None
    try:
        row_unit = _decode(b"".join(hdr["dimUnits"][0])).strip("\0")
        dt = float(hdr["sfA"][0])
    except (KeyError, TypeError, IndexError, ValueError):
        row_unit, dt = "", 0.0
    if row_unit == "s" and dt > 0:
        time = dt * np.arange(nrows, dtype=np.float64)

    segments = []
    fitted = []
    for start, stop, d in _segment_bounds(note, nrows, src):
        rows = slice(start, stop + 1)
        zs = z[rows]
        if zs.size < 2:
            continue
        if d is None:  # no Direction: extend (approach) increases ZSnsr in Asylum files
            change = zs[-1] - zs[0]
            d = 0.0 if change == 0 else math.copysign(1.0, change)
        if d == 0:  # dwell
            continue
        kind = "approach" if d > 0 else "retract"
        if piezo == "fit" or (piezo == "auto" and not _monotonic(zs)):
            fit = _straight(zs)
            rms = float(np.sqrt(np.mean((zs - fit) ** 2)))
            fitted.append(f"{kind} rows {start}-{stop}: rms {rms:.3g} m")
            zs = fit
        segments.append(
            Segment(
                kind=kind,
                piezo=zs,
                amplitude=a[rows],
                amplitude_unit=a_unit,
                time=time[rows] - time[start] if time is not None else None,
                phase=phase[rows] if phase is not None else None,
                deflection=defl[rows] if defl is not None else None,
                deflection_unit=d_unit,
            )
        )
    if not segments:
        raise DataError(f"{src}: no approach or retract segment in 'Indexes: {note['Indexes']}'")
    if fitted:
        header["tapgrowth.piezo"] = (
            f"straight-line fit of {zname} against the sample index ({'; '.join(fitted)})"
        )

    free = _num(note, "FreeAirAmplitude")
    if free is not None and free > 0 and a_unit == "m":
        free = free * amp_invols if amp_invols is not None and amp_invols > 0 else None
    elif free is not None and free <= 0:
        free = None
    md = CurveMetadata(
        source=src,
        format="igor",
        free_amplitude=free,
        piezo_velocity=_num(note, "RetractVelocity", "Velocity"),
        spring_constant=_num(note, "SpringConstant"),
        resonance_frequency=_num(note, "DriveFrequency", "ThermalFrequency"),
        quality_factor=_num(note, "ThermalQ"),
        sensitivity=sensitivity,
        calibration=calibration,
        header=header,
        **_calibration_record(note, d_unit),
    )
    name = _decode(hdr.get("bname", b"")).strip("\0") or p.stem
    curve = Curve(index=0, segments=tuple(segments), metadata=md, label=name)
    curve.validate()
    return CurveSet(
        source=src,
        format="igor",
        curves=(curve,),
        header={"wave": name, "ibw version": str(wave.get("version")), "channels": found},
    )


def _calibration_record(note: Mapping[str, str], defl_unit: str) -> dict[str, Any]:
    """``deflection_sensitivity`` [m/V] (the note's ``InvOLS``, which a deflection in m
    already carries) and the ``sources`` of it and of the spring constant."""
    sources: dict[str, str] = {}
    if _num(note, "SpringConstant") is not None:
        sources["spring_constant"] = "file: SpringConstant (wave note)"
    invols = _num(note, "InvOLS")
    if invols is None or invols <= 0:
        return {"deflection_sensitivity": None, "sources": sources}
    sources["deflection_sensitivity"] = "file: InvOLS (wave note)"
    if defl_unit == "V":  # a deflection in V does not carry it: it is only stated
        sources["deflection_sensitivity"] += ", not applied (deflection in V)"
    return {"deflection_sensitivity": invols, "sources": sources}


def describe_ibw(
    path: str | Path, *, sensitivity: float | None = None, invert: bool | None = None
) -> dict[str, Any]:
    """What ``inspect`` shows of an ``.ibw`` (:func:`tapgrowth.io.registry.describe`): a
    curve with an amplitude channel is read and summarised; a contact-mode curve (no
    amplitude column) is described from its columns and note (channels, InvOLS, spring
    constant), ``usable`` False with the reason it cannot be analysed."""
    from tapgrowth.io.registry import summarise

    ch = read_ibw_channels(path)
    names = list(ch.names)
    if _find(names, _AMP_M + _AMP_V) is not None:
        cs = READER.read(Path(path), sensitivity=sensitivity, invert=invert)
        d = summarise(cs, title=READER.title, sensitivity=sensitivity)
        d["warnings"] = list(cs[0].metadata.warnings)
        return d
    note = ch.note
    idf = _find(names, _DEFL_M + _DEFL_V)
    d_unit = ""
    if idf is not None:
        v = ch.data[names[idf]]
        volts = names[idf].lower() in _DEFL_V or float(np.nanmax(np.abs(v))) > _DEFL_MAX_M
        d_unit = "V" if volts else "m"
    record = _calibration_record(note, d_unit)
    invols = record["deflection_sensitivity"]
    rows = []
    for i, n in enumerate(names):
        row: dict[str, Any] = {
            "channel": n,
            "unit": ch.data_unit or "",
            "sensitivity": None,
            "sensitivity_unit": "",
            "source": "none",
            "note": "",
        }
        if i == idf:
            row.update(unit=d_unit, role="deflection")
            if invols is not None:
                row.update(
                    sensitivity=invols,
                    sensitivity_unit="m/V",
                    source="InvOLS (wave note)",
                    note="already applied" if d_unit == "m" else "not applied",
                )
        rows.append(row)
    mode = note.get("ImagingMode", "")
    reason = (
        f"{path}: Asylum {mode + ' mode ' if mode else ''}force curve: no amplitude channel; "
        f"channels found: {', '.join(names)} (growth rates and fits need the oscillation "
        "amplitude of a tapping-mode (AC) force curve)"
    )
    header = {"imaging mode": mode} if mode else {}
    header["channels"] = ", ".join(names)
    return {
        "file": str(path),
        "format": READER.name,
        "title": READER.title,
        "n_curves": 1,
        "channels": rows,
        "header": header,
        "metadata": {
            "spring_constant": _num(note, "SpringConstant"),
            "resonance_frequency": _num(note, "DriveFrequency", "ThermalFrequency"),
            "quality_factor": _num(note, "ThermalQ"),
            "piezo_velocity": _num(note, "RetractVelocity", "Velocity"),
            **record,
            "warnings": [],
        },
        "curves": [],
        "usable": False,
        "reason": reason,
        "warnings": [],
    }


@dataclass(frozen=True)
class IbwChannels:
    """The columns of a 2-D Asylum wave as stored, with its note (any imaging mode).

    Attributes
    ----------
    path : str
        The file.
    names : tuple of str
        Column labels, in order.
    data : mapping
        ``{label: values}`` as stored (float64; the wave's data unit, ``Phase`` in degrees).
    data_unit : str
        The wave's data unit (``m`` for Asylum force curves).
    dt : float or None
        Sampling interval [s] from the row scaling, if its unit is ``s``.
    note : mapping
        The wave note ``{key: text}``.
    """

    path: str
    names: tuple[str, ...]
    data: Mapping[str, FloatArray] = field(repr=False)
    data_unit: str
    dt: float | None
    note: Mapping[str, str] = field(repr=False)


def read_ibw_channels(path: str | Path) -> IbwChannels:
    """Every column of an Asylum force-curve ``.ibw`` as stored, any imaging mode (igor2).

    :class:`DataError` for a file that is not a labelled 2-D wave.
    """
    p = Path(path)
    wave = _load_wave(p)
    data = np.asarray(wave["wData"])
    if data.dtype.kind not in "fiu" or data.ndim != 2:
        raise DataError(
            f"{p}: a {data.ndim}-D {data.dtype} wave of shape {data.shape}, "
            "not a force curve (expected a 2-D wave: samples × channels)"
        )
    names = _labels(wave, data.shape[1])
    if not names:
        raise DataError(f"{p}: the columns have no channel labels: not an Asylum force curve")
    hdr = wave.get("wave_header", {})
    try:
        unit = _decode(b"".join(hdr["dataUnits"])).strip("\0")
    except (KeyError, TypeError):
        unit = ""
    try:
        row_unit = _decode(b"".join(hdr["dimUnits"][0])).strip("\0")
        dt: float | None = float(hdr["sfA"][0]) if row_unit == "s" else None
    except (KeyError, TypeError, IndexError, ValueError):
        dt = None
    cols = data.astype(np.float64)
    return IbwChannels(
        path=str(p),
        names=tuple(names),
        data={n: np.ascontiguousarray(cols[:, i]) for i, n in enumerate(names)},
        data_unit=unit,
        dt=dt if dt is not None and dt > 0 else None,
        note=_parse_note(wave.get("note", b"")),
    )


#: bytes covered by the header checksum, per Igor binary wave version (BinHeader + WaveHeader)
_CHECKSUMMED = {1: 8 + 110, 2: 16 + 110, 3: 20 + 110, 5: 64 + 320}


def sniff_ibw(path: str | Path) -> bool:
    """Whether ``path`` starts like an Igor binary wave: a version (1, 2, 3, 5) in either
    byte order and a header whose 16-bit words sum to zero (Igor's checksum)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(400)
    except OSError:
        return False
    if len(head) < 2:
        return False
    for order in ("<", ">"):
        (version,) = struct.unpack(order + "h", head[:2])
        n = _CHECKSUMMED.get(version)
        if n is None or len(head) < n:
            continue
        words = np.frombuffer(head[:n], dtype=order + "i2").astype(np.int64)
        if int(words.sum()) % 0x10000 == 0:
            return True
    return False


@dataclass(frozen=True)
class IgorReader:
    """The Asylum ``.ibw`` reader (the :class:`~tapgrowth.io.reader.Reader` contract)."""

    name: str = "igor"
    title: str = "Asylum Research force curve, Igor binary wave .ibw"
    suffixes: tuple[str, ...] = (".ibw",)
    reads: str = (
        "Amp [m, or V × AmpInvOLS], Phase [deg → rad], Defl, ZSnsr/LVDT/Raw, time; "
        "approach/retract from the note's Indexes"
    )
    extra: str | None = "igor"

    def sniff(self, path: Path) -> bool:
        """An Igor binary wave header (:func:`sniff_ibw`)."""
        return sniff_ibw(path)

    def read(
        self, path: Path, *, sensitivity: float | None = None, invert: bool | None = None
    ) -> CurveSet:
        """:func:`read_ibw`; a ``sensitivity`` [m/V] replaces ``AmpInvOLS`` for an amplitude
        in V, ``invert`` changes its sign."""
        cs = read_ibw(path, apply_amp_invols=sensitivity is None)
        if sensitivity is not None:
            cs = cs.calibrated(sensitivity)
        if invert:
            cs = cs.map(lambda c: c.inverted())
        return cs

    def describe_func(
        self, path: Path, *, sensitivity: float | None = None, invert: bool | None = None
    ) -> dict[str, Any]:
        """What ``inspect`` shows, contact-mode curves included (:func:`describe_ibw`)."""
        return describe_ibw(path, sensitivity=sensitivity, invert=invert)

    def channels(self, path: Path) -> IbwChannels:
        """Every column as stored (:func:`read_ibw_channels`), contact mode included."""
        return read_ibw_channels(path)


READER = IgorReader()
