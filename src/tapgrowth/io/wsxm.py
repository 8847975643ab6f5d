"""WSxM / Nanotec ``.curves`` spectroscopy files (one channel per file).

Layout (read from the files themselves; SciFiReaders' ``WSxMFuncs._wsxm_readcurves`` reads
the same layout and a test compares the two when it is installed):

1. A text header ``WSxM file copyright UAM`` / ``... curves`` / ``Image header size: N``,
   sections ``[Control]``, ``[General Info]``, ... up to ``[Header end]``; N bytes in all.
2. The embedded image: ``Number of rows`` × ``Number of columns`` values of
   ``Image Data Type`` (little-endian).
3. For each curve of the series, a header ``FZ curve file`` / ``Image header size: M`` (M bytes,
   ``Index of this Curve``, ``Number of Curves in this serie``, ``Number of points``,
   ``Number of lines``, ``Conversion Factor 00``, ``Channel is inverted``, ``First Forward``,
   ``Forward/Backward plot total time``), then the lines, each ``Number of points`` pairs
   (x, y) of the image data type.  Line 0 is the forward (approach) sweep when
   ``First Forward: Yes``.  Both lines are stored with x (Z) increasing; the backward
   (retract) line is reversed here into acquisition order.

Values: y = offset + factor × raw, factor negated when the curve header says the channel is
inverted.  The amplitude is a magnitude: an amplitude channel stored negative (its largest
excursion is below zero, as in the dynamic-mode files of a Dulcinea controller: -3.5 V far
from the surface, although the curve headers say ``Channel is inverted: No``; the ``Yes``
of the top header belongs to the embedded image's channel) has its sign inverted, recorded
in the curve's ``metadata.calibration``; ``invert=True/False`` forces it.
The amplitude stays in volts (``amplitude_unit == "V"``) unless a ``sensitivity`` [m/V] is
given.  Time: the total plot time of each sweep spread over its points (Samples/point at the
sampling frequency); the piezo velocity is |ΔZ| / time.

Sibling files of the same measurement (``..._0001_Amplitude.f.curves``,
``..._0001_Normalforce.f.curves``, ``..._0001_Phase.f.curves``) are merged: normal force →
``deflection``, phase → ``phase``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from tapgrowth.errors import DataError
from tapgrowth.io.curves import Curve, CurveMetadata, CurveSet, Segment
from tapgrowth.units import UnitError, scale_to_si

__all__ = ["READER", "is_wsxm", "read_wsxm_channel", "read_wsxm_curves"]

_MAGIC = b"WSxM file copyright UAM"
_DTYPES = {
    "double": "<f8",
    "float": "<f4",
    "float-data": "<f4",
    "short": "<i2",
    "short-data": "<i2",
    "integer": "<i4",
    "integer-data": "<i4",
    "signedinteger": "<i4",
    "unsignedshort": "<u2",
}


def is_wsxm(path: Path) -> bool:
    """Whether the file starts with the WSxM magic line."""
    try:
        with open(path, "rb") as fh:
            return fh.read(len(_MAGIC)) == _MAGIC
    except OSError:
        return False


def _header(buf: bytes, pos: int, src: str) -> tuple[dict[str, str], int]:
    """Parse the header at ``pos``; return ``({'key [Section]': value}, end position)``."""
    head = buf[pos : pos + 200].decode("latin-1")
    m = re.search(r"Image header size:\s*(\d+)", head)
    if not m:
        raise DataError(f"{src}: WSxM header at byte {pos} has no 'Image header size'")
    size = int(m.group(1))
    if pos + size > len(buf):
        raise DataError(f"{src}: truncated WSxM file (header at byte {pos} runs past the end)")
    text = buf[pos : pos + size].decode("latin-1")
    out: dict[str, str] = {}
    section = ""
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            section = s[1:-1]
        elif ":" in s:
            k, _, v = s.partition(":")
            out[f"{k.strip()} [{section}]" if section else k.strip()] = v.strip()
    return out, pos + size


def _get(h: dict[str, str], key: str, default: str | None = None) -> str:
    for k, v in h.items():
        if k == key or k.startswith(key + " ["):
            return v
    if default is None:
        raise KeyError(key)
    return default


def _number_unit(text: str) -> tuple[float, str]:
    parts = text.split()
    return float(parts[0]), (parts[1] if len(parts) > 1 else "")


def _channel_name(h: dict[str, str]) -> tuple[str, str]:
    y_text = _get(h, "Y axis text", "?")
    name = y_text.split("[")[0].strip() or "?"
    unit = _get(h, "Y axis unit", "")
    return name, unit


def read_wsxm_channel(path: str | Path) -> dict[str, Any]:
    """Read one WSxM ``.curves`` file: the top header and each curve's raw lines.

    Returns ``{"header": {...}, "channel": name, "unit": unit, "curves": [{"header": {...},
    "lines": [(x, y), ...], "forward_first": bool}, ...]}`` with x as stored (nm) and y
    converted with the file's factor/offset/inversion (in ``unit``).
    """
    p = Path(path)
    src = str(p)
    buf = p.read_bytes()
    if not buf.startswith(_MAGIC):
        raise DataError(f"{src}: not a WSxM file (no '{_MAGIC.decode()}' line)")
    top, pos = _header(buf, 0, src)
    try:
        dtype = np.dtype(_DTYPES[_get(top, "Image Data Type", "double").lower()])
        rows = int(_get(top, "Number of rows", "0"))
        cols = int(_get(top, "Number of columns", "0"))
    except (KeyError, ValueError) as exc:
        raise DataError(f"{src}: unreadable WSxM image description ({exc})") from None
    if rows < 0 or cols < 0 or rows * cols * dtype.itemsize > len(buf):
        raise DataError(
            f"{src}: image of {rows} rows × {cols} columns does not fit in the file "
            f"({len(buf)} bytes)"
        )
    pos += rows * cols * dtype.itemsize
    curves: list[dict[str, Any]] = []
    channel, unit = "?", ""
    while pos < len(buf) - 16:
        h, pos = _header(buf, pos, src)
        try:
            npts = int(_get(h, "Number of points"))
            nlines = int(_get(h, "Number of lines"))
            index = _get(h, "Index of this Curve", str(len(curves) + 1))
            n_series = int(_get(h, "Number of Curves in this serie", "0"))
            factor, _ = _number_unit(_get(h, "Conversion Factor 00", "1"))
            offset, _ = _number_unit(_get(h, "Conversion Offset 00", "0"))
        except (KeyError, ValueError) as exc:
            raise DataError(f"{src}: curve header at byte {pos} lacks {exc}") from None
        if npts < 1 or nlines < 1:
            raise DataError(
                f"{src}: curve {index}: Number of points {npts}, Number of lines {nlines}: "
                "expected at least 1 each"
            )
        if not (math.isfinite(factor) and factor != 0 and math.isfinite(offset)):
            raise DataError(
                f"{src}: curve {index}: Conversion Factor 00 = {factor:g}, Conversion Offset "
                f"00 = {offset:g}: not a calibration (zero or not finite)"
            )
        if _get(h, "Channel is inverted", "No").lower().startswith("y"):
            factor = -factor
        channel, unit = _channel_name(h)
        nbytes = npts * nlines * 2 * dtype.itemsize
        if pos + nbytes > len(buf):
            raise DataError(f"{src}: truncated WSxM file (curve {index} needs {nbytes} bytes)")
        raw = np.frombuffer(buf, dtype=dtype, count=npts * nlines * 2, offset=pos)
        raw = raw.astype(np.float64).reshape(nlines, npts, 2)
        with np.errstate(invalid="ignore", over="ignore"):  # non-finite: refused by validate
            lines = [(raw[k, :, 0].copy(), offset + factor * raw[k, :, 1]) for k in range(nlines)]
        curves.append(
            {
                "header": h,
                "lines": lines,
                "index": index,
                "forward_first": _get(h, "First Forward", "Yes").lower().startswith("y"),
            }
        )
        pos += nbytes
        if n_series and len(curves) >= n_series:
            break
    if not curves:
        raise DataError(f"{src}: WSxM file with no curve")
    return {"header": top, "channel": channel, "unit": unit, "curves": curves}


def _siblings(p: Path) -> list[Path]:
    m = re.search(r"_\d{4}", p.name)
    if not m:
        return [p]
    stem = p.name[: m.end()]
    others = sorted(
        q
        for q in p.parent.iterdir()
        if q.is_file() and q != p and q.name.startswith(stem) and q.name.endswith(".curves")
    )
    return [p, *others]


def _role(channel: str) -> str | None:
    c = channel.lower().replace(" ", "")
    if c.startswith("amplitude") or c in ("amp", "mag"):
        return "amplitude"
    if c.startswith("phase"):
        return "phase"
    if c.startswith("normalforce") or c.startswith("deflection"):
        return "deflection"
    return None


def _plot_time(h: dict[str, str], key: str) -> float | None:
    try:
        v, u = _number_unit(_get(h, key))
        t = v * scale_to_si(u or "s", "s")
    except (KeyError, ValueError, UnitError):
        return None
    return t if math.isfinite(t) and t > 0 else None  # a time that is no duration: none


def read_wsxm_curves(
    path: str | Path,
    *,
    invert: bool | None = None,
    sensitivity: float | None = None,
    merge_siblings: bool = True,
) -> CurveSet:
    """Read a WSxM ``.curves`` file (and its sibling channels) into a :class:`CurveSet`.

    Parameters
    ----------
    invert : bool, optional
        Change the amplitude's sign; default: when the amplitude is mostly negative.
    sensitivity : float, optional
        Amplitude calibration [m/V]; without it the amplitude stays in V.
    merge_siblings : bool
        Add the normal force / phase channels found in sibling files.
    """
    p = Path(path)
    src = str(p)
    files = _siblings(p) if merge_siblings else [p]
    channels: dict[str, dict[str, Any]] = {}
    found: list[str] = []
    for f in files:
        ch = read_wsxm_channel(f) if f != p else read_wsxm_channel(p)
        found.append(f"{ch['channel']} [{ch['unit']}] ({f.name})")
        role = _role(ch["channel"])
        if role and role not in channels:
            channels[role] = ch
    if "amplitude" not in channels:
        raise DataError(f"{src}: no amplitude channel; channels found: {', '.join(found)}")
    amp = channels["amplitude"]
    top = amp["header"]
    amp_unit = amp["unit"]
    if amp_unit not in ("V", "m", "nm"):
        raise DataError(f"{src}: amplitude unit {amp_unit!r} is neither V nor a length")
    amp_scale = 1.0 if amp_unit == "V" else scale_to_si(amp_unit, "m")
    amp_si = "V" if amp_unit == "V" else "m"

    def num(key: str) -> float | None:
        try:
            return _number_unit(_get(top, key))[0]
        except (KeyError, ValueError):
            return None

    curves: list[Curve] = []
    for n, c in enumerate(amp["curves"]):
        h = c["header"]
        try:
            x_unit = _get(h, "X axis unit", "nm")
            x_scale = scale_to_si(x_unit, "m")
        except UnitError:
            raise DataError(f"{src}: curve {c['index']}: unknown Z unit {x_unit!r}") from None
        kinds = ["approach", "retract"] if c["forward_first"] else ["retract", "approach"]
        times = {
            "approach": _plot_time(h, "Forward plot total time"),
            "retract": _plot_time(h, "Backward plot total time"),
        }
        segs: list[Segment] = []
        for k, (x, y) in enumerate(c["lines"]):
            kind = kinds[k % 2]
            order = slice(None) if kind == "approach" else slice(None, None, -1)
            npts = x.size
            total = times[kind]
            t = None if total is None else np.arange(npts) * (total / npts)
            extra: dict[str, Any] = {}
            for role in ("deflection", "phase"):
                if role in channels and n < len(channels[role]["curves"]):
                    oy = channels[role]["curves"][n]["lines"][k][1]
                    if oy.size == npts:
                        if role == "phase":
                            unit = channels[role]["unit"]
                            try:
                                extra["phase"] = oy[order] * scale_to_si(unit or "rad", "rad")
                            except UnitError:
                                continue
                        else:
                            extra["deflection"] = oy[order]
                            extra["deflection_unit"] = channels[role]["unit"] or "V"
            segs.append(
                Segment(
                    kind=kind,
                    piezo=x[order] * x_scale,
                    amplitude=y[order] * amp_scale,
                    amplitude_unit=amp_si,
                    time=t,
                    **extra,
                )
            )
        velocity = segs[0].velocity()
        set_point = None
        sp_unit = ""
        try:
            set_point, sp_unit = _number_unit(_get(h, "Set Point"))
        except (KeyError, ValueError):
            pass
        md = CurveMetadata(
            source=src,
            format="wsxm",
            piezo_velocity=velocity,
            spring_constant=num("Force constant"),
            resonance_frequency=num("Resonance frequency"),
            quality_factor=num("Quality factor (Q)"),
            set_point=set_point,
            set_point_unit=sp_unit,
            header={**top, **h},
        )
        curve = Curve(index=n, segments=tuple(segs), metadata=md, label=str(c["index"]))
        curve.validate()
        all_amp = np.concatenate([s.amplitude for s in segs])
        flip = invert if invert is not None else bool(-all_amp.min() > all_amp.max())
        if flip:
            curve = curve.inverted()
            if invert is None:
                curve = curve.with_metadata(
                    calibration=(
                        *curve.metadata.calibration[:-1],
                        "sign inverted (amplitude stored negative)",
                    )
                )
        if sensitivity is not None:
            curve = curve.calibrated(sensitivity)
        curves.append(curve)
    return CurveSet(source=src, format="wsxm", curves=tuple(curves), header=top)


# ---------------------------------------------------------------- the reader of the registry


def _read(path: Path, *, sensitivity: float | None = None, invert: bool | None = None) -> CurveSet:
    cs = read_wsxm_curves(path, invert=invert)
    return cs.calibrated(sensitivity) if sensitivity is not None else cs


def _reader() -> Any:
    from tapgrowth.io.registry import FunctionReader

    return FunctionReader(
        name="wsxm",
        title="WSxM / Nanotec .curves spectroscopy",
        suffixes=(".curves", ".cur"),
        reads="amplitude (V, or m with a sensitivity), normal force and phase from sibling "
        "files; approach, retract; every curve of a series",
        extra=None,
        sniff_func=is_wsxm,
        read_func=_read,
    )


#: the registry's reader of this format (:mod:`tapgrowth.io.registry`)
READER = _reader()
