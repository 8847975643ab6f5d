r"""Bruker / Veeco NanoScope force files: single force curves and force-volume maps.

Suffixes ``.000``–``.999`` (a numbered capture), ``.spm``, ``.pfc``.  Written from the files
themselves (docs/formats-nanoscope.md shows the header keys); checked against pyfmreader
and SciFiReaders on the channels they read (tests/io/test_io_nanoscope_others.py).

Layout
------
A text header (latin-1 lines ``\key: value``, CR LF) of sections ``\*Force file list``,
``\*Equipment list``, ``\*Scanner list``, ``\*Ciao scan list``, ``\*Ciao force list``, one
``\*Ciao force image list`` per recorded channel (a force-volume file adds a
``\*Ciao image list``), ending at ``\*File list end``.  Each channel section gives its
``Data offset`` and ``Data length`` [bytes], ``Bytes/pixel``, ``Samps/line`` (samples of the
approach and of the retract), the channel (``@4:Image Data: S [Code] "Name"``) and its
scale ``@4:Z scale: V [Sens. X] (h V/LSB) v V``.  Every curve is the approach block then the
retract block, each starting at the turning point (maximum extension): the approach is
stored backwards in time and is reversed here; the retract is stored in time order.

Calibration chain (the soft-scale chain of the header)
------------------------------------------------------
value [SI] = count × h [V/LSB] × S [unit/V], with ``S`` the ``\@Sens. X: V S unit/V`` entry
of the scanner or scan list that the channel's ``[Sens. X]`` names:

* Amplitude: ``Sens. AmplSens`` / ``Sens. Amplitude`` in nm/V → m.  A sensitivity without a
  length unit leaves the amplitude in V (``amplitude_unit == "V"``, said by ``inspect``);
  ``sensitivity=`` [m/V] replaces the header's.
* Phase: ``Sens. Phase`` without unit means degrees per volt (as Gwyddion reads it); the
  segment holds radians.
* Deflection: ``Sens. DeflSens`` in nm/V → m.  NanoScope 9 headers (the MultiMode 8 files)
  write it without a unit (``\@Sens. DeflSens: V 27.39000``); it is the deflection
  sensitivity (InvOLS), in nm/V as in the headers that state a unit
  (``V 72.76923 nm/V``, NanoScope 8.15) and as pyfmreader reads it
  (``defl_sens_nmbyV``); a unitless value is read as nm/V and the channel's notes say so.
* Spring constant: every channel section has a ``Spring Constant`` [N/m]; the one used is
  the amplitude channel's (a tapping-mode curve), else the deflection channel's (the one a
  force is computed from, F = k × DeflSens × V), else the first channel's.  When the
  sections disagree (the Sapphire file: 90 N/m in Deflection Error, 0.0678 N/m in Height
  Sensor) the metadata's ``warnings`` say so, which one is used and why.
* Height Sensor: ``Sens. ZsensSens`` nm/V → m.
* The piezo axis: the ramp ``@4:Ramp size: V [Sens. Zsens] (…) r V`` × ``Sens. Zsens``
  [nm/V] = ramp length L; n samples at steps L/n (as pyfmreader), 0 at the retracted end,
  increasing towards the sample; the approach runs 0 → L(n−1)/n, the retract back.
* Time: each sample of a sweep lasts (L / v)/n with v = ``Forward vel.`` / ``Reverse vel.``
  [V/s] × ``Sens. Zsens``; v is the piezo velocity of the metadata.  (The forward and
  reverse durations add up to 1/``Scan rate``: checked in the tests.)

Sample width.  Some files store 4-byte integers although the header says
``Bytes/pixel: 2``; the width is taken from ``Data length`` / (curves × samples).  The
4-byte samples of a *force-volume* file are in 1/256 of the header's LSB (found on the real
16 × 16 map: with that factor the deflection rise at the turning point equals the header's
relative trigger threshold, 1.2 V, on every pixel; without it it would be 312 V); the 4-byte
samples of a single force curve are in the header's LSB (rise 1.28 V for a 1.2 V trigger).
Both are recorded in each curve's calibration notes.

Memory.  The file is memory-mapped; a curve is read when asked for (a 128 × 128 map is
never loaded whole).
"""

from __future__ import annotations

import math
import mmap
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.errors import DataError
from tapgrowth.io.curves import Curve, CurveMetadata, CurveSet, FloatArray, Segment

__all__ = [
    "READER",
    "Channel",
    "NanoscopeFile",
    "ScaledValue",
    "Section",
    "open_map",
    "open_nanoscope",
    "parse_header",
    "parse_value",
    "read_nanoscope",
]

_MAGICS = (b"\\*Force file list", b"\\*File list", b"?*File list", b"\\*EC File list")
_END = b"\\*File list end"
#: a header larger than this is not a NanoScope header
MAX_HEADER = 4 << 20
#: the 4-byte samples of a force-volume file are in 1/256 of the header's LSB (docstring)
FV_INT32_DIVISOR = 256.0

_ROLE_NAMES: dict[str, tuple[str, ...]] = {
    "amplitude": ("amplitude", "tm amplitude", "amplitude1", "rms amplitude"),
    "phase": ("phase", "tm phase", "phase1"),
    "deflection": (
        "deflection error",
        "deflection",
        "tm deflection",
        "vertical deflection",
        "defl",
    ),
    "height": ("height sensor", "z sensor", "height", "zsensor"),
}

#: the soft scales of a deflection channel: the deflection sensitivity (InvOLS), nm/V
_DEFL_SENS = ("sens. deflsens", "sens. deflection")

_LENGTH = {"pm": 1e-12, "nm": 1e-9, "~m": 1e-6, "um": 1e-6, "µm": 1e-6, "mm": 1e-3, "m": 1.0}
_VOLT = {"uV": 1e-6, "mV": 1e-3, "V": 1.0, "kV": 1e3}


# ---------------------------------------------------------------- header


@dataclass(frozen=True)
class ScaledValue:
    r"""A header value ``V [Sens. X] (h unit/LSB) v unit`` (soft scale, hard scale, value).

    Attributes
    ----------
    kind : str
        ``V`` (value), ``S`` (selection), ``C`` (scale), or ``""`` (a plain value).
    soft : str or None
        The soft scale it refers to (``"Sens. Zsens"``), looked up as ``\@Sens. Zsens``.
    hard_scale : float or None
        The hard scale, in ``hard_unit`` per LSB.
    hard_unit : str
        Unit of the hard scale numerator (``"V"``, ``"mV"``, ``"º"``).
    value : float or None
        The value, in ``unit``.
    unit : str
        Unit of the value (``"V"``, ``"nm/V"``, empty).
    text : str
        Everything after the brackets (a selection's quoted name, for ``S``).
    """

    kind: str
    soft: str | None
    hard_scale: float | None
    hard_unit: str
    value: float | None
    unit: str
    text: str


_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_VALUE_RE = re.compile(
    r"^\s*(?P<kind>[VSC])\s+(?:\[(?P<soft>[^\]]*)\]\s*)?(?:\((?P<hard>[^)]*)\)\s*)?(?P<rest>.*)$"
)
_NUM_RE = re.compile(rf"^\s*({_NUM})\s*(.*?)\s*$")


def parse_value(text: str) -> ScaledValue:
    """Parse a header value (new style ``V [soft] (hard) value unit`` or a plain value)."""
    m = _VALUE_RE.match(text)
    if m is None:
        nm = _NUM_RE.match(text)
        if nm is None:
            return ScaledValue("", None, None, "", None, "", text.strip())
        return ScaledValue("", None, None, "", _float(nm.group(1)), nm.group(2), text.strip())
    soft = (m.group("soft") or "").strip() or None
    hard_scale, hard_unit = None, ""
    if m.group("hard") is not None:
        hm = _NUM_RE.match(m.group("hard"))
        if hm is not None:
            hard_scale = _float(hm.group(1))
            hard_unit = hm.group(2).removesuffix("/LSB").strip()
    rest = m.group("rest").strip()
    value, unit = None, ""
    vm = _NUM_RE.match(rest)
    if vm is not None:
        value, unit = _float(vm.group(1)), vm.group(2)
    return ScaledValue(m.group("kind"), soft, hard_scale, hard_unit, value, unit, rest)


def _float(s: str) -> float | None:
    try:
        x = float(s)
    except ValueError:
        return None
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class Section:
    r"""One ``\*Name`` section of the header: its entries in file order (first of a key)."""

    name: str
    entries: Mapping[str, str] = field(default_factory=dict)

    def get(self, key: str, default: str | None = None) -> str | None:
        """The text of ``key``, ignoring case and an ``@N:`` group prefix."""
        k = _norm_key(key)
        for kk, v in self.entries.items():
            if _norm_key(kk) == k:
                return v
        return default

    def value(self, key: str) -> ScaledValue | None:
        """The parsed value of ``key`` (see :func:`parse_value`), or None."""
        t = self.get(key)
        return None if t is None else parse_value(t)


def _norm_key(key: str) -> str:
    k = key.strip().lstrip("@")
    k = re.sub(r"^\d+:", "", k)
    return " ".join(k.lower().split())


def _header_end(raw: bytes) -> int:
    i = raw.find(_END)
    return -1 if i < 0 else i


def parse_header(raw: bytes, src: str = "") -> list[Section]:
    r"""The sections of a NanoScope header (``raw``: the file's first bytes, with the end mark).

    Raises :class:`DataError` when the text does not start with a NanoScope magic line or has
    no ``\*File list end``.
    """
    where = f"{src}: " if src else ""
    if not raw.startswith(_MAGICS):
        raise DataError(f"{where}not a NanoScope file (no '\\*File list' header)")
    end = _header_end(raw)
    if end < 0:
        raise DataError(f"{where}NanoScope header without '\\*File list end' (truncated file)")
    text = raw[:end].decode("latin-1")
    sections: list[Section] = []
    entries: dict[str, str] = {}
    name = ""
    for line in text.replace("\r", "\n").split("\n"):
        line = line.strip()
        if not line:
            continue
        if line.startswith(("\\*", "?*")):
            if name:
                sections.append(Section(name, entries))
            name, entries = line[2:].strip(), {}
            continue
        if not line.startswith("\\"):
            continue  # a continuation or stray line: nothing tapgrowth uses
        body = line[1:]
        start = 3 if re.match(r"@\d:", body) else 0
        colon = body.find(":", start)
        if colon < 0:
            continue
        key, value = body[:colon].strip(), body[colon + 1 :].strip()
        if key and key not in entries:
            entries[key] = value
    if name:
        sections.append(Section(name, entries))
    return sections


# ---------------------------------------------------------------- channels


@dataclass(frozen=True)
class Channel:
    """One recorded channel of a force file (one ``Ciao force image list`` section).

    Attributes
    ----------
    name : str
        As the file names it (``"Amplitude"``, ``"Deflection Error"``, ``"Height Sensor"``).
    code : str
        The code in brackets (``"DeflectionError"``).
    role : str
        ``amplitude``, ``phase``, ``deflection``, ``height`` or ``other``.
    offset, length : int
        Data offset and length [bytes].
    bytes_per_sample : int
        Sample width actually used (2 or 4; from the data length).
    header_bytes_per_sample : int
        What ``Bytes/pixel`` says.
    n_approach, n_retract : int
        Samples of each sweep.
    volts_per_count : float
        Hard scale [V/LSB] (divided as the docstring says for 4-byte force-volume samples).
    soft_scale : str or None
        The ``Sens.`` entry named by the scale.
    sensitivity : float or None
        Its value, in ``sensitivity_unit`` per volt.
    sensitivity_unit : str
        The numerator unit as written (``"nm"``, or empty).
    si_unit : str
        Unit of the channel once converted (``"m"``, ``"rad"``, ``"V"``, ...).
    si_per_volt : float
        Factor from volts to ``si_unit``.
    notes : tuple of str
        What was done (for ``inspect`` and the calibration record).
    section : Section
        The header section.
    """

    name: str
    code: str
    role: str
    offset: int
    length: int
    bytes_per_sample: int
    header_bytes_per_sample: int
    n_approach: int
    n_retract: int
    volts_per_count: float
    soft_scale: str | None
    sensitivity: float | None
    sensitivity_unit: str
    si_unit: str
    si_per_volt: float
    notes: tuple[str, ...]
    section: Section

    @property
    def samples_per_curve(self) -> int:
        """Approach + retract samples."""
        return self.n_approach + self.n_retract

    @property
    def si_per_count(self) -> float:
        """Factor from a stored integer to the channel's SI unit."""
        return self.volts_per_count * self.si_per_volt


def _role(name: str, code: str) -> str:
    n = name.strip().lower()
    for role, names in _ROLE_NAMES.items():
        if n in names:
            return role
    c = code.strip().lower()
    if c in ("amplitude", "tmamplitude"):
        return "amplitude"
    if c == "phase":
        return "phase"
    if c in ("deflectionerror", "deflection", "tmdeflection"):
        return "deflection"
    if c in ("zsensor", "heightsensor", "height"):
        return "height"
    return "other"


def _sens(sections: list[Section], soft: str) -> ScaledValue | None:
    key = _norm_key("@" + soft)
    for s in sections:
        for k, v in s.entries.items():
            if k.startswith("@") and _norm_key(k) == key:
                return parse_value(v)
    return None


def _si_of(numerator: str, soft: str | None, role: str) -> tuple[str, float] | None:
    """(SI unit, factor) of a sensitivity numerator unit; None if unknown."""
    u = numerator.strip()
    if u in _LENGTH:
        return "m", _LENGTH[u]
    if u in ("º", "°", "deg", "\xba"):
        return "rad", math.pi / 180.0
    if u in _VOLT:
        return "V", _VOLT[u]
    if not u:
        if role == "phase" or (soft or "").lower() == "sens. phase":
            return "rad", math.pi / 180.0  # unitless Sens. Phase: degrees per volt
        if (soft or "").lower() in _DEFL_SENS:
            return "m", 1e-9  # unitless Sens. DeflSens: nm/V (module docstring)
        return None
    for prefix, f in (("f", 1e-15), ("p", 1e-12), ("n", 1e-9), ("u", 1e-6), ("m", 1e-3)):
        for base in ("A", "N", "Pa"):
            if u == prefix + base:
                return base, f
    if u in ("A", "N", "Pa"):
        return u, 1.0
    return None


def _samps(text: str | None) -> tuple[int, int] | None:
    if text is None:
        return None
    nums = re.findall(r"\d+", text)
    if not nums:
        return None
    a = int(nums[0])
    b = int(nums[1]) if len(nums) > 1 else a
    return a, b


# ---------------------------------------------------------------- the file


class NanoscopeFile:
    """A NanoScope force file opened for reading (memory-mapped; curves read on demand).

    Use :func:`open_nanoscope` (or ``with open_nanoscope(path) as f``).  ``shape`` is (1, 1)
    for a single curve, (lines, samples per line) for a force-volume map; ``curve(iy, ix)``
    reads one curve; ``channel(name, k)`` one channel of curve ``k`` in SI (approach, retract).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        sensitivity: float | None = None,
        invert: bool | None = None,
    ) -> None:
        p = Path(path)
        self.path = p
        self.source = str(p)
        src = self.source
        if p.is_dir():
            raise DataError(f"{src}: is a directory, not a data file")
        if not p.exists():
            raise DataError(f"{src}: no such file")
        if sensitivity is not None and not (math.isfinite(sensitivity) and sensitivity > 0):
            raise DataError(f"{src}: sensitivity = {sensitivity!r} m/V: must be > 0")
        self.sensitivity = sensitivity
        self.invert = invert
        size = p.stat().st_size
        self.size = size
        if size == 0:
            raise DataError(f"{src}: empty file (0 bytes)")
        head = _read_header(p)
        self.sections = parse_header(head, src)
        self.header_length = _header_end(head)
        self._fh: Any = None
        self._mm: mmap.mmap | None = None
        self._axes: dict[tuple[str, int, str], FloatArray] = {}
        self._md: CurveMetadata | None = None
        self._parse()

    # ------------------------------------------------------------ header interpretation

    def section(self, name: str) -> Section | None:
        """The first section called ``name`` (case-insensitive)."""
        n = name.lower()
        return next((s for s in self.sections if s.name.lower() == n), None)

    def _find(self, key: str, *sections: str) -> str | None:
        for sname in sections:
            s = self.section(sname)
            if s is not None and (v := s.get(key)) is not None:
                return v
        return None

    def _parse(self) -> None:
        src = self.source
        first = self.sections[0]
        self.is_force = any(s.name.lower() == "ciao force image list" for s in self.sections)
        if not self.is_force:
            raise DataError(
                f"{src}: NanoScope image file (no force curve): channels "
                f"{', '.join(self.image_channels()) or 'none'}; tapgrowth reads force files "
                "(Operating mode Force / Force Volume), not images"
            )
        scan = self.section("Ciao scan list")
        self.mode = (scan.get("Operating mode") if scan else None) or ""
        self.version = first.get("Version") or ""
        self.date = first.get("Date") or ""
        zsens = self._zsens()
        self.z_sensitivity = zsens  # m/V
        self.channels: list[Channel] = []
        fv = self.mode.lower().startswith("force volume")
        if fv and scan is not None:
            nx = _int(scan.get("Samps/line"))
            ny = _int(scan.get("Lines"))
            if not nx or not ny:
                raise DataError(
                    f"{src}: force-volume file without 'Samps/line' and 'Lines' in the scan list"
                )
            self.shape = (ny, nx)
        else:
            self.shape = (1, 1)
        self.n_curves = self.shape[0] * self.shape[1]
        for s in self.sections:
            if s.name.lower() == "ciao force image list":
                self.channels.append(self._channel(s, fv))
        if not self.channels:  # pragma: no cover - is_force guarantees one
            raise DataError(f"{src}: no force channel")
        c0 = self.channels[0]
        self.ramp_length = self._ramp(c0.section)
        fl = self.section("Ciao force list")
        self.scan_rate = _float_text(fl.get("Scan rate")) if fl else None
        fwd = _float_text(fl.get("Forward vel.")) if fl else None
        rev = _float_text(fl.get("Reverse vel.")) if fl else None
        self.forward_velocity = fwd * zsens if fwd and zsens else None  # m/s
        self.reverse_velocity = rev * zsens if rev and zsens else None
        self.spring_constant, self.spring_constant_channel, self.warnings = self._spring()
        self.drive_frequency = self._scaled_si("DriveFrequency", "Hz")
        self.drive_amplitude = self._scaled_si("DriveAmplitude", "V")
        self.set_point, self.set_point_unit = self._set_point()
        scan_size = scan.get("Scan Size") if scan else None
        self.scan_size = _length(scan_size) if scan_size else None

    def _spring(self) -> tuple[float | None, str, tuple[str, ...]]:
        """The spring constant [N/m], the channel section it is read from, and a warning
        when the channel sections state different ones (module docstring)."""
        stated = [
            (c.name, k)
            for c in self.channels
            if (k := _float_text(c.section.get("Spring Constant"))) is not None and k > 0
        ]
        if not stated:
            return None, "", ()
        by_name = dict(stated)
        chosen, why = stated[0], "the first channel's"
        for role, reason in (
            ("amplitude", "the amplitude channel's: the channel that is analysed"),
            (
                "deflection",
                "the deflection channel's: the one a force is computed from, F = k × DeflSens × V",
            ),
        ):
            c = self.channel_by_role(role)
            if c is not None and c.name in by_name:
                chosen, why = (c.name, by_name[c.name]), reason
                break
        if len({k for _, k in stated}) < 2:
            return chosen[1], chosen[0], ()
        listing = ", ".join(f"{k:g} N/m ({n})" for n, k in stated)
        check = ""
        fds = _sens(self.sections, "Sens. ForceDeflSens")
        defl = self.channel_by_role("deflection")
        if (
            fds is not None
            and fds.value
            and fds.unit.strip() == "nN/V"
            and defl is not None
            and defl.si_unit == "m"
            and defl.si_per_volt > 0
        ):
            check = (
                f"; the header's @Sens. ForceDeflSens / DeflSens gives "
                f"{fds.value * 1e-9 / defl.si_per_volt:.3g} N/m"
            )
        msg = (
            f"the header holds different spring constants: {listing}; using {chosen[1]:g} N/m "
            f"of the {chosen[0]} section ({why}){check}; --spring-constant sets another"
        )
        return chosen[1], chosen[0], (msg,)

    def _zsens(self) -> float:
        v = _sens(self.sections, "Sens. Zsens") or _sens(self.sections, "Sens. Zscan")
        if v is None or v.value is None:
            raise DataError(f"{self.source}: no '@Sens. Zsens' in the header: no piezo scale")
        unit = (v.unit or "nm/V").removesuffix("/V").strip()
        if unit not in _LENGTH:
            raise DataError(f"{self.source}: '@Sens. Zsens' in {v.unit!r}, expected nm/V")
        return v.value * _LENGTH[unit]

    def _ramp(self, sec: Section) -> float:
        src = self.source
        rv = sec.value("Ramp size")
        if rv is None or rv.value is None:
            fl = self.section("Ciao force list")
            rv = fl.value("Ramp size Zsweep") if fl else None
        if rv is None or rv.value is None:
            raise DataError(f"{src}: no '@4:Ramp size' in the header: no ramp length")
        sens = self.z_sensitivity
        if rv.soft and rv.soft.lower() not in ("sens. zsens", "sens. zscan"):
            sv = _sens(self.sections, rv.soft)
            if sv is not None and sv.value is not None:
                u = (sv.unit or "nm/V").removesuffix("/V").strip()
                sens = sv.value * _LENGTH.get(u, 1e-9)
        volts = rv.value * _VOLT.get(rv.unit.strip() or "V", 1.0)
        length = abs(volts * sens)
        if not (length > 0 and math.isfinite(length)):
            raise DataError(f"{src}: ramp size {rv.text!r}: not a positive length")
        return length

    def _scaled_si(self, key: str, si: str) -> float | None:
        units = {"Hz": {"Hz": 1.0, "kHz": 1e3, "MHz": 1e6}, "V": _VOLT}[si]
        for sname in ("Ciao scan list", "Ciao force list"):
            s = self.section(sname)
            if s is None:
                continue
            for k, t in s.entries.items():
                if _norm_key(k) == key.lower():
                    v = parse_value(t)
                    if v.value is not None and v.unit.strip() in units:
                        return v.value * units[v.unit.strip()]
        return None

    def _set_point(self) -> tuple[float | None, str]:
        """The amplitude set point (tapping) or deflection set point: in m through its soft
        scale when that has a length unit, else in V."""
        key = "TMSetAmplitude" if self.channel_by_role("amplitude") else "AFMSetDeflection"
        for sname in ("Ciao scan list", "Ciao force list"):
            s = self.section(sname)
            v = s.value(key) if s else None
            if v is None or v.value is None:
                continue
            volts = v.value * _VOLT.get(v.unit.strip(), 1.0)
            sv = _sens(self.sections, v.soft) if v.soft else None
            if sv is not None and sv.value is not None:
                u = sv.unit.removesuffix("/V").strip() if sv.unit else ""
                if u in _LENGTH:
                    return volts * sv.value * _LENGTH[u], "m"
            return volts, "V"
        return None, ""

    def _channel(self, s: Section, fv: bool) -> Channel:
        src = self.source
        img = s.value("Image Data")
        name, code = "", ""
        if img is not None:
            q = re.search(r'"([^"]*)"', img.text)
            name = q.group(1) if q else img.text
            code = ""
            b = s.get("Image Data") or ""
            bm = re.search(r"\[([^\]]*)\]", b)
            code = bm.group(1) if bm else ""
        name = name or code or "channel"
        where = f"{src}: channel {name!r}"
        offset = _int(s.get("Data offset"))
        length = _int(s.get("Data length"))
        if offset is None or length is None:
            raise DataError(f"{where}: no 'Data offset'/'Data length' in its header section")
        if offset < self.header_length:
            raise DataError(
                f"{where}: data offset {offset} lies inside the header "
                f"({self.header_length} bytes): wrong offset"
            )
        if offset + length > self.size:
            raise DataError(
                f"{where}: data offset {offset} + length {length} = {offset + length} bytes "
                f"beyond the end of the file ({self.size} bytes): truncated file or wrong offset"
            )
        samps = _samps(s.get("Samps/line"))
        if samps is None:
            fl = self.section("Ciao force list")
            samps = _samps(fl.get("Samps/line")) if fl else None
        if samps is None or min(samps) < 1:
            raise DataError(f"{where}: no 'Samps/line' (samples per sweep)")
        n_app, n_ret = samps
        hdr_bpp = _int(s.get("Bytes/pixel")) or 2
        per = self.n_curves * (n_app + n_ret)
        notes: list[str] = []
        bpp = hdr_bpp
        if length != per * hdr_bpp:
            fits = [b for b in (2, 4) if length == per * b]
            if not fits:
                raise DataError(
                    f"{where}: data length {length} bytes does not hold {self.n_curves} "
                    f"curve(s) of {n_app} + {n_ret} samples of 2 or 4 bytes "
                    f"(Bytes/pixel: {hdr_bpp}): the header's lengths are wrong"
                )
            bpp = fits[0]
            notes.append(f"{bpp}-byte samples (header says Bytes/pixel: {hdr_bpp})")
        zs = s.value("Z scale")
        if zs is None or zs.hard_scale is None:
            raise DataError(f"{where}: no '@4:Z scale' with a hard scale (V/LSB)")
        if not math.isfinite(zs.hard_scale) or zs.hard_scale == 0:
            raise DataError(f"{where}: '@4:Z scale' hard scale {zs.hard_scale:g}: not a scale")
        role = _role(name, code)
        hard_unit = zs.hard_unit or "V"
        vpc: float
        si_unit: str
        si_per_volt = 1.0
        sens_value: float | None = None
        sens_unit = ""
        if hard_unit in _VOLT:
            vpc = zs.hard_scale * _VOLT[hard_unit]
        else:  # a hard scale already in physical units (º/LSB, nm/LSB): no soft scale
            conv = _si_of(hard_unit, None, role)
            if conv is None:
                raise DataError(f"{where}: hard scale in {hard_unit!r}/LSB: unknown unit")
            vpc = zs.hard_scale
            si_unit, si_per_volt = conv
            notes.append(f"hard scale {zs.hard_scale:g} {hard_unit}/LSB")
        if bpp == 4 and fv:
            vpc /= FV_INT32_DIVISOR
            notes.append("4-byte force-volume samples in 1/256 LSB")
        if hard_unit in _VOLT:
            si_unit = "V"
            if zs.soft:
                sv = _sens(self.sections, zs.soft)
                if sv is None or sv.value is None:
                    notes.append(f"no '@{zs.soft}' in the header: left in V")
                elif not math.isfinite(sv.value) or sv.value == 0:  # calibrates nothing
                    notes.append(
                        f"'@{zs.soft}' = {sv.value:g} {sv.unit or '(no unit)'} is not a "
                        "sensitivity (zero or not finite): left in V"
                    )
                else:
                    sens_value = sv.value
                    sens_unit = sv.unit.removesuffix("/V").strip() if sv.unit else ""
                    conv = _si_of(sens_unit, zs.soft, role)
                    if conv is not None and not sens_unit and zs.soft.lower() in _DEFL_SENS:
                        notes.append(
                            f"'@{zs.soft}' = {sv.value:g} (no unit): read as nm/V, the unit "
                            "of the deflection sensitivity"
                        )
                    if conv is None:
                        notes.append(
                            f"'@{zs.soft}' = {sv.value:g} {sv.unit or '(no unit)'}: left in V"
                        )
                    else:
                        si_unit = conv[0]
                        si_per_volt = sv.value * conv[1]
        return Channel(
            name=name,
            code=code,
            role=role,
            offset=offset,
            length=length,
            bytes_per_sample=bpp,
            header_bytes_per_sample=hdr_bpp,
            n_approach=n_app,
            n_retract=n_ret,
            volts_per_count=vpc,
            soft_scale=zs.soft,
            sensitivity=sens_value,
            sensitivity_unit=sens_unit,
            si_unit=si_unit,
            si_per_volt=si_per_volt,
            notes=tuple(notes),
            section=s,
        )

    def image_channels(self) -> list[str]:
        """Names of the image channels (``Ciao image list`` sections)."""
        out = []
        for s in self.sections:
            if s.name.lower() == "ciao image list":
                v = s.value("Image Data")
                q = re.search(r'"([^"]*)"', v.text) if v else None
                out.append(q.group(1) if q else (v.text if v else "image"))
        return out

    def channel_by_role(self, role: str) -> Channel | None:
        """The first channel of ``role`` (``amplitude``, ``phase``, ``deflection``, ``height``)."""
        return next((c for c in self.channels if c.role == role), None)

    # ------------------------------------------------------------ data

    def _map(self) -> mmap.mmap:
        if self._mm is None:
            self._fh = open(self.path, "rb")
            try:
                self._mm = mmap.mmap(self._fh.fileno(), 0, access=mmap.ACCESS_READ)
            except (OSError, ValueError) as exc:
                self._fh.close()
                self._fh = None
                raise DataError(f"{self.source}: cannot be mapped ({exc})") from None
        return self._mm

    def counts(self, ch: Channel, k: int) -> tuple[NDArray[Any], NDArray[Any]]:
        """The stored integers of curve ``k`` of ``ch`` (approach block, retract block)."""
        if not 0 <= k < self.n_curves:
            raise DataError(f"{self.source}: no curve {k} (the file has {self.n_curves})")
        mm = self._map()
        n = ch.samples_per_curve
        start = ch.offset + k * n * ch.bytes_per_sample
        dtype = np.dtype("<i2" if ch.bytes_per_sample == 2 else "<i4")
        arr = np.frombuffer(mm, dtype=dtype, count=n, offset=start)
        return arr[: ch.n_approach], arr[ch.n_approach :]

    def channel(self, name: str, k: int = 0) -> tuple[FloatArray, FloatArray]:
        """Channel ``name`` of curve ``k`` in SI, (approach, retract) in acquisition order.

        The amplitude follows ``sensitivity`` and ``invert`` as given to the file.
        """
        ch = next((c for c in self.channels if c.name == name), None)
        if ch is None:
            names = ", ".join(c.name for c in self.channels)
            raise DataError(f"{self.source}: no channel {name!r} (channels: {names})")
        return self._si(ch, k)

    def _factor(self, ch: Channel) -> float:
        if ch.role == "amplitude" and self.sensitivity is not None:
            f = ch.volts_per_count * self.sensitivity
        else:
            f = ch.si_per_count
        if ch.role == "amplitude" and self.invert:
            f = -f
        return f

    def _si(self, ch: Channel, k: int) -> tuple[FloatArray, FloatArray]:
        app, ret = self.counts(ch, k)
        f = self._factor(ch)
        return app[::-1].astype(np.float64) * f, ret.astype(np.float64) * f

    def amplitude_unit(self, ch: Channel) -> str:
        """``m`` when the amplitude is calibrated (header or ``sensitivity``), else ``V``."""
        if self.sensitivity is not None:
            return "m"
        return "m" if ch.si_unit == "m" else "V"

    def piezo(self, n: int, kind: str) -> FloatArray:
        """The ramp positions [m] of a sweep of ``n`` samples, in acquisition order."""
        key = ("piezo", n, kind)
        if key not in self._axes:
            ext = np.arange(n, dtype=np.float64) * (self.ramp_length / n)
            arr = ext if kind == "approach" else ext[::-1].copy()
            arr.flags.writeable = False
            self._axes[key] = arr
        return self._axes[key]

    def times(self, n: int, kind: str) -> FloatArray | None:
        """Sample times [s] of a sweep from the header's velocities, None without them."""
        v = self.forward_velocity if kind == "approach" else self.reverse_velocity
        if not v:
            return None
        key = ("time", n, kind)
        if key not in self._axes:
            arr = np.arange(n, dtype=np.float64) * (self.ramp_length / v / n)
            arr.flags.writeable = False
            self._axes[key] = arr
        return self._axes[key]

    def pixel(self, k: int) -> tuple[int, int]:
        """(iy, ix) of curve ``k`` (file order, rows of ``shape[1]`` curves)."""
        return divmod(k, self.shape[1])

    @property
    def x(self) -> FloatArray | None:
        """Pixel positions along x [m] of a map (None for a single curve or no scan size)."""
        if self.shape == (1, 1) or not self.scan_size:
            return None
        return np.arange(self.shape[1], dtype=np.float64) * (self.scan_size / self.shape[1])

    @property
    def y(self) -> FloatArray | None:
        """Pixel positions along y [m] of a map (square pixels of the scan size)."""
        if self.shape == (1, 1) or not self.scan_size:
            return None
        return np.arange(self.shape[0], dtype=np.float64) * (self.scan_size / self.shape[1])

    def no_amplitude_message(self) -> str:
        """The one-line refusal of a file without an amplitude channel."""
        names = ", ".join(c.name for c in self.channels)
        return (
            f"{self.source}: NanoScope force file; channels: {names}; no amplitude channel "
            "(a contact-mode curve: growth rates and fits need the oscillation amplitude of "
            "a tapping-mode force curve)"
        )

    def curve_at(self, k: int) -> Curve:
        """Curve ``k`` with its amplitude, phase and deflection in SI."""
        amp = self.channel_by_role("amplitude")
        if amp is None:
            raise DataError(self.no_amplitude_message())
        phase = self.channel_by_role("phase")
        defl = self.channel_by_role("deflection")
        a_app, a_ret = self._si(amp, k)
        p_app, p_ret = self._si(phase, k) if phase is not None else (None, None)
        if phase is not None and phase.si_unit != "rad":
            p_app = p_ret = None
        d_app, d_ret = self._si(defl, k) if defl is not None else (None, None)
        d_unit = defl.si_unit if defl is not None else ""
        unit = self.amplitude_unit(amp)
        segs = []
        for kind, a, ph, d in (("approach", a_app, p_app, d_app), ("retract", a_ret, p_ret, d_ret)):
            n = a.size
            if n == 0:
                continue
            segs.append(
                Segment(
                    kind=kind,
                    piezo=self.piezo(n, kind),
                    amplitude=a,
                    amplitude_unit=unit,
                    time=self.times(n, kind),
                    phase=ph,
                    deflection=d,
                    deflection_unit=d_unit if d is not None else "",
                )
            )
        iy, ix = self.pixel(k)
        label = f"{iy},{ix}" if self.shape != (1, 1) else "0"
        if self._md is None:
            self._md = self._metadata(amp)
        return Curve(index=k, segments=tuple(segs), metadata=self._md, label=label)

    def curve(self, iy: int, ix: int) -> Curve:
        """The curve of pixel (iy, ix) of a map ((0, 0) for a single curve)."""
        ny, nx = self.shape
        if not (0 <= iy < ny and 0 <= ix < nx):
            raise DataError(f"{self.source}: no pixel ({iy}, {ix}) in a {ny} × {nx} map")
        return self.curve_at(iy * nx + ix)

    def iter_curves(self) -> Iterator[Curve]:
        """Every curve, in file order (read one by one)."""
        for k in range(self.n_curves):
            yield self.curve_at(k)

    def _metadata(self, amp: Channel) -> CurveMetadata:
        notes: list[str] = list(amp.notes)
        if self.sensitivity is not None:
            sens: float | None = self.sensitivity
            notes.append(f"x {self.sensitivity * 1e9:.6g} nm/V (--sensitivity)")
        elif amp.si_unit == "m":
            sens = amp.si_per_volt
            notes.append(f"x {amp.si_per_volt * 1e9:.6g} nm/V (@{amp.soft_scale} from the header)")
        else:
            sens = None
        if self.invert:
            notes.append("sign inverted")
        defl_sens, sources = self._calibration_sources()
        return CurveMetadata(
            source=self.source,
            format="nanoscope",
            piezo_velocity=self.forward_velocity,
            spring_constant=self.spring_constant,
            resonance_frequency=self.drive_frequency,
            set_point=self.set_point,
            set_point_unit=self.set_point_unit,
            sensitivity=sens,
            calibration=tuple(notes),
            header=self.header_summary(),
            deflection_sensitivity=defl_sens,
            sources=sources,
            warnings=self.warnings,
        )

    def _calibration_sources(self) -> tuple[float | None, dict[str, str]]:
        """The deflection sensitivity [m/V] of the header (None without one) and where the
        spring constant and it come from (``CurveMetadata.sources``)."""
        sources: dict[str, str] = {}
        if self.spring_constant is not None:
            sources["spring_constant"] = f"file: Spring Constant ({self.spring_constant_channel})"
        defl = self.channel_by_role("deflection")
        if defl is None or defl.si_unit != "m":
            return None, sources
        unitless = " (no unit: read as nm/V)" if not defl.sensitivity_unit else ""
        sources["deflection_sensitivity"] = f"file: @{defl.soft_scale}{unitless}"
        return defl.si_per_volt, sources

    def header_summary(self) -> dict[str, str]:
        """The header entries that matter here (for ``inspect`` and the metadata)."""
        out = {
            "version": self.version,
            "date": self.date,
            "operating mode": self.mode,
            "channels": ", ".join(c.name for c in self.channels),
            "ramp length [m]": f"{self.ramp_length:.6g}",
            "z sensitivity [m/V]": f"{self.z_sensitivity:.6g}",
        }
        for key, val in (
            ("scan rate [Hz]", self.scan_rate),
            ("drive frequency [Hz]", self.drive_frequency),
            ("drive amplitude [V]", self.drive_amplitude),
            ("spring constant [N/m]", self.spring_constant),
        ):
            if val is not None:
                out[key] = f"{val:.6g}"
        return out

    def to_curveset(self) -> CurveSet:
        """Every curve (a map: every pixel; prefer :meth:`curve` for large maps)."""
        curves = tuple(self.iter_curves())
        return CurveSet(
            source=self.source, format="nanoscope", curves=curves, header=self.header_summary()
        )

    def calibration_rows(self) -> list[dict[str, Any]]:
        """Per channel: unit, sensitivity applied and where it came from (``inspect``)."""
        rows: list[dict[str, Any]] = [
            {
                "channel": "piezo (ramp)",
                "unit": "m",
                "sensitivity": self.z_sensitivity,
                "sensitivity_unit": "m/V",
                "source": "@Sens. Zsens",
                "note": f"ramp {self.ramp_length * 1e9:.6g} nm",
            }
        ]
        for c in self.channels:
            if c.role == "amplitude" and self.sensitivity is not None:
                sens, sunit, source, unit = self.sensitivity, "m/V", "--sensitivity", "m"
            elif c.sensitivity is not None and c.si_unit != "V":
                sens, source, unit = c.si_per_volt, f"@{c.soft_scale}", c.si_unit
                sunit = f"{c.si_unit}/V"
            else:
                sens, sunit, source, unit = None, "", "none", c.si_unit
            note = "; ".join(c.notes)
            if c.role == "amplitude" and unit == "V":
                note = "; ".join(x for x in (note, "amplitude stays in V: give --sensitivity") if x)
            if c.role == "phase" and unit == "rad":
                note = "; ".join(x for x in (note, "header in degrees") if x)
            rows.append(
                {
                    "channel": c.name,
                    "role": c.role,
                    "unit": unit,
                    "sensitivity": sens,
                    "sensitivity_unit": sunit,
                    "source": source,
                    "note": note,
                    "samples": [c.n_approach, c.n_retract],
                    "bytes_per_sample": c.bytes_per_sample,
                }
            )
        return rows

    def describe(self) -> dict[str, Any]:
        """The ``inspect`` dictionary (see :func:`tapgrowth.io.registry.describe`)."""
        amp = self.channel_by_role("amplitude")
        d: dict[str, Any] = {
            "file": self.source,
            "format": "nanoscope",
            "title": READER.title,
            "n_curves": self.n_curves,
            "shape": list(self.shape),
            "channels": self.calibration_rows(),
            "header": self.header_summary(),
            "usable": amp is not None,
            "reason": "" if amp is not None else self.no_amplitude_message(),
            "warnings": list(self.warnings),
        }
        if amp is not None:
            c = self.curve_at(0)
            d["metadata"] = c.metadata.summary()
            d["curves"] = [c.summary_dict()]
        else:
            defl_sens, sources = self._calibration_sources()
            d["metadata"] = {
                "spring_constant": self.spring_constant,
                "piezo_velocity": self.forward_velocity,
                "resonance_frequency": self.drive_frequency,
                "deflection_sensitivity": defl_sens,
                "sources": sources,
                "warnings": list(self.warnings),
            }
            d["curves"] = []
        return d

    # ------------------------------------------------------------ lifetime

    def close(self) -> None:
        """Release the memory map and the file."""
        if self._mm is not None:
            try:
                self._mm.close()
            except BufferError:  # arrays still view it: let the GC release it
                pass
            self._mm = None
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self) -> NanoscopeFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __len__(self) -> int:
        return self.n_curves


def _read_header(p: Path) -> bytes:
    """The file's first bytes up to the end mark (read in 64 KiB steps, at most MAX_HEADER)."""
    buf = b""
    with open(p, "rb") as fh:
        while len(buf) < MAX_HEADER:
            chunk = fh.read(1 << 16)
            if not chunk:
                break
            buf += chunk
            if _END in buf[-(len(chunk) + len(_END)) :]:
                break
    return buf


def _int(text: str | None) -> int | None:
    if text is None:
        return None
    m = re.match(r"\s*(\d+)", text)
    return int(m.group(1)) if m else None


def _float_text(text: str | None) -> float | None:
    if text is None:
        return None
    m = re.match(rf"\s*({_NUM})", text)
    return _float(m.group(1)) if m else None


def _length(text: str) -> float | None:
    m = re.match(rf"\s*({_NUM})(?:\s+{_NUM})?\s*(\S+)", text)
    if m is None:
        return None
    v = _float(m.group(1))
    u = m.group(2)
    if v is None or u not in _LENGTH:
        return None
    return v * _LENGTH[u]


# ---------------------------------------------------------------- API


def open_nanoscope(
    path: str | Path, *, sensitivity: float | None = None, invert: bool | None = None
) -> NanoscopeFile:
    """Open a NanoScope force file (header parsed, data memory-mapped on first read)."""
    try:
        return NanoscopeFile(path, sensitivity=sensitivity, invert=invert)
    except (OSError, UnicodeError) as exc:
        raise DataError(f"{path}: cannot be read ({exc})") from None


def open_map(
    path: str | Path, *, sensitivity: float | None = None, invert: bool | None = None
) -> NanoscopeFile | None:
    """The file as a lazily read map, or None for a single force curve."""
    f = open_nanoscope(path, sensitivity=sensitivity, invert=invert)
    if f.shape == (1, 1):
        f.close()
        return None
    if f.channel_by_role("amplitude") is None:
        msg = f.no_amplitude_message()
        f.close()
        raise DataError(msg)
    return f


def read_nanoscope(
    path: str | Path, *, sensitivity: float | None = None, invert: bool | None = None
) -> CurveSet:
    """Every curve of a NanoScope force file, in SI (see the module docstring).

    Raises
    ------
    DataError
        Not a force file, truncated, offsets or lengths that do not fit, no amplitude channel
        (the message lists the channels present).
    """
    with open_nanoscope(path, sensitivity=sensitivity, invert=invert) as f:
        cs = f.to_curveset()
        for c in cs:
            c.validate()
        return cs


def _sniff(path: Path) -> bool:
    with open(path, "rb") as fh:
        head = fh.read(1 << 18)
    if not head.startswith(_MAGICS):
        return False
    return b"\\*Ciao force image list" in head or head.startswith(b"\\*Force file list")


def _describe(
    path: Path, *, sensitivity: float | None = None, invert: bool | None = None
) -> dict[str, Any]:
    with open_nanoscope(path, sensitivity=sensitivity, invert=invert) as f:
        return f.describe()


def _reader() -> Any:
    from tapgrowth.io.registry import NUMBERED_SUFFIXES, FunctionReader

    return FunctionReader(
        name="nanoscope",
        title="Bruker NanoScope force curve or force volume (.000-.999, .spm, .pfc)",
        suffixes=(*NUMBERED_SUFFIXES, ".spm", ".pfc"),
        reads="every channel (Amplitude, Phase, Deflection Error, Height Sensor, ...) of "
        "approach and retract in SI via the header's Sens. chain; force-volume maps lazily",
        extra=None,
        sniff_func=_sniff,
        read_func=read_nanoscope,
        describe_func=_describe,
    )


#: the registry's reader of this format (:mod:`tapgrowth.io.registry`)
READER = _reader()
