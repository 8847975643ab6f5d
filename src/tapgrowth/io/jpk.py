"""JPK Instruments (Bruker) force files: ``.jpk-force``, ``.jpk-force-map``, ``.jpk-qi-data``,
``.jpk-qi-series`` — a native reader, amplitude and phase included.

No maintained Python library reads the amplitude and phase channels of JPK files
(afmformats keeps force, height and time only), so tapgrowth reads the files itself,
following the layout of the headers exactly; ``tests/io/test_io_jpk.py`` checks it against
afmformats on the channels afmformats reads.  The layout (``docs/formats-jpk.md`` in full):

* **A zip archive.**  ``header.properties`` (the file: ``jpk-data-file``, ``type``, for maps
  the grid ``*.position-pattern.grid.ilength/jlength``); optional
  ``shared-data/header.properties`` (the ``lcd-info.N.*`` channel descriptions and
  ``force-segment-header-info.N.*`` shared by every segment); one curve's segments in
  ``segments/N/`` (a single curve, a QI series) or one per map pixel in
  ``index/K/segments/N/`` with ``index/K/header.properties`` (the pixel's position).
* **A segment**: ``segment-header.properties`` (``force-segment-header.num-points``,
  ``.duration`` [s], ``.settings.style`` — extend, retract, pause, modulation — and
  ``.settings.segment-settings.type``, ``z-start``/``z-end`` [m], ``setpoint``,
  ``time-stamp``; ``channels.list``) and one ``channels/NAME.dat`` per channel: big-endian
  samples in acquisition order.
* **Shared descriptions.**  A key ``HEAD.MEDIATOR.*=N`` (``channel.height.lcd-info.*=1``)
  stands for every shared key ``MEDIATOR.N.REST``, read as ``HEAD.REST``
  (``lcd-info.1.encoder.type`` → ``channel.height.encoder.type``).  Keys the segment header
  states itself win over shared ones.
* **Channel values.**  The ``.dat`` holds raw numbers of the encoder's type
  (``channel.C.data.encoder.type`` or, from the shared data, ``channel.C.encoder.type``:
  ``signedshort``/``unsignedshort``/``signedinteger``/``unsignedinteger``/``signedlong``;
  a ``float-data``/``double-data`` channel has no encoder and holds IEEE floats).  The
  encoder's ``scaling.multiplier``/``offset`` give the base slot (``conversions.base``,
  usually ``volts``): ``v = multiplier·raw + offset``.  Every other calibration slot S is
  defined from its ``base-calibration-slot`` by a linear scaling,
  ``value_S = multiplier_S·value_base + offset_S``, so a slot is reached by walking the
  chain down to the base and applying the steps back up (vDeflection: volts → distance
  [m] (× the sensitivity, m/V) → force [N] (× the spring constant, N/m)).  A channel is
  read in its ``conversions.default`` slot unless asked otherwise.  ``raster-data``
  channels (``time``) have no ``.dat``: the time of a segment is
  ``t_i = i·duration/num-points``.

Mapping to the curve model (:mod:`tapgrowth.io.curves`):

* segments **extend → approach**, **retract → retract**, **pause → pause**,
  **modulation → modulation**, in the file's order, each with its number, style and type
  (``settings.segment-settings.type``: ``constant-force-pause``...) in the segment's
  ``metadata`` (``jpk.segment``, ``jpk.style``, ``jpk.type``) and listed in the curve
  header (``jpk.segments``).  A pause or a modulation is a dwell of the curve model: its x
  axis is time (``t_i = i·duration/num-points``, or the ``time`` channel), its piezo the
  height channel as recorded (held: no straight-line fit), every channel kept; growth
  rates and fits use the extend and retract segments only.  A dwell without a piezo or an
  amplitude channel, or without a duration, is left out of the curve and the header says
  why (``jpk.skipped``).
* **piezo** from ``height`` (the piezo height, default slot ``calibrated``), else the
  measured height channels; where the channel is not strictly monotonic (a quantised or
  noisy sensor) it is replaced by its least-squares straight line against the sample
  index, and ``tapgrowth.piezo`` in the header says so (as the Igor reader does).
* **amplitude** from ``amplitude`` in its default slot: in m when the chain reaches a
  length, else in V.  A ``sensitivity`` [m/V] from the caller replaces the header's:
  the volts slot times it.  **phase** from ``phase``: degrees (``°``/``deg``) → rad.
  **deflection** from ``vDeflection`` (default slot: N, or m, or V).  **time** as above.
* **metadata**: spring constant (vDeflection ``force`` multiplier), deflection sensitivity
  (``distance`` multiplier, header ``jpk.deflection_sensitivity``), amplitude sensitivity,
  set point (extend segment's ``setpoint``, V as stored), piezo velocity
  ``|z-start − z-end| / duration`` of the retract segment (else the extend), date
  (``time-stamp`` of the first segment, header ``jpk.date``), drive frequency and
  amplitude where the header has a ``*.drive-frequency``/``*.drive-amplitude`` key.

A contact-mode file (no ``amplitude`` channel) is read by :func:`open_jpk` (channels,
segments, metadata: what ``inspect`` shows) but refused as a growth curve:
``JPK force file; channels: vDeflection, height, measuredHeight; no amplitude channel``.

Maps are read **lazily**: :func:`open_jpk` reads the zip directory and the file headers;
:meth:`JpkFile.curve_at` decompresses one pixel's members, so a 128 × 128 map is never in
memory whole; batch workers reopen the file through :func:`pixel_curve` (a per-process
cache, as :func:`tapgrowth.io.forcevolume.pixel_curve`).
"""

from __future__ import annotations

import atexit
import math
import os
import re
import struct
import zipfile
import zlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.errors import DataError, ParameterError
from tapgrowth.io.curves import Curve, CurveMetadata, CurveSet, Segment

__all__ = [
    "ENCODERS",
    "PIEZO_CHANNELS",
    "READER",
    "SUFFIXES",
    "ChannelConversion",
    "JpkFile",
    "JpkPixelRef",
    "JpkReader",
    "JpkSegment",
    "expand_shared",
    "open_jpk",
    "open_map",
    "parse_properties",
    "pixel_curve",
    "pixel_refs",
    "read_jpk",
    "read_pixel",
    "resolve_conversion",
    "shared_index",
]

FloatArray = NDArray[np.float64]

SUFFIXES = (".jpk-force", ".jpk-force-map", ".jpk-qi-data", ".jpk-qi-series")

#: encoder type -> numpy dtype of the raw ``.dat`` samples (big-endian)
ENCODERS = {
    "signedshort": ">i2",
    "unsignedshort": ">u2",
    "signedinteger": ">i4",
    "unsignedinteger": ">u4",
    "signedlong": ">i8",
    "unsignedlong": ">u8",
    "float": ">f4",
    "double": ">f8",
}
#: data type (``channel.C.data.type`` or shared ``lcd-info.N.type``) -> dtype when no
#: encoder says it (floats); integer types need an encoder for their scaling
_FLOAT_TYPES = {"float": ">f4", "float-data": ">f4", "double": ">f8", "double-data": ">f8"}
_INTEGER_TYPES = {
    "short",
    "short-data",
    "integer",
    "integer-data",
    "long",
    "long-data",
    "memory-integer-data",
}
_RASTER_TYPES = {"raster-data"}

#: channel names tried for the piezo displacement, in order
PIEZO_CHANNELS = (
    "height",
    "head-height",
    "measuredHeight",
    "capacitiveSensorHeight",
    "strainGaugeHeight",
)
_DEFLECTION = "vDeflection"
_AMPLITUDE = "amplitude"
_PHASE = "phase"
_KINDS = {"extend": "approach", "retract": "retract"}
#: segment styles kept as dwells of the curve model (x axis time), style -> kind
_DWELLS = {"pause": "pause", "modulation": "modulation"}
_LENGTH_UNITS = {"m": 1.0}
_DEGREE_UNITS = {"°", "deg", "degree", "degrees"}
_MAX_CHAIN = 64

_FILE_TITLES = {
    "spm-forcefile": "JPK force file",
    "spm-force-scan-map-file": "JPK force map",
    "spm-quantitative-image-series-file": "JPK QI series",
    "spm-quantitative-image-data-file": "JPK QI data",
}
_TYPE_TITLES = {
    "force-scan-series": "JPK force file",
    "force-scan-map": "JPK force map",
    "quantitative-imaging-series": "JPK QI series",
    "quantitative-imaging-map": "JPK QI data",
}
_SERIES_PREFIXES = (
    "force-scan-series",
    "force-scan-map",
    "quantitative-imaging-series",
    "quantitative-imaging-map",
)


# ---------------------------------------------------------------- .properties


def _unescape(text: str, source: str) -> str:
    """Java .properties escapes: ``\\t \\n \\r \\f``, ``\\uXXXX``, ``\\c`` → ``c``."""
    if "\\" not in text:
        return text
    out: list[str] = []
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch != "\\":
            out.append(ch)
            i += 1
            continue
        if i + 1 >= n:  # a lone trailing backslash (continuations are already joined)
            i += 1
            continue
        nxt = text[i + 1]
        if nxt == "u":
            hexd = text[i + 2 : i + 6]
            if len(hexd) != 4 or any(c not in "0123456789abcdefABCDEF" for c in hexd):
                raise DataError(f"{source}: malformed \\uXXXX escape {text[i : i + 6]!r}")
            out.append(chr(int(hexd, 16)))
            i += 6
            continue
        out.append({"t": "\t", "n": "\n", "r": "\r", "f": "\f"}.get(nxt, nxt))
        i += 2
    return "".join(out)


def _logical_lines(text: str) -> Iterator[str]:
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    i = 0
    while i < len(lines):
        line = lines[i].lstrip(" \t\f")
        i += 1
        if not line or line[0] in "#!":
            continue
        while True:
            trailing = len(line) - len(line.rstrip("\\"))
            if trailing % 2 == 0 or i >= len(lines):
                if trailing % 2:
                    line = line[:-1]
                break
            line = line[:-1] + lines[i].lstrip(" \t\f")
            i += 1
        yield line


def parse_properties(data: bytes | str, source: str = "") -> dict[str, str]:
    """The ``{key: value}`` of a Java ``.properties`` text (JPK headers), later keys winning.

    The grammar is ``java.util.Properties.load``: ISO-8859-1 text; ``#``/``!`` comment lines;
    a key ends at the first unescaped ``=``, ``:`` or blank; a line ending in an odd number
    of backslashes continues on the next; escapes ``\\t \\n \\r \\f \\uXXXX`` and ``\\c``
    (any other character stands for itself).  :class:`DataError` for a malformed ``\\u``
    escape, the only text it cannot read.
    """
    text = data.decode("latin-1") if isinstance(data, bytes | bytearray) else str(data)
    out: dict[str, str] = {}
    for line in _logical_lines(text):
        if "\\" not in line:  # no escape: the same grammar, a much cheaper pattern
            m = _PLAIN_KEY_RE.match(line)
            assert m is not None
            out[m.group(1)] = line[m.end() :]
            continue
        m = _KEY_RE.match(line)
        assert m is not None  # the pattern matches any line (possibly empty)
        key, rest = m.group(1), line[m.end() :]
        out[_unescape(key, source)] = _unescape(rest, source)
    return out


#: a key (up to the first unescaped ``=``, ``:`` or blank), then blanks, at most one ``=``
#: or ``:``, and blanks (``java.util.Properties.load``)
_KEY_RE = re.compile(r"((?:\\.?|[^\\=: \t\f])*)[ \t\f]*[=:]?[ \t\f]*")
#: the same for a line without a backslash (nothing to unescape)
_PLAIN_KEY_RE = re.compile(r"([^=: \t\f]*)[ \t\f]*[=:]?[ \t\f]*")


def shared_index(shared: Mapping[str, str]) -> dict[str, list[tuple[str, str]]]:
    """``{"MEDIATOR.N.": [(REST, value), ...]}`` of a shared header (for :func:`expand_shared`)."""
    index: dict[str, list[tuple[str, str]]] = {}
    for k, v in shared.items():
        parts = k.split(".", 2)
        if len(parts) == 3:
            index.setdefault(f"{parts[0]}.{parts[1]}.", []).append((parts[2], v))
    return index


def expand_shared(
    props: Mapping[str, str],
    shared: Mapping[str, str],
    source: str = "",
    *,
    index: Mapping[str, Sequence[tuple[str, str]]] | None = None,
) -> dict[str, str]:
    """Replace every ``HEAD.MEDIATOR.*=N`` key by the shared ``MEDIATOR.N.REST`` as ``HEAD.REST``.

    ``channel.height.lcd-info.*=1`` brings ``lcd-info.1.encoder.type`` in as
    ``channel.height.encoder.type``.  Keys already in ``props`` win.  :class:`DataError`
    when the shared header has no entry ``MEDIATOR.N``.  ``index``: :func:`shared_index` of
    ``shared``, computed once per file (faster).
    """
    if index is None:
        index = shared_index(shared)
    out = dict(props)
    for key, value in props.items():
        if not key.endswith(".*"):
            continue
        head, _, mediator = key[:-2].rpartition(".")
        n = value.strip()
        if not head or not mediator:
            continue
        pre = f"{mediator}.{n}."
        if "." in n:  # the index splits keys at their first two dots only
            entries = [(k2[len(pre) :], v2) for k2, v2 in shared.items() if k2.startswith(pre)]
        else:
            entries = list(index.get(pre, ()))
        for rest, v2 in entries or ():
            out.setdefault(f"{head}.{rest}", v2)
        if not entries:
            raise DataError(
                f"{source}: {key}={n} refers to {mediator}.{n}, which "
                "shared-data/header.properties does not define"
            )
    return out


# ---------------------------------------------------------------- conversion chains


def _float(props: Mapping[str, str], key: str, source: str) -> float:
    if key not in props:
        raise DataError(f"{source}: header has no {key}")
    try:
        v = float(props[key])
    except ValueError:
        raise DataError(f"{source}: {key}={props[key]!r} is not a number") from None
    if not math.isfinite(v):
        raise DataError(f"{source}: {key}={props[key]} is not a finite number")
    return v


@dataclass(frozen=True)
class ChannelConversion:
    """How the raw samples of one channel become values in one calibration slot.

    Attributes
    ----------
    channel : str
        Channel name (``vDeflection``, ``amplitude``...).
    slot : str
        The calibration slot reached (``force``, ``distance``, ``volts``...).
    unit : str
        Unit of the values in that slot (as the header writes it: ``N``, ``m``, ``V``, ``°``).
    dtype : str or None
        numpy dtype of the raw samples (big-endian); None for a raster channel (no data).
    encoder : tuple of float
        (multiplier, offset) of the encoder: raw → base slot [unit of the base].
    base : str
        The base slot (``conversions.base``).
    base_unit : str
        Unit of the base slot.
    chain : tuple of (str, float, float)
        ``(slot, multiplier, offset)`` applied in order from the base up to ``slot``.
    file : str
        The ``.dat`` member, relative to the segment folder.
    num_points : int or None
        Samples the header announces.
    """

    channel: str
    slot: str
    unit: str
    dtype: str | None
    encoder: tuple[float, float]
    base: str
    base_unit: str
    chain: tuple[tuple[str, float, float], ...]
    file: str
    num_points: int | None

    @property
    def multiplier(self) -> float:
        """Product of every multiplier from the raw samples to the slot [unit per raw]."""
        m = self.encoder[0]
        for _s, mm, _o in self.chain:
            m *= mm
        return m

    def slot_multiplier(self, slot: str) -> float | None:
        """The multiplier of one step of the chain (``distance``: the sensitivity)."""
        for s, m, _o in self.chain:
            if s == slot:
                return m
        return None

    def apply(self, raw: NDArray[Any]) -> FloatArray:
        """Raw samples → values in ``slot`` (encoder, then each step of the chain)."""
        v = np.asarray(raw, dtype=np.float64) * self.encoder[0] + self.encoder[1]
        for _s, m, o in self.chain:
            v = v * m + o
        return np.asarray(v, dtype=np.float64)


def resolve_conversion(
    props: Mapping[str, str], channel: str, slot: str | None = None, source: str = ""
) -> ChannelConversion:
    """The :class:`ChannelConversion` of ``channel`` to ``slot`` (default: the header's).

    ``props`` are a segment's headers with the shared keys expanded (:func:`expand_shared`).
    :class:`DataError` for anything the headers do not define: no encoder for an integer
    channel, an unknown encoder, a slot that is not defined, a chain that loops or does not
    reach the base, a scaling that is not linear, a multiplier that is not a finite number.
    """
    c = f"channel.{channel}."
    where = f"{source}: channel {channel}"
    dtype_key = next((k for k in (c + "data.type", c + "type") if k in props), None)
    data_type = props[dtype_key].strip() if dtype_key else ""
    enc_pre = next((p for p in (c + "data.encoder.", c + "encoder.") if p + "type" in props), None)
    file = props.get(c + "data.file.name", f"channels/{channel}.dat")
    npts: int | None = None
    for k in (c + "data.num-points", "force-segment-header.num-points"):
        if k in props:
            try:
                npts = int(float(props[k]))
            except (ValueError, OverflowError):
                raise DataError(f"{where}: {k}={props[k]!r} is not a number of points") from None
            if npts < 0:
                raise DataError(f"{where}: {k}={props[k]} is negative")
            break
    if data_type in _RASTER_TYPES:
        dtype: str | None = None
        encoder = (1.0, 0.0)
        base_unit = props.get(c + "unit.unit", "")
    elif enc_pre is not None:
        etype = props[enc_pre + "type"].strip()
        if etype not in ENCODERS:
            raise DataError(
                f"{where}: unknown data encoder {etype!r} (known: {', '.join(ENCODERS)})"
            )
        dtype = ENCODERS[etype]
        stype = props.get(enc_pre + "scaling.type", "linear").strip()
        style = props.get(enc_pre + "scaling.style", "offsetmultiplier").strip()
        if stype != "linear" or style != "offsetmultiplier":
            raise DataError(
                f"{where}: encoder scaling {stype}/{style} is not supported "
                "(only linear offsetmultiplier)"
            )
        encoder = (
            _float(props, enc_pre + "scaling.multiplier", where),
            _float(props, enc_pre + "scaling.offset", where),
        )
        base_unit = props.get(enc_pre + "scaling.unit.unit", props.get(c + "unit.unit", ""))
    elif data_type in _FLOAT_TYPES:
        dtype = _FLOAT_TYPES[data_type]
        encoder = (1.0, 0.0)
        base_unit = props.get(c + "unit.unit", "")
    elif data_type in _INTEGER_TYPES:
        raise DataError(f"{where}: {data_type} data without an encoder (no scaling to volts)")
    elif data_type:
        raise DataError(
            f"{where}: unknown data type {data_type!r} "
            f"(known: {', '.join(sorted(_INTEGER_TYPES | set(_FLOAT_TYPES) | _RASTER_TYPES))})"
        )
    else:
        raise DataError(f"{where}: the header defines neither a data type nor an encoder")

    cs = c + "conversion-set."
    base = props.get(cs + "conversions.base", "").strip()
    target = (slot or props.get(cs + "conversions.default", base)).strip()
    if not base:
        if target and slot is not None:
            raise DataError(f"{where}: no conversions.base, cannot reach slot {target!r}")
        base = target = target or "raw"
    steps: list[tuple[str, float, float]] = []
    unit = base_unit
    cur = target
    seen: list[str] = []
    while cur != base:
        if cur in seen or len(seen) >= _MAX_CHAIN:
            chain = " → ".join([*seen, cur])
            raise DataError(f"{where}: calibration slots loop ({chain})")
        seen.append(cur)
        pre = f"{cs}conversion.{cur}."
        if props.get(pre + "defined", "true").strip() == "false":
            raise DataError(f"{where}: calibration slot {cur!r} is not defined in the header")
        if pre + "base-calibration-slot" not in props:
            raise DataError(
                f"{where}: calibration slot {cur!r} has no base-calibration-slot "
                f"(the chain does not reach the base {base!r})"
            )
        stype = props.get(pre + "scaling.type", "linear").strip()
        style = props.get(pre + "scaling.style", "offsetmultiplier").strip()
        if stype != "linear" or style != "offsetmultiplier":
            raise DataError(
                f"{where}: slot {cur!r} scaling {stype}/{style} is not supported "
                "(only linear offsetmultiplier)"
            )
        m = _float(props, pre + "scaling.multiplier", where)
        o = _float(props, pre + "scaling.offset", where)
        if cur == target:
            unit = props.get(pre + "scaling.unit.unit", props.get(pre + "scaling.unit", ""))
        steps.append((cur, m, o))
        cur = props[pre + "base-calibration-slot"].strip()
    return ChannelConversion(
        channel=channel,
        slot=target,
        unit=unit.strip(),
        dtype=dtype,
        encoder=encoder,
        base=base,
        base_unit=base_unit.strip(),
        chain=tuple(reversed(steps)),
        file=file,
        num_points=npts,
    )


# ---------------------------------------------------------------- the archive


@dataclass(frozen=True)
class JpkSegment:
    """One segment of a JPK curve, as the header describes it.

    Attributes
    ----------
    number : int
        N of ``segments/N``.
    style : str
        ``extend``, ``retract``, ``pause`` or ``modulation`` (``settings.style``).
    type : str
        ``settings.segment-settings.type`` (``z-extend-force``, ``constant-height-pause``...).
    kind : str or None
        Curve-model sweep kind: ``approach`` (extend), ``retract``; None for a segment that
        is not a sweep (pause, modulation: see :attr:`curve_kind`).
    n_points : int
        Samples (``num-points``).
    duration : float or None
        Duration [s].
    channels : tuple of str
        Channels recorded (``channels.list``).
    header : mapping
        The segment's headers (file, pixel, segment; shared keys expanded).
    own_header : mapping
        What the pixel's and the segment's own ``.properties`` say (not the file header,
        shared keys not expanded): what a curve's ``metadata.header`` keeps.
    """

    number: int
    style: str
    type: str
    kind: str | None
    n_points: int
    duration: float | None
    channels: tuple[str, ...]
    header: Mapping[str, str] = field(repr=False)
    own_header: Mapping[str, str] = field(repr=False, default_factory=dict)

    @property
    def curve_kind(self) -> str | None:
        """The kind of the segment in the curve model: a sweep's :attr:`kind`, ``pause`` or
        ``modulation`` for a dwell, None for a style the model does not know."""
        return self.kind or _DWELLS.get(self.style)

    def segment_metadata(self) -> dict[str, str]:
        """``{jpk.segment, jpk.style, jpk.type}``: what a curve segment keeps of the file's."""
        return {"jpk.segment": str(self.number), "jpk.style": self.style, "jpk.type": self.type}


def _number(props: Mapping[str, str], *keys: str) -> float | None:
    for k in keys:
        if k in props:
            try:
                v = float(props[k])
            except ValueError:
                continue
            if math.isfinite(v):
                return v
    return None


def _straight(y: FloatArray) -> FloatArray:
    """Least-squares straight line of ``y`` against the sample index."""
    i = np.arange(y.size, dtype=np.float64)
    slope, intercept = np.polyfit(i, y, 1)
    return np.asarray(intercept + slope * i, dtype=np.float64)


def _monotonic(y: FloatArray) -> bool:
    d = np.diff(y)
    return bool(np.all(d > 0) or np.all(d < 0))


_SEG_RE = re.compile(r"^(?:index/(\d+)/)?segments/(\d+)/")
_SEG_HEADER_RE = re.compile(rb"^(?:index/\d+/)?segments/\d+/segment-header\.properties$")


class _Archive:
    """A zip archive read through a compact index of its central directory.

    :class:`zipfile.ZipFile` keeps a :class:`zipfile.ZipInfo` object per member: a 128 × 128
    JPK map has 17 members per pixel (278 000), and those objects took most of the 180 MB
    that ``benchmarks/bench_jpk.py`` measured with the map open.  Here the directory is
    parsed once, in 1 MiB chunks (PKWARE APPNOTE 6.3.x: the end-of-central-directory record,
    its zip64 locator and record, 46-byte central headers, the zip64 extra field 0x0001 for
    32-bit fields that overflow), into one name → row dict of the file members (directory
    entries, which hold nothing, are left out) and numpy columns (local-header offset,
    compressed and uncompressed size, method, CRC-32).  A member is read on demand with
    ``os.pread`` (no file pages kept resident, unlike a memory map of the whole archive):
    stored as is, deflated inflated; both checked against the directory's CRC-32 and size,
    like zipfile.
    """

    _CHUNK = 1 << 20

    def __init__(self, path: str) -> None:
        self._fd: int | None = os.open(path, os.O_RDONLY | getattr(os, "O_BINARY", 0))
        try:
            self._size = os.fstat(self._fd).st_size
            if self._size < 22:
                raise zipfile.BadZipFile("File is not a zip file")
            self._index()
        except BaseException:
            self.close()
            raise

    def _pread(self, n: int, offset: int) -> bytes:
        assert self._fd is not None
        return os.pread(self._fd, n, offset)

    def _index(self) -> None:
        tail_at = max(0, self._size - (22 + 65535))
        tail = self._pread(self._size - tail_at, tail_at)
        e = tail.rfind(b"PK\x05\x06")
        if e < 0 or e + 22 > len(tail):
            raise zipfile.BadZipFile("File is not a zip file")
        count, cd_size, cd_off = struct.unpack_from("<HII", tail, e + 10)
        loc = tail_at + e - 20
        if loc >= 0 and self._pread(4, loc) == b"PK\x06\x07":  # zip64
            (rec,) = struct.unpack_from("<Q", self._pread(16, loc), 8)
            rec_b = self._pread(56, rec)
            if rec_b[:4] != b"PK\x06\x06" or len(rec_b) < 56:
                raise zipfile.BadZipFile("zip64 end of central directory record not found")
            count, cd_size, cd_off = struct.unpack_from("<QQQ", rec_b, 32)
        if cd_off + cd_size > self._size or count > cd_size // 46 + 1:
            raise zipfile.BadZipFile("Truncated central directory")
        offset = np.empty(count, np.int64)
        csize = np.empty(count, np.int64)
        usize = np.empty(count, np.int64)
        method = np.empty(count, np.int32)
        crc = np.empty(count, np.uint32)
        names: dict[str, int] = {}
        header = struct.Struct("<4s4xHH4xIIIHHH8xI")
        buf, base, end = b"", cd_off, cd_off + cd_size  # buf holds [base, base + len(buf))
        pos = cd_off
        j = 0
        for _ in range(count):
            if pos + 46 > end:
                raise zipfile.BadZipFile("Truncated central directory")
            if pos + 46 > base + len(buf):
                buf, base = buf[pos - base :] + self._pread(self._CHUNK, base + len(buf)), pos
            sig, flags, meth, cr, cs, us, nlen, xlen, clen, off = header.unpack_from(
                buf, pos - base
            )
            if sig != b"PK\x01\x02":
                raise zipfile.BadZipFile("Bad magic number for central directory")
            n_all = 46 + nlen + xlen + clen
            if pos + n_all > end:
                raise zipfile.BadZipFile("Truncated central directory")
            while pos + n_all > base + len(buf):
                buf, base = buf[pos - base :] + self._pread(self._CHUNK, base + len(buf)), pos
            at = pos - base
            name_b = buf[at + 46 : at + 46 + nlen]
            pos += n_all
            if name_b.endswith(b"/") and us == 0:
                continue  # a directory entry
            if 0xFFFFFFFF in (cs, us, off):  # zip64 extra field 0x0001: the full values
                x, xend = at + 46 + nlen, at + 46 + nlen + xlen
                while x + 4 <= xend:
                    tag, ln = struct.unpack_from("<HH", buf, x)
                    if tag == 1:
                        vals = iter(struct.unpack_from(f"<{ln // 8}Q", buf, x + 4))
                        us = next(vals) if us == 0xFFFFFFFF else us
                        cs = next(vals) if cs == 0xFFFFFFFF else cs
                        off = next(vals) if off == 0xFFFFFFFF else off
                        break
                    x += 4 + ln
            names[name_b.decode("utf-8" if flags & 0x800 else "cp437", "replace")] = j
            offset[j], csize[j], usize[j] = off, cs, us
            method[j] = -1 if flags & 0x1 else meth  # encrypted: unreadable
            crc[j] = cr
            j += 1
        self.names = names
        self._offset, self._csize, self._usize = offset[:j], csize[:j], usize[:j]
        self._method, self._crc = method[:j], crc[:j]

    def namelist(self) -> list[str]:
        """Member names, in directory order."""
        return list(self.names)

    def sizes(self, name: str) -> tuple[int, int, int] | None:
        """``(compressed size, uncompressed size, method)`` of ``name``, None if absent."""
        i = self.names.get(name)
        if i is None:
            return None
        return int(self._csize[i]), int(self._usize[i]), int(self._method[i])

    def read(self, name: str) -> bytes:
        """Member ``name``'s bytes (KeyError if absent; BadZipFile/zlib.error if damaged)."""
        i = self.names[name]
        off, cs, us = int(self._offset[i]), int(self._csize[i]), int(self._usize[i])
        meth = int(self._method[i])
        local = self._pread(30, off)
        if len(local) < 30 or local[:4] != b"PK\x03\x04":
            raise zipfile.BadZipFile(f"Bad magic number for file header of {name}")
        nlen, xlen = struct.unpack_from("<HH", local, 26)
        start = off + 30 + nlen + xlen
        if start + cs > self._size:
            raise EOFError(f"{name}: {cs} compressed bytes beyond the end of the file")
        if meth == zipfile.ZIP_STORED:
            if cs != us:
                raise zipfile.BadZipFile(f"stored member {name}: sizes {cs} and {us} differ")
            data = self._pread(cs, start)
        elif meth == zipfile.ZIP_DEFLATED:
            d = zlib.decompressobj(-15)
            data = d.decompress(self._pread(cs, start), us)
            if len(data) != us or d.unconsumed_tail:
                raise zipfile.BadZipFile(f"{name}: inflates to more or fewer than {us} bytes")
        elif meth < 0:
            raise RuntimeError(f"{name} is encrypted")
        else:
            raise NotImplementedError(f"compression method {meth} of {name}")
        if zlib.crc32(data) != int(self._crc[i]):
            raise zipfile.BadZipFile(f"Bad CRC-32 for file {name}")
        return data

    def close(self) -> None:
        """Close the file (idempotent)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


class JpkFile:
    """An opened JPK archive: headers read, channels read on demand; a context manager.

    Attributes
    ----------
    path : str
        The file.
    title : str
        ``JPK force file``, ``JPK force map``, ``JPK QI series`` or ``JPK QI data``.
    indexes : tuple of int
        The curves present (K of ``index/K``; ``(0,)`` for a single curve), in order.
    shape : tuple of int
        (ny, nx) of a map's grid (``jlength``, ``ilength``); (1, n) for a single curve.
    x, y : ndarray or None
        Pixel centres [m] of a map's grid (``xcenter``, ``ulength``...), else None.
    header : dict
        ``header.properties``.
    shared : dict
        ``shared-data/header.properties`` (empty without it).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        sensitivity: float | None = None,
        invert: bool | None = None,
        piezo: str = "auto",
    ) -> None:
        p = Path(path)
        self.path = str(p)
        if piezo not in ("auto", "sensor", "fit"):
            raise ParameterError(f"piezo={piezo!r}: expected 'auto', 'sensor' or 'fit'")
        if sensitivity is not None and not (math.isfinite(sensitivity) and sensitivity > 0):
            raise ParameterError(f"sensitivity = {sensitivity!r} m/V: must be a number > 0")
        self._sensitivity = sensitivity
        self._invert = bool(invert)
        self._piezo = piezo
        if p.is_dir():
            raise DataError(f"{p}: is a directory, not a data file")
        if not p.exists():
            raise DataError(f"{p}: no such file")
        self._size = p.stat().st_size
        if self._size == 0:
            raise DataError(f"{p}: empty file (0 bytes), not a JPK force file")
        try:
            self._zip: _Archive | None = _Archive(str(p))
        except (zipfile.BadZipFile, OSError, EOFError, ValueError, struct.error) as exc:
            why = " ".join(str(exc).split())
            if _first_member_header(p) is not None:
                raise DataError(
                    f"{p}: truncated JPK file ({self._size} bytes): its first members are JPK "
                    f"force data but it is not a readable zip archive ({why})"
                ) from None
            raise DataError(
                f"{p}: not a readable zip archive, so not a JPK force file "
                f"(truncated or damaged: {why})"
            ) from None
        try:
            self._setup()
        except BaseException:
            self.close()
            raise

    # -- zip members

    def _member(self, name: str) -> bytes:
        if self._zip is None:
            raise DataError(f"{self.path}: the JPK file is closed")
        try:
            return self._zip.read(name)
        except KeyError:
            raise DataError(f"{self.path}: member {name} is missing from the archive") from None
        except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, struct.error) as exc:
            why = " ".join(str(exc).split()) or type(exc).__name__
            raise DataError(
                f"{self.path}: member {name} cannot be read (truncated or damaged: {why})"
            ) from None
        except (NotImplementedError, RuntimeError) as exc:  # unsupported compression, encrypted
            raise DataError(f"{self.path}: member {name} cannot be read ({exc})") from None

    def _props(self, name: str) -> dict[str, str]:
        return parse_properties(self._member(name), f"{self.path}: {name}")

    def _setup(self) -> None:
        assert self._zip is not None
        names = self._zip.namelist()
        self._names = self._zip.names
        if "header.properties" not in self._names:
            raise DataError(f"{self.path}: a zip archive without header.properties: not JPK")
        self.header = self._props("header.properties")
        kind = self.header.get("jpk-data-file", "").strip()
        ftype = self.header.get("type", "").strip()
        title = _FILE_TITLES.get(kind) or _TYPE_TITLES.get(ftype)
        if title is None:
            raise DataError(
                f"{self.path}: header.properties names no JPK force data "
                f"(jpk-data-file={kind or '?'}, type={ftype or '?'})"
            )
        self.title = title
        self.shared = (
            self._props("shared-data/header.properties")
            if "shared-data/header.properties" in self._names
            else {}
        )
        self._shared_index = shared_index(self.shared)
        segs: dict[int, set[int]] = {}
        for n in names:
            m = _SEG_RE.match(n)
            if m:
                k = int(m.group(1)) if m.group(1) is not None else -1
                segs.setdefault(k, set()).add(int(m.group(2)))
        self._indexed = any(k >= 0 for k in segs)
        if self._indexed:
            segs.pop(-1, None)
        if not segs:
            raise DataError(f"{self.path}: {self.title} without any segments/N/ folder")
        self._segments = {k: tuple(sorted(v)) for k, v in segs.items()}
        self.indexes = tuple(sorted(segs)) if self._indexed else (0,)
        if not self._indexed:
            self._segments = {0: self._segments[-1]}
        self._k_of = {index: k for k, index in enumerate(self.indexes)}
        nx = ny = None
        grid = ""
        for pre in _SERIES_PREFIXES:
            ilen = _number(self.header, f"{pre}.position-pattern.grid.ilength")
            jlen = _number(self.header, f"{pre}.position-pattern.grid.jlength")
            if ilen and jlen and ilen >= 1 and jlen >= 1:
                nx, ny = int(ilen), int(jlen)
                grid = f"{pre}.position-pattern.grid."
                break
        self.x: FloatArray | None = None
        self.y: FloatArray | None = None
        if self._indexed and nx is not None and ny is not None and nx * ny >= len(self.indexes):
            self.shape = (ny, nx)
            # pixel centres [m]: centre − length/2 + (i + 1/2)·length/n along each axis
            xc, yc = _number(self.header, grid + "xcenter"), _number(self.header, grid + "ycenter")
            ul, vl = _number(self.header, grid + "ulength"), _number(self.header, grid + "vlength")
            unit = self.header.get(grid + "unit.unit", "m").strip()
            if None not in (xc, yc, ul, vl) and unit == "m":
                assert xc is not None and yc is not None and ul is not None and vl is not None
                self.x = np.asarray(xc - ul / 2 + (np.arange(nx) + 0.5) * (ul / nx), np.float64)
                self.y = np.asarray(yc - vl / 2 + (np.arange(ny) + 0.5) * (vl / ny), np.float64)
        else:
            self.shape = (1, len(self.indexes))
        self._position_cache: dict[int, int] = {}
        self._back_and_forth = any(
            self.header.get(f"{pre}.position-pattern.back-and-forth", "").strip() == "true"
            for pre in _SERIES_PREFIXES
        )

    def close(self) -> None:
        """Close the archive (idempotent)."""
        if self._zip is not None:
            self._zip.close()
            self._zip = None

    def __enter__(self) -> JpkFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __len__(self) -> int:
        return len(self.indexes)

    @property
    def is_map(self) -> bool:
        """Whether the curves are pixels of a map (``index/K/`` folders)."""
        return self._indexed

    # -- headers

    def _prefix(self, index: int) -> str:
        return f"index/{index}/" if self._indexed else ""

    def _index_header(self, index: int) -> dict[str, str]:
        if not self._indexed:
            return {}
        name = f"index/{index}/header.properties"
        return self._props(name) if name in self._names else {}

    def _member_bytes(self, name: str) -> int:
        """The most bytes member ``name`` can decompress to (0 if absent): its declared size,
        bounded by what its stored bytes can hold (stored: as many; deflate: at most 1032
        times as many, the format's largest ratio — a 258-byte match per 2-bit code, zlib's
        technical notes, M. Adler) and the archive's size on disk."""
        assert self._zip is not None
        sizes = self._zip.sizes(name)
        if sizes is None:
            return 0
        csize, usize, method = sizes
        ratio = 1 if method == zipfile.ZIP_STORED else 1032
        return max(0, min(usize, ratio * min(csize, self._size) + 64))

    def _sample_bound(
        self, index: int, number: int, props: Mapping[str, str], channels: Sequence[str]
    ) -> int:
        """The most samples a channel of segment ``number`` can hold: the largest of its
        channels' data members in bytes (a sample takes at least one byte).  Every header
        count that sizes an array is checked against it before anything is allocated."""
        folder = f"{self._prefix(index)}segments/{number}/"
        return max(
            (
                self._member_bytes(
                    folder + props.get(f"channel.{c}.data.file.name", f"channels/{c}.dat")
                )
                for c in channels
            ),
            default=0,
        )

    def segments(self, index: int = 0) -> list[JpkSegment]:
        """The segments of curve ``index`` (every style), headers read, no channel data."""
        if index not in self._segments:
            raise DataError(f"{self.path}: no curve index {index} (present: {self._span()})")
        own = self._index_header(index)
        base = {**self.header, **own}
        out = []
        for n in self._segments[index]:
            name = f"{self._prefix(index)}segments/{n}/segment-header.properties"
            if name not in self._names:
                raise DataError(f"{self.path}: member {name} is missing from the archive")
            seg = self._props(name)
            props = expand_shared(
                {**base, **seg}, self.shared, f"{self.path}: {name}", index=self._shared_index
            )
            style = props.get(
                "force-segment-header.settings.style",
                props.get("force-segment-header.settings.segment-settings.style", ""),
            ).strip()
            stype = props.get("force-segment-header.settings.segment-settings.type", "").strip()
            npts = _number(props, "force-segment-header.num-points")
            chans = tuple(props.get("channels.list", "").split())
            if npts is not None and math.isfinite(npts) and npts >= 0:
                bound = self._sample_bound(index, n, props, chans)
                if npts > bound:
                    raise DataError(
                        f"{self.path}: {name}: force-segment-header.num-points="
                        f"{props['force-segment-header.num-points'].strip()} is more samples "
                        f"than the segment's channel data can hold (at most {bound})"
                    )
            out.append(
                JpkSegment(
                    number=n,
                    style=style or "unknown",
                    type=stype,
                    kind=_KINDS.get(style),
                    n_points=int(npts) if npts is not None and npts >= 0 else -1,
                    duration=_number(
                        props,
                        "force-segment-header.duration",
                        "force-segment-header.settings.segment-settings.duration",
                    ),
                    channels=chans,
                    header=props,
                    own_header={**own, **seg},
                )
            )
        return out

    def _span(self) -> str:
        ks = self.indexes
        return f"{ks[0]}..{ks[-1]}" if len(ks) > 3 else ", ".join(map(str, ks))

    def channel(
        self, index: int, segment: JpkSegment, name: str, slot: str | None = None
    ) -> tuple[FloatArray, str, ChannelConversion]:
        """The values of channel ``name`` of one segment in ``slot`` (default: the header's):
        ``(values, unit, conversion)``; the raw ``.dat`` is checked against the header."""
        where = f"{self.path}: segment {segment.number} ({segment.style})"
        if name not in segment.channels:
            raise DataError(
                f"{where}: no channel {name!r} (channels: {', '.join(segment.channels)})"
            )
        conv = resolve_conversion(segment.header, name, slot, where)
        n = conv.num_points if conv.num_points is not None else segment.n_points
        if conv.dtype is None:  # raster channel (time): from the duration
            if segment.duration is None or n < 0:
                raise DataError(f"{where}: raster channel {name} without duration/num-points")
            bound = self._sample_bound(index, segment.number, segment.header, segment.channels)
            if n > bound:
                raise DataError(
                    f"{where}: raster channel {name}: {n} points is more than the segment's "
                    f"channel data can hold (at most {bound})"
                )
            t = np.arange(n, dtype=np.float64) * (segment.duration / n) if n else np.zeros(0)
            return t, conv.unit or "s", conv
        member = f"{self._prefix(index)}segments/{segment.number}/{conv.file}"
        raw = self._member(member)
        size = np.dtype(conv.dtype).itemsize
        if len(raw) % size:
            raise DataError(
                f"{self.path}: {member} holds {len(raw)} bytes, not a whole number of "
                f"{size}-byte samples ({conv.dtype})"
            )
        if n >= 0 and len(raw) // size != n:
            raise DataError(
                f"{self.path}: the header announces {n} points for channel {name} of segment "
                f"{segment.number}, {member} holds {len(raw) // size}"
            )
        values = conv.apply(np.frombuffer(raw, dtype=conv.dtype))
        bad = ~np.isfinite(values)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise DataError(
                f"{where}: channel {name} is NaN/inf at point {i} "
                f"({int(bad.sum())} of {values.size} points)"
            )
        return values, conv.unit, conv

    def channels(self) -> list[str]:
        """Every channel of the file (first curve, all segments), in the header's order."""
        seen: dict[str, None] = {}
        for s in self.segments(self.indexes[0]):
            for c in s.channels:
                seen.setdefault(c, None)
        return list(seen)

    def position(self, index: int) -> tuple[int, int]:
        """Pixel (iy, ix) of curve ``index`` in the map grid.

        From the pixel's ``position-index`` (row-major, in scan order); with
        ``position-pattern.back-and-forth=true`` the odd rows are scanned right to left, so
        their x index is mirrored (afmformats, from the positions in m, agrees).
        """
        if not self._indexed:
            return (0, self._k_of[index])
        if index not in self._position_cache:
            h = self._index_header(index)
            pos = None
            for pre in _SERIES_PREFIXES:
                pos = _number(h, f"{pre}.header.position-index")
                if pos is not None:
                    break
            k = int(pos) if pos is not None else index
            ny, nx = self.shape
            if not 0 <= k < ny * nx:
                k = self._k_of[index]
            self._position_cache[index] = k
        iy, ix = divmod(self._position_cache[index], self.shape[1])
        if self._back_and_forth and iy % 2:  # odd rows are scanned from right to left
            ix = self.shape[1] - 1 - ix
        return iy, ix

    # -- curves in the model

    def _refusal(self) -> str:
        return f"{self.path}: {self.title}; channels: {', '.join(self.channels())}; " + (
            "no amplitude channel"
        )

    def curve_at(self, k: int) -> Curve:
        """The ``k``-th curve of the file (0-based, file order), read from the archive."""
        if not 0 <= k < len(self.indexes):
            raise DataError(f"{self.path}: no curve {k} ({len(self.indexes)} curves)")
        index = self.indexes[k]
        segs = self.segments(index)
        sweeps = [s for s in segs if s.kind is not None]
        kept = [s for s in segs if s.curve_kind is not None]
        if not kept:
            styles = ", ".join(s.style for s in segs)
            raise DataError(
                f"{self.path}: no extend, retract, pause or modulation segment (segments: {styles})"
            )
        if not any(_AMPLITUDE in s.channels for s in (sweeps or kept)):
            raise DataError(self._refusal())
        out: list[Segment] = []
        fitted: list[str] = []
        skipped: list[str] = []
        amp_unit = ""
        sens: float | None = None
        calibration: list[str] = []
        defl_conv: ChannelConversion | None = None
        for s in kept:
            dwell = s.kind is None
            zname = next((c for c in PIEZO_CHANNELS if c in s.channels), None)
            why = ""
            if dwell and zname is None:
                why = "no piezo channel"
            elif dwell and _AMPLITUDE not in s.channels:
                why = "no amplitude channel"
            elif dwell and "time" not in s.channels and (s.duration is None or s.n_points <= 0):
                why = "no duration or num-points: no time axis"
            if why:
                skipped.append(f"segment {s.number} ({s.style}): {why}")
                continue
            if zname is None:
                raise DataError(
                    f"{self.path}: segment {s.number} ({s.style}) has no piezo channel "
                    f"({', '.join(PIEZO_CHANNELS)}); channels: {', '.join(s.channels)}"
                )
            z, zunit, _ = self.channel(index, s, zname)
            if zunit != "m":
                raise DataError(
                    f"{self.path}: segment {s.number}: piezo channel {zname} is in {zunit!r}, "
                    "not m (no length calibration in the header)"
                )
            if _AMPLITUDE not in s.channels:
                raise DataError(
                    f"{self.path}: segment {s.number} ({s.style}) has no amplitude channel "
                    f"(channels: {', '.join(s.channels)})"
                )
            if self._sensitivity is not None:
                a, aunit, aconv = self.channel(index, s, _AMPLITUDE, "volts")
                if aunit != "V":
                    raise DataError(
                        f"{self.path}: amplitude volts slot is in {aunit!r}, not V: "
                        "a sensitivity cannot be applied"
                    )
                a = a * self._sensitivity
                aunit = "m"
                sens = self._sensitivity
                note = f"x {sens * 1e9:.6g} nm/V (sensitivity given)"
            else:
                a, aunit, aconv = self.channel(index, s, _AMPLITUDE)
                if aunit not in ("m", "V"):
                    raise DataError(
                        f"{self.path}: amplitude in {aunit!r} (slot {aconv.slot}): expected m or V"
                    )
                note = ""
                if aunit == "m" and aconv.base_unit == "V":
                    sens = aconv.multiplier / aconv.encoder[0]
                    note = f"x {sens * 1e9:.6g} nm/V (JPK slot {aconv.base} → {aconv.slot})"
            if note and note not in calibration:
                calibration.append(note)
            if amp_unit and aunit != amp_unit:
                raise DataError(f"{self.path}: amplitude in {amp_unit} and {aunit} segments")
            amp_unit = aunit
            phase = None
            if _PHASE in s.channels:
                ph, punit, _ = self.channel(index, s, _PHASE)
                if punit in _DEGREE_UNITS:
                    phase = np.deg2rad(ph)
                elif punit == "rad":
                    phase = ph
                else:
                    raise DataError(
                        f"{self.path}: phase in {punit!r}: expected degrees (°, deg) or rad"
                    )
            defl = None
            dunit = ""
            if _DEFLECTION in s.channels:
                defl, dunit, defl_conv = self.channel(index, s, _DEFLECTION)
                if dunit not in ("N", "m", "V"):
                    defl, dunit = None, ""
            time, _, _ = (
                self.channel(index, s, "time")
                if "time" in s.channels
                else (
                    self._time(s, z.size, zname),
                    "s",
                    None,
                )
            )
            if not dwell and (
                self._piezo == "fit" or (self._piezo == "auto" and not _monotonic(z))
            ):
                fit = _straight(z) if z.size >= 2 else z
                rms = float(np.sqrt(np.mean((z - fit) ** 2))) if z.size else 0.0
                fitted.append(f"segment {s.number} ({s.kind}): rms {rms:.3g} m")
                z = fit
            out.append(
                Segment(
                    kind=s.curve_kind or "unknown",
                    piezo=z,
                    amplitude=a,
                    amplitude_unit=amp_unit,
                    time=time,
                    phase=phase,
                    deflection=defl,
                    deflection_unit=dunit,
                    metadata=s.segment_metadata(),
                )
            )
        if not out:
            raise DataError(f"{self.path}: no segment could be read ({'; '.join(skipped)})")
        return self._make_curve(
            k, index, segs, sweeps or kept, out, sens, calibration, defl_conv, fitted, skipped
        )

    def _time(self, s: JpkSegment, n: int, piezo: str) -> FloatArray | None:
        """``t_i = i·duration/num-points`` for the ``n`` samples of channel ``piezo``; a
        ``num-points`` that is not ``n`` is a DataError naming the file and the segment."""
        if s.duration is None or s.n_points <= 0:
            return None
        if s.n_points != n:
            raise DataError(
                f"{self.path}: segment {s.number} ({s.style}): force-segment-header.num-points="
                f"{s.n_points}, but channel {piezo} holds {n} points"
            )
        return np.arange(s.n_points, dtype=np.float64) * (s.duration / s.n_points)

    def metadata(
        self, segs: Sequence[JpkSegment], defl_conv: ChannelConversion | None = None
    ) -> tuple[dict[str, Any], dict[str, str]]:
        """The metadata of a curve from its segments' headers: ``({CurveMetadata field:
        value}, {extra header entries})`` (module docstring: which key gives what)."""
        sweeps = [s for s in segs if s.kind is not None] or list(segs)
        retract = next((s for s in sweeps if s.kind == "retract"), sweeps[-1])
        extend = next((s for s in sweeps if s.kind == "approach"), sweeps[0])
        h = retract.header
        extra: dict[str, str] = {}
        extra["jpk.segments"] = "; ".join(
            f"{s.number} {s.style} ({s.type or '?'}): "
            + (
                s.kind
                if s.kind
                else f"not a sweep, a {s.curve_kind} segment (x axis time)"
                if s.curve_kind
                else "not a sweep, not in the curve"
            )
            for s in segs
        )
        extra["jpk.channels"] = ", ".join(dict.fromkeys(c for s in segs for c in s.channels))
        stamp = segs[0].header.get("force-segment-header.time-stamp")
        if stamp:
            extra["jpk.date"] = stamp
        if defl_conv is None and _DEFLECTION in retract.channels:
            try:
                defl_conv = resolve_conversion(h, _DEFLECTION, "force", self.path)
            except DataError:
                defl_conv = None
        spring = d_sens = None
        if defl_conv is not None:
            spring = defl_conv.slot_multiplier("force")
            d_sens = defl_conv.slot_multiplier("distance")
        if d_sens is not None:
            extra["jpk.deflection_sensitivity"] = repr(d_sens)
        v = None
        for s in (retract, extend):
            z0 = _number(s.header, "force-segment-header.settings.segment-settings.z-start")
            z1 = _number(s.header, "force-segment-header.settings.segment-settings.z-end")
            dur = _number(s.header, "force-segment-header.settings.segment-settings.duration")
            dur = dur if dur is not None else s.duration
            if z0 is not None and z1 is not None and dur and dur > 0 and z0 != z1:
                v = abs(z0 - z1) / dur
                extra["jpk.piezo_velocity_from"] = f"segment {s.number} ({s.style})"
                break
        setpoint = _number(extend.header, "force-segment-header.settings.segment-settings.setpoint")
        drive_f = None
        for key in sorted(k for k in h if ".drive-" in k):
            if key.endswith(".drive-frequency") and drive_f is None:
                drive_f = _number(h, key)
            if key.endswith(".drive-amplitude") and "jpk.drive_amplitude" not in extra:
                drive_a = _number(h, key)
                if drive_a is not None:
                    extra["jpk.drive_amplitude"] = repr(drive_a)
        sources: dict[str, str] = {}
        if spring is not None:
            sources["spring_constant"] = "file: vDeflection force conversion (spring constant)"
        if d_sens is not None:
            sources["deflection_sensitivity"] = "file: vDeflection distance conversion"
        fields: dict[str, Any] = {
            "piezo_velocity": v,
            "spring_constant": spring,
            "resonance_frequency": drive_f,
            "set_point": setpoint,
            "set_point_unit": "V" if setpoint is not None else "",
            "deflection_sensitivity": d_sens,
            "sources": sources,
        }
        return fields, extra

    def _make_curve(
        self,
        k: int,
        index: int,
        segs: Sequence[JpkSegment],
        sweeps: Sequence[JpkSegment],
        out: Sequence[Segment],
        sens: float | None,
        calibration: Sequence[str],
        defl_conv: ChannelConversion | None,
        fitted: Sequence[str],
        skipped: Sequence[str] = (),
    ) -> Curve:
        retract = next((s for s in sweeps if s.kind == "retract"), sweeps[-1])
        fields, extra = self.metadata(segs, defl_conv)
        # the file header is the CurveSet's; a curve keeps its own (a map's 16384 curves
        # must not each hold a copy of every shared key)
        header: dict[str, str] = {**retract.own_header, **extra}
        if skipped:
            header["jpk.skipped"] = "; ".join(skipped)
        if fitted:
            header["tapgrowth.piezo"] = (
                "straight-line fit of the piezo channel against the sample index "
                f"({'; '.join(fitted)})"
            )
        md = CurveMetadata(
            source=self.path,
            format="jpk",
            sensitivity=sens,
            calibration=tuple(calibration),
            header=header,
            **fields,
        )
        if self._indexed:
            iy, ix = self.position(index)
            label = f"{iy},{ix}"
        else:
            label = str(k)
        c = Curve(index=k, segments=tuple(out), metadata=md, label=label)
        if self._invert:
            c = c.inverted()
        return c

    def curve(self, iy: int, ix: int) -> Curve:
        """The curve at pixel (iy, ix) of a map (0-based, y the slow axis)."""
        ny, nx = self.shape
        if not (0 <= iy < ny and 0 <= ix < nx):
            raise DataError(f"{self.path}: no pixel ({iy}, {ix}) in a {ny} × {nx} map")
        want = iy * nx + (nx - 1 - ix if self._back_and_forth and iy % 2 else ix)
        if self._indexed and want in self._segments and self.position(want) == (iy, ix):
            return self.curve_at(self._k_of[want])
        for k, index in enumerate(self.indexes):
            if self.position(index) == (iy, ix):
                return self.curve_at(k)
        raise DataError(f"{self.path}: pixel ({iy}, {ix}) was not recorded in this map")

    def iter_curves(self) -> Iterator[Curve]:
        """Every curve in file order, read one at a time."""
        for k in range(len(self.indexes)):
            yield self.curve_at(k)

    def to_curveset(self) -> CurveSet:
        """Every curve as a :class:`CurveSet` (materialises them all: small files only)."""
        return CurveSet(
            source=self.path,
            format="jpk",
            curves=tuple(self.iter_curves()),
            header={**self.header, "jpk.title": self.title},
        )

    def describe(self) -> dict[str, Any]:
        """What ``tapgrowth inspect`` shows: kind, curves, grid, segments and channels with
        their units and slots (first curve), metadata; works on contact-mode files too."""
        segs = self.segments(self.indexes[0])
        fields, extra = self.metadata(segs)
        seg_info = []
        for s in segs:
            chans = {}
            for c in s.channels:
                try:
                    conv = resolve_conversion(s.header, c, None, self.path)
                    chans[c] = {"unit": conv.unit, "slot": conv.slot}
                except DataError as exc:
                    chans[c] = {"unit": "", "slot": "", "error": str(exc)}
            seg_info.append(
                {
                    "number": s.number,
                    "style": s.style,
                    "type": s.type,
                    "kind": s.curve_kind,
                    "n_points": s.n_points,
                    "duration": s.duration,
                    "channels": chans,
                }
            )
        return {
            "file": self.path,
            "format": "jpk",
            "title": self.title,
            "n_curves": len(self.indexes),
            "shape": list(self.shape),
            "channels": self.channels(),
            "has_amplitude": _AMPLITUDE in self.channels(),
            "segments": seg_info,
            "metadata": {**fields, **extra},
        }


def _inspect(f: JpkFile, sensitivity: float | None) -> dict[str, Any]:
    """The ``inspect`` dictionary of :func:`tapgrowth.io.registry.describe` for a JPK file."""
    segs = f.segments(f.indexes[0])
    rows: list[dict[str, Any]] = []
    seen: set[str] = set()
    for seg in segs:
        for c in seg.channels:
            if c in seen:
                continue
            seen.add(c)
            row: dict[str, Any] = {
                "channel": c,
                "unit": "",
                "sensitivity": None,
                "sensitivity_unit": "",
                "source": "",
                "note": "",
            }
            try:
                conv = resolve_conversion(seg.header, c, None, f.path)
            except DataError as exc:
                row["note"] = str(exc)
                rows.append(row)
                continue
            row["unit"] = conv.unit
            if conv.chain and conv.base_unit == "V" and conv.unit != "V":
                row["sensitivity"] = conv.multiplier / conv.encoder[0]
                row["sensitivity_unit"] = f"{conv.unit}/V"
                steps = " → ".join([conv.base, *(s for s, _m, _o in conv.chain)])
                row["source"] = f"file header (slots {steps})"
            if c == _AMPLITUDE and sensitivity is not None:
                row.update(sensitivity=sensitivity, sensitivity_unit="m/V", source="--sensitivity")
                row["unit"] = "m"
            elif c == _AMPLITUDE and conv.unit == "V":
                row["note"] = "amplitude stays in V: give --sensitivity"
            rows.append(row)
    usable = _AMPLITUDE in f.channels()
    d: dict[str, Any] = {
        "file": f.path,
        "format": "jpk",
        "title": f.title,
        "n_curves": len(f),
        "shape": list(f.shape),
        "channels": rows,
        "segments": [
            {
                "number": s.number,
                "style": s.style,
                "type": s.type,
                "kind": s.curve_kind,
                "n_points": s.n_points,
                "duration_s": s.duration,
                "channels": list(s.channels),
            }
            for s in segs
        ],
        "usable": usable,
        "reason": "" if usable else f._refusal(),
    }
    fields, extra = f.metadata(segs)
    if usable:
        c0 = f.curve_at(0)
        d["metadata"] = c0.metadata.summary()
        d["curves"] = [c0.summary_dict()]
    else:
        d["metadata"] = dict(fields)
        d["curves"] = []
    d["header"] = {k: v for k, v in extra.items()}
    return d


def open_jpk(
    path: str | Path,
    *,
    sensitivity: float | None = None,
    invert: bool | None = None,
    piezo: str = "auto",
) -> JpkFile:
    """Open a JPK file lazily (zip directory and file headers only); close it when done.

    ``sensitivity`` [m/V] replaces the header's amplitude calibration (the volts slot times
    it); ``invert`` changes the amplitude's sign; ``piezo`` as for
    :func:`tapgrowth.io.igor.read_ibw` (``auto``: straight-line fit where not monotonic).
    """
    return JpkFile(path, sensitivity=sensitivity, invert=invert, piezo=piezo)


def open_map(
    path: str | Path, *, sensitivity: float | None = None, invert: bool | None = None
) -> JpkFile | None:
    """The file as a lazily read map (``shape``, ``x``, ``y``, ``curve(iy, ix)``, close), or
    None for a single curve (a force file, a QI series).  :class:`DataError` for a map
    without an amplitude channel (the one-line refusal of a contact-mode file)."""
    f = open_jpk(path, sensitivity=sensitivity, invert=invert)
    if not f.is_map:
        f.close()
        return None
    if _AMPLITUDE not in f.channels():
        msg = f._refusal()
        f.close()
        raise DataError(msg)
    return f


def read_jpk(
    path: str | Path,
    *,
    sensitivity: float | None = None,
    invert: bool | None = None,
    piezo: str = "auto",
) -> CurveSet:
    """Read every curve of a JPK file into a :class:`CurveSet` (small files; maps lazily
    through :func:`open_jpk`).  :class:`DataError` for a contact-mode file (no amplitude)."""
    with open_jpk(path, sensitivity=sensitivity, invert=invert, piezo=piezo) as f:
        return f.to_curveset()


# ---------------------------------------------------------------- batch workers


@dataclass(frozen=True)
class JpkPixelRef:
    """Curve ``k`` (file order) of the JPK file ``path``, read where it is analysed.

    ``(iy, ix)`` is its pixel in the map grid (a single curve: ``(0, k)``); ``path`` is
    absolute (workers may run elsewhere); ``source`` is the file as the user named it.
    The shape of :class:`tapgrowth.analysis.batch.PixelRef`, for the batch engine.
    """

    path: str
    k: int
    iy: int = 0
    ix: int = 0
    sensitivity: float | None = None
    invert: bool | None = None
    source: str = ""
    in_map: bool = False

    @property
    def label(self) -> str:
        """The curve's label: ``"iy,ix"`` for a map pixel, ``str(k)`` otherwise."""
        return f"{self.iy},{self.ix}" if self.in_map else str(self.k)


_CACHE: dict[tuple[str, float | None, bool], tuple[int, int, JpkFile]] = {}


def pixel_curve(
    path: str, k: int, sensitivity: float | None = None, invert: bool | None = None
) -> Curve:
    """Curve ``k`` of a JPK file from a per-process cache of open archives (batch workers).

    The file is reopened when it changed (mtime) or in a new (forked) process.
    """
    key = (path, sensitivity, bool(invert))
    mtime = os.stat(path).st_mtime_ns
    hit = _CACHE.get(key)
    if hit is None or hit[0] != os.getpid() or hit[1] != mtime:
        if hit is not None and hit[0] == os.getpid():
            hit[2].close()
        _CACHE[key] = (os.getpid(), mtime, open_jpk(path, sensitivity=sensitivity, invert=invert))
    return _CACHE[key][2].curve_at(k)


def read_pixel(ref: JpkPixelRef) -> Curve:
    """The curve a :class:`JpkPixelRef` points to (through :func:`pixel_curve`)."""
    c = pixel_curve(ref.path, ref.k, ref.sensitivity, ref.invert)
    return c.with_metadata(source=ref.source) if ref.source else c


def pixel_refs(
    path: str | Path, *, sensitivity: float | None = None, invert: bool | None = None
) -> list[JpkPixelRef]:
    """One :class:`JpkPixelRef` per curve of the file, with its pixel (reads the zip
    directory and, for a map, each pixel's small ``header.properties``; no channel)."""
    ap = os.path.abspath(path)
    with open_jpk(path) as f:
        return [
            JpkPixelRef(ap, k, *f.position(index), sensitivity, invert, str(path), f.is_map)
            for k, index in enumerate(f.indexes)
        ]


def close_cached() -> None:
    """Close the archives :func:`pixel_curve` opened in this process."""
    for key, (pid, _m, f) in list(_CACHE.items()):
        if pid == os.getpid():
            f.close()
        del _CACHE[key]


atexit.register(close_cached)


# ---------------------------------------------------------------- the reader object


def _is_jpk_header(props: Mapping[str, str]) -> bool:
    return (
        props.get("jpk-data-file", "").strip() in _FILE_TITLES
        or props.get("type", "").strip() in _TYPE_TITLES
    )


def _first_member_header(path: Path) -> dict[str, str] | None:
    """The first ``header.properties`` or ``segments/N/segment-header.properties`` found by
    its local header near the start of the archive, for a file whose zip directory is
    unreadable (a truncated download; JPK writes the file header first or last, the first
    segment's header among the first members): its properties if they name JPK force data
    (``jpk-data-file``, or ``force-segment-header.*`` keys), else None.  The
    local header layout is the zip specification's (PKWARE APPNOTE 4.3.7: method at 8,
    compressed size at 18, name length at 26, extra length at 28); the first 1 MiB is
    searched, and at most 1 MiB inflated (a deflate stream ends by itself, so a size left
    to a data descriptor does not matter)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(1 << 20)
        if head[:4] != b"PK\x03\x04":
            return None
        at = 0
        while True:
            at = head.find(b"PK\x03\x04", at)
            if at < 0 or at + 30 > len(head):
                return None
            nlen = int.from_bytes(head[at + 26 : at + 28], "little")
            member = head[at + 30 : at + 30 + nlen]
            if member == b"header.properties" or _SEG_HEADER_RE.match(member):
                break
            at += 4
        method = int.from_bytes(head[at + 8 : at + 10], "little")
        csize = int.from_bytes(head[at + 18 : at + 22], "little")
        xlen = int.from_bytes(head[at + 28 : at + 30], "little")
        body = head[at + 30 + nlen + xlen :]
        if method == zipfile.ZIP_STORED:
            data = body[:csize] if csize else body
        elif method == zipfile.ZIP_DEFLATED:
            data = zlib.decompressobj(-15).decompress(body, 1 << 20)
        else:
            return None
        props = parse_properties(data)
    except Exception:  # never raises: an unreadable head is simply not JPK
        return None
    if member == b"header.properties":
        return props if _is_jpk_header(props) else None
    return props if any(k.startswith("force-segment-header.") for k in props) else None


def _sniff(path: Path) -> bool:
    try:
        p = Path(path)
        if not p.is_file():
            return False
        with open(p, "rb") as fh:
            if fh.read(4) != b"PK\x03\x04":
                return False
        try:
            z = _Archive(str(p))
        except (zipfile.BadZipFile, struct.error, ValueError, OSError):  # truncated?
            return _first_member_header(p) is not None
        try:
            sizes = z.sizes("header.properties")
            if sizes is None or sizes[1] > 1 << 20:
                return False
            head = z.read("header.properties")
        finally:
            z.close()
        return _is_jpk_header(parse_properties(head))
    except Exception:  # sniff never raises: any unreadable file is simply not JPK
        return False


@dataclass(frozen=True)
class JpkReader:
    """The JPK reader (the :class:`~tapgrowth.io.reader.Reader` contract)."""

    name: str = "jpk"
    title: str = "JPK Instruments force file, force map, QI data/series (native reader)"
    suffixes: tuple[str, ...] = SUFFIXES
    reads: str = (
        "amplitude [m or V], phase, vDeflection, height, time; extend/retract sweeps and "
        "pause/modulation dwells (against time); maps pixel by pixel"
    )
    extra: str | None = None

    def sniff(self, path: Path) -> bool:
        """A zip whose ``header.properties`` names JPK force data."""
        return _sniff(path)

    def read(
        self, path: Path, *, sensitivity: float | None = None, invert: bool | None = None
    ) -> CurveSet:
        """Every curve of the file (:func:`read_jpk`)."""
        return read_jpk(path, sensitivity=sensitivity, invert=invert)

    def open(
        self, path: Path, *, sensitivity: float | None = None, invert: bool | None = None
    ) -> JpkFile:
        """The lazy file (:func:`open_jpk`): maps pixel by pixel."""
        return open_jpk(path, sensitivity=sensitivity, invert=invert)

    def describe(self, path: Path) -> dict[str, Any]:
        """Channels, segments, grid of any JPK file, contact mode included."""
        with open_jpk(path) as f:
            return f.describe()

    def describe_func(
        self, path: Path, *, sensitivity: float | None = None, invert: bool | None = None
    ) -> dict[str, Any]:
        """What ``tapgrowth inspect`` shows (:func:`tapgrowth.io.registry.describe`): every
        channel with its unit and calibration, the segments of every style, the metadata;
        works on contact-mode files (``usable`` False and the refusal in ``reason``)."""
        with open_jpk(path, sensitivity=sensitivity, invert=invert) as f:
            return _inspect(f, sensitivity)


READER = JpkReader()
