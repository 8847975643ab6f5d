"""CSV / TSV / whitespace tables with a header naming each column and its unit.

Header spellings recognised for a column (case-insensitive)::

    z [nm]     z (nm)     z_nm     z/nm     z in nm     Z Piezo [nm]     z       (bare: SI)

Column names (aliases): piezo displacement (``z``, ``piezo``, ``zpiezo``, ``z_piezo``,
``displacement``, ``distance``, ``zsensor``, ``piezo_m``), ``time`` (``t``), ``amplitude``
(``amp``, ``ampl``, ``a``, ``magnitude``, ``amplitude_m``), ``phase`` (``phi``),
``deflection`` (``defl``, ``normal force``, ``force``), ``segment`` (``direction``: the words
``approach``/``retract`` or ``0``/``1``) and ``curve`` (curve number, for several curves in
one table).  Other columns are ignored and listed by ``inspect``.

Comment lines starting with ``#`` before the header may carry metadata as ``# key: value``
with units: ``free_amplitude``, ``piezo_velocity``, ``spring_constant``,
``resonance_frequency``, ``quality_factor``, ``sensitivity`` (amplitude, m/V) and
``segment`` (the kind of a single-sweep file).

Segments.  Without a ``segment`` column, a table whose piezo column is monotonic is one
segment (``unknown`` direction, analysed as the retract unless ``# segment: approach``); a
table whose piezo goes one way then back is split at the turning point into an approach and
a retract.  Anything else is "non-monotonic displacement".
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tapgrowth.errors import DataError
from tapgrowth.io.curves import Curve, CurveMetadata, CurveSet, Segment
from tapgrowth.units import UnitError, parse_quantity, scale_to_si

__all__ = ["READER", "ColumnSpec", "parse_column_header", "read_tabular"]

# role -> aliases (normalised: lower case, separators collapsed to one space)
_ALIASES: dict[str, tuple[str, ...]] = {
    "piezo": (
        "z",
        "piezo",
        "zpiezo",
        "z piezo",
        "piezo z",
        "piezo displacement",
        "displacement",
        "distance",
        "zsensor",
        "z sensor",
        "z position",
        "piezo position",
        "zp",
        "sample displacement",
        "z displacement",
    ),
    "time": ("t", "time", "elapsed time"),
    "amplitude": (
        "amplitude",
        "amp",
        "ampl",
        "a",
        "magnitude",
        "oscillation amplitude",
        "amplitude signal",
        "r",
    ),
    "phase": ("phase", "phi", "phase shift"),
    "deflection": (
        "deflection",
        "defl",
        "normal force",
        "normalforce",
        "force",
        "vertical deflection",
    ),
    "segment": ("segment", "direction", "seg", "branch"),
    "curve": ("curve", "curve index", "curve number", "index of curve"),
}
_ROLE_OF = {alias: role for role, names in _ALIASES.items() for alias in names}

# SI unit of each role, and the units accepted there
_SI = {"piezo": "m", "time": "s", "phase": "rad"}
_AMPLITUDE_UNITS = ("m", "V")  # a length, or a voltage (uncalibrated)
_DEFLECTION_UNITS = ("m", "N", "V")

_BRACKET = re.compile(r"^(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")
_SLASH = re.compile(r"^(?P<name>[^/]+?)\s*/\s*(?P<unit>[A-Za-zµμ°%][\w/µμ°.*^-]*)\s*$")
_IN = re.compile(r"^(?P<name>.+?)\s+in\s+(?P<unit>\S+)\s*$", re.IGNORECASE)
_UNIT_SUFFIXES = (
    "nm",
    "um",
    "µm",
    "pm",
    "mm",
    "m",
    "v",
    "mv",
    "uv",
    "s",
    "ms",
    "us",
    "µs",
    "ns",
    "deg",
    "degree",
    "degrees",
    "rad",
    "hz",
    "khz",
    "n",
    "nn",
    "pn",
)


@dataclass(frozen=True)
class ColumnSpec:
    """A parsed column header.

    Attributes
    ----------
    header : str
        The header text as in the file.
    role : str or None
        ``piezo``, ``time``, ``amplitude``, ``phase``, ``deflection``, ``segment``, ``curve``,
        or None for a column not used.
    unit : str
        The unit as written (empty for a bare name).
    scale : float
        Factor to SI (1 for a bare name).
    si_unit : str
        The SI unit the values are in after scaling (``m``, ``V``, ``s``, ``rad``, ``N``, ``""``).
    """

    header: str
    role: str | None
    unit: str
    scale: float
    si_unit: str


def _normalise(name: str) -> str:
    return re.sub(r"[\s_\-.]+", " ", name.strip().lower()).strip()


def _clean_unit(unit: str) -> str:
    u = unit.strip().replace("µ", "u").replace("μ", "u")
    return {
        "deg": "degree",
        "degrees": "degree",
        "°": "degree",
        "a.u.": "",
        "au": "",
        "arb": "",
        "1": "",
    }.get(u.lower(), u)


def _split_name_unit(text: str) -> tuple[str, str]:
    t = text.strip().strip('"').strip("'")
    for pat in (_BRACKET, _SLASH, _IN):
        m = pat.match(t)
        if m and m.group("name").strip():
            return m.group("name").strip(), m.group("unit").strip()
    # name_unit suffix: "amplitude_nm", "z_m"
    m2 = re.match(r"^(?P<name>.+?)[_ ](?P<unit>[A-Za-zµμ]+)$", t)
    if (
        m2
        and m2.group("unit").lower() in _UNIT_SUFFIXES
        and _normalise(m2.group("name")) in _ROLE_OF
    ):
        return m2.group("name"), m2.group("unit")
    return t, ""


def parse_column_header(text: str, source: str = "") -> ColumnSpec:
    """Recognise a column header: its role and the factor that takes its unit to SI.

    Raises :class:`DataError` for a known column with a unit that is not of its dimension
    (``z [V]``) or that cannot be read at all (``amplitude [furlongs]``).
    """
    name, unit = _split_name_unit(text)
    role = _ROLE_OF.get(_normalise(name))
    unit = _clean_unit(unit)
    where = f"{source}: " if source else ""
    if role is None or role in ("segment", "curve"):
        return ColumnSpec(text, role, unit, 1.0, "")
    if role in _SI:
        si = _SI[role]
        candidates: tuple[str, ...] = (si,)
    elif role == "amplitude":
        candidates = _AMPLITUDE_UNITS
    else:
        candidates = _DEFLECTION_UNITS
    if not unit:
        return ColumnSpec(text, role, "", 1.0, candidates[0])
    for si in candidates:
        try:
            return ColumnSpec(text, role, unit, scale_to_si(unit, si), si)
        except UnitError:
            continue
    raise DataError(
        f"{where}column {text!r}: unknown unit {unit!r} for {role} "
        f"(expected a unit of {' or '.join(candidates)})"
    )


def _sniff_delimiter(line: str) -> str | None:
    for d in ("\t", ",", ";"):
        if d in line:
            return d
    return None  # whitespace


_META_KEYS = {
    "free_amplitude": ("m", "free_amplitude"),
    "free amplitude": ("m", "free_amplitude"),
    "a_f": ("m", "free_amplitude"),
    "piezo_velocity": ("m/s", "piezo_velocity"),
    "piezo velocity": ("m/s", "piezo_velocity"),
    "v_p": ("m/s", "piezo_velocity"),
    "spring_constant": ("N/m", "spring_constant"),
    "spring constant": ("N/m", "spring_constant"),
    "resonance_frequency": ("Hz", "resonance_frequency"),
    "resonance frequency": ("Hz", "resonance_frequency"),
    "quality_factor": ("", "quality_factor"),
    "quality factor": ("", "quality_factor"),
    "sensitivity": ("m/V", "sensitivity"),
}


def _looks_binary(raw: bytes) -> bool:
    if b"\x00" in raw[:4096]:
        return True
    try:
        raw[:65536].decode("utf-8")
    except UnicodeDecodeError as exc:
        # a cut in the middle of a multi-byte character at the end is fine
        return exc.start < min(len(raw), 65536) - 4
    return False


def read_tabular(path: str | Path, *, segment: str | None = None) -> CurveSet:
    """Read a delimited text table of curves (see the module docstring for the header).

    Parameters
    ----------
    path : path
        The file.
    segment : str, optional
        Kind of a single-sweep file (``approach``, ``retract``), overriding the header.

    Raises
    ------
    DataError
        Empty file, header only, binary content, no amplitude channel (the message lists the
        columns found), unknown unit, NaN values, non-monotonic displacement, too few points.
    """
    p = Path(path)
    src = str(p)
    if p.is_dir():
        raise DataError(f"{src}: is a directory, not a data file")
    raw = p.read_bytes()
    if not raw.strip():
        raise DataError(f"{src}: empty file")
    if _looks_binary(raw):
        raise DataError(f"{src}: binary content, not a text table (unknown format)")
    text = raw.decode("utf-8", errors="replace").lstrip("\ufeff")
    lines = text.splitlines()

    meta: dict[str, Any] = {}
    header_kv: dict[str, str] = {}
    i = 0
    while i < len(lines) and (not lines[i].strip() or lines[i].lstrip().startswith("#")):
        body = lines[i].lstrip().lstrip("#").strip()
        if ":" in body or "=" in body:
            key, _, value = body.partition(":") if ":" in body else body.partition("=")
            k, v = key.strip(), value.strip()
            header_kv[k] = v
            kk = k.lower()
            if kk in _META_KEYS:
                si, fname = _META_KEYS[kk]
                try:
                    meta[fname] = parse_quantity(v, si, name=f"{src}: header {k!r}")
                except UnitError as exc:
                    raise DataError(str(exc)) from None
            elif kk == "segment" and segment is None:
                segment = v.lower()
        i += 1
    if i >= len(lines):
        raise DataError(f"{src}: no table (comments only)")
    header_line = lines[i]
    delim = _sniff_delimiter(header_line)
    body_text = "\n".join(lines[i:])
    if delim is None:
        rows = [ln.split() for ln in lines[i:] if ln.strip() and not ln.lstrip().startswith("#")]
    else:
        rows = [
            r
            for r in csv.reader(io.StringIO(body_text), delimiter=delim)
            if any(c.strip() for c in r) and not r[0].lstrip().startswith("#")
        ]
    if not rows:  # e.g. a quoted first cell that reads as a comment once unquoted
        raise DataError(f"{src}: no table (every line is blank or a comment once parsed)")
    headers = [h.strip() for h in rows[0]]
    if all(_is_number(h) for h in headers if h):
        raise DataError(
            f"{src}: the first line is numbers, expected a header naming each "
            "column and its unit (e.g. 'z [nm], amplitude [nm]')"
        )
    specs = [parse_column_header(h, src) for h in headers]
    data_rows = rows[1:]
    if not data_rows:
        raise DataError(f"{src}: header only, no data rows")

    roles: dict[str, int] = {}
    for j, s in enumerate(specs):
        if s.role and s.role not in roles:
            roles[s.role] = j
    found = ", ".join(repr(h) for h in headers)
    if "amplitude" not in roles:
        raise DataError(f"{src}: no amplitude channel; channels found: {found}")
    if "piezo" not in roles:
        raise DataError(
            f"{src}: no piezo displacement column (z, piezo, distance...); channels found: {found}"
        )

    ncol = len(headers)
    numeric_roles = [r for r in roles if r not in ("segment",)]
    cols: dict[str, list[float]] = {r: [] for r in numeric_roles}
    seg_col: list[str] = []
    for irow, row in enumerate(data_rows):
        line_no = i + 2 + irow
        if len(row) < ncol:
            raise DataError(f"{src}: line {line_no} has {len(row)} fields, the header has {ncol}")
        for r in numeric_roles:
            cell = row[roles[r]].strip()
            try:
                val = float(cell)
            except ValueError:
                raise DataError(
                    f"{src}: line {line_no}, column {headers[roles[r]]!r}: {cell!r} is not a number"
                ) from None
            if not math.isfinite(val):
                raise DataError(
                    f"{src}: line {line_no}, column {headers[roles[r]]!r}: NaN/inf value"
                )
            cols[r].append(val)
        if "segment" in roles:
            seg_col.append(row[roles["segment"]].strip().lower())

    arrays = {
        r: np.asarray(v, dtype=np.float64) * specs[roles[r]].scale
        for r, v in cols.items()
        if r != "curve"
    }
    amp_unit = specs[roles["amplitude"]].si_unit
    defl_unit = specs[roles["deflection"]].si_unit if "deflection" in roles else ""
    md = CurveMetadata(
        source=src,
        format="tabular",
        header=header_kv,
        **meta,
    )

    curve_ids = np.asarray(cols["curve"]) if "curve" in cols else np.zeros(len(data_rows))
    curves: list[Curve] = []
    for n, cid in enumerate(dict.fromkeys(curve_ids.tolist())):
        sel = np.flatnonzero(curve_ids == cid)
        label = f"{cid:g}" if "curve" in cols else "0"
        segs = _segments(
            arrays,
            sel,
            [seg_col[j] for j in sel] if seg_col else None,
            amp_unit,
            defl_unit,
            segment,
            f"{src} curve {label}",
        )
        curve = Curve(index=n, segments=tuple(segs), metadata=md, label=label)
        curve.validate()
        if "sensitivity" in meta and amp_unit == "V":
            curve = curve.calibrated(meta["sensitivity"])
        curves.append(curve)
    return CurveSet(source=src, format="tabular", curves=tuple(curves), header=header_kv)


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def _kind_of(word: str, where: str) -> str:
    w = word.strip().lower()
    if w in ("approach", "app", "extend", "ext", "forward", "fwd", "trace", "down", "0"):
        return "approach"
    if w in ("retract", "ret", "retraction", "backward", "bwd", "retrace", "up", "1"):
        return "retract"
    raise DataError(f"{where}: segment value {word!r} is neither approach nor retract")


def _make_segment(
    kind: str, arrays: dict[str, np.ndarray], idx: np.ndarray, amp_unit: str, defl_unit: str
) -> Segment:
    def pick(r: str) -> np.ndarray | None:
        return arrays[r][idx] if r in arrays else None

    t = pick("time")
    return Segment(
        kind=kind,
        piezo=arrays["piezo"][idx],
        amplitude=arrays["amplitude"][idx],
        amplitude_unit=amp_unit,
        time=None if t is None else t - t[0],
        phase=pick("phase"),
        deflection=pick("deflection"),
        deflection_unit=defl_unit if "deflection" in arrays else "",
    )


def _segments(
    arrays: dict[str, np.ndarray],
    sel: np.ndarray,
    seg_words: list[str] | None,
    amp_unit: str,
    defl_unit: str,
    single_kind: str | None,
    where: str,
) -> list[Segment]:
    if seg_words is not None:
        kinds = [_kind_of(w, where) for w in seg_words]
        out: list[Segment] = []
        start = 0
        for j in range(1, len(kinds) + 1):
            if j == len(kinds) or kinds[j] != kinds[start]:
                out.append(_make_segment(kinds[start], arrays, sel[start:j], amp_unit, defl_unit))
                start = j
        return out
    z = arrays["piezo"][sel]
    if z.size < 2:
        return [_make_segment("unknown", arrays, sel, amp_unit, defl_unit)]
    d = np.sign(np.diff(z))
    changes = np.flatnonzero(d[1:] != d[:-1])
    if changes.size == 0:
        kind = "unknown" if single_kind is None else _kind_of(single_kind, where)
        return [_make_segment(kind, arrays, sel, amp_unit, defl_unit)]
    if changes.size == 1 and np.all(d != 0):
        k = int(changes[0]) + 1  # index of the turning point
        return [
            _make_segment("approach", arrays, sel[: k + 1], amp_unit, defl_unit),
            _make_segment("retract", arrays, sel[k:], amp_unit, defl_unit),
        ]
    raise DataError(
        f"{where}: piezo displacement is not monotonic (it changes direction "
        f"{changes.size} times; give a 'segment' column to mark approach/retract)"
    )


# ---------------------------------------------------------------- the reader of the registry


def _sniff(path: Path) -> bool:
    """Any file that is text (the fallback of the registry: it is sniffed last)."""
    with open(path, "rb") as fh:
        head = fh.read(8192)
    return bool(head.strip()) and not _looks_binary(head)


def _read(path: Path, *, sensitivity: float | None = None, invert: bool | None = None) -> CurveSet:
    cs = read_tabular(path)
    if invert:
        cs = cs.map(lambda c: c.inverted())
    return cs.calibrated(sensitivity) if sensitivity is not None else cs


def _reader() -> Any:
    from tapgrowth.io.registry import FunctionReader

    return FunctionReader(
        name="tabular",
        title="CSV/TSV/whitespace text table with a header naming columns and units",
        suffixes=(".csv", ".tsv", ".txt", ".dat", ".tab"),
        reads="piezo, amplitude, phase, deflection, time, segment and curve columns",
        extra=None,
        sniff_func=_sniff,
        read_func=_read,
    )


#: the registry's reader of this format (:mod:`tapgrowth.io.registry`)
READER = _reader()
