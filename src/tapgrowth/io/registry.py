"""The registry of file readers: which formats tapgrowth knows, in which order it sniffs them.

Every reader is a module of :mod:`tapgrowth.io` exposing a ``READER`` object that follows the
:class:`~tapgrowth.io.reader.Reader` contract.  :data:`ENTRIES` lists them as
``(name, module)`` in sniffing order: the most specific content signatures first (magic
bytes, header keys), the generic text table last.  A module is imported only when its
reader is needed (sniffing reaches it, ``format=`` names it, or ``tapgrowth formats`` lists
everything), so that ``import tapgrowth.io`` and the command line stay fast.

Adding a reader: write ``tapgrowth/io/NAME.py`` with ``READER``, add one line to
:data:`ENTRIES` and a small test file under ``tests/data/``; the registry tests (protocol,
docs table, confusion matrix of the sniffers) pick it up.  See docs/development.md.

Readers that recognise a format without reading curves from it (an image file, a contact-mode
export, a format whose library is not maintained) raise a one-line
:class:`~tapgrowth.errors.DataError` naming the format, the channels present and what would
be needed: no AFM file ever gets "unknown format".
"""

from __future__ import annotations

import atexit
import importlib
import importlib.util
import os
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tapgrowth.errors import DataError, ParameterError
from tapgrowth.io.curves import CurveSet
from tapgrowth.io.reader import Reader

__all__ = [
    "ENTRIES",
    "EXTRA_MODULES",
    "NUMBERED_SUFFIXES",
    "FunctionReader",
    "MapSource",
    "close_cached",
    "describe",
    "detect",
    "docs_table",
    "extra_installed",
    "formats_table",
    "load",
    "names",
    "open_map",
    "pixel_curve",
    "reader",
    "readers",
    "suffix_text",
    "with_calibration",
]

#: (format name, module holding its ``READER``), in sniffing order.
ENTRIES: tuple[tuple[str, str], ...] = (
    ("wsxm", "tapgrowth.io.wsxm"),
    ("forcevolume", "tapgrowth.io.forcevolume"),
    ("nanonis", "tapgrowth.io.extras"),
    ("nanoscope", "tapgrowth.io.nanoscope"),
    ("jpk", "tapgrowth.io.jpk"),
    ("igor", "tapgrowth.io.igor"),
    ("ardf", "tapgrowth.io.others"),
    ("nanoscope-image", "tapgrowth.io.others"),
    ("jpk-zip", "tapgrowth.io.others"),
    ("jpk-image", "tapgrowth.io.others"),
    ("park-tiff", "tapgrowth.io.others"),
    ("ntmdt-mdt", "tapgrowth.io.others"),
    ("nanosurf-nid", "tapgrowth.io.others"),
    ("nanosurf-nhf", "tapgrowth.io.others"),
    ("gwyddion", "tapgrowth.io.others"),
    ("uff", "tapgrowth.io.others"),
    ("ntmdt-text", "tapgrowth.io.others"),
    ("afmworkshop-csv", "tapgrowth.io.others"),
    ("tabular", "tapgrowth.io.tabular"),
)

#: optional-dependency extra -> the module it installs (to say whether it is installed)
EXTRA_MODULES: dict[str, str] = {
    "nanonis": "nanonis_xarray",
    "igor": "igor2",
    "netcdf": "h5netcdf",
}


#: ``.000`` … ``.999``: the numbered suffixes of Bruker NanoScope files (the capture number)
NUMBERED_SUFFIXES: tuple[str, ...] = tuple(f".{i:03d}" for i in range(1000))


@dataclass
class FunctionReader:
    """A :class:`~tapgrowth.io.reader.Reader` made of two functions (most readers).

    ``read_func(path, sensitivity=..., invert=...)`` returns the curves; ``describe_func``
    (optional) returns the rows of ``inspect`` without needing an amplitude channel.
    Attributes as in the contract; ``sniff_func`` must not raise.  ``recognised_only``:
    the format is detected and described but no curve is read from it (the refusals of
    :mod:`tapgrowth.io.others`).
    """

    name: str
    title: str
    suffixes: tuple[str, ...]
    reads: str
    extra: str | None
    sniff_func: Callable[[Path], bool]
    read_func: Callable[..., CurveSet]
    describe_func: Callable[..., dict[str, Any]] | None = None
    docs: str = ""
    recognised_only: bool = False

    def sniff(self, path: Path) -> bool:
        """True when ``path`` holds this format (from its content); never raises."""
        try:
            return bool(self.sniff_func(Path(path)))
        except Exception:  # a sniffer must answer False on any input
            return False

    def read(
        self, path: Path, *, sensitivity: float | None = None, invert: bool | None = None
    ) -> CurveSet:
        """Read ``path`` into a :class:`CurveSet` (SI, calibrated)."""
        return self.read_func(Path(path), sensitivity=sensitivity, invert=invert)


_READERS: dict[str, Reader] = {}


def names() -> tuple[str, ...]:
    """The format names, in sniffing order (what ``load(format=...)`` accepts)."""
    return tuple(n for n, _ in ENTRIES)


def reader(name: str) -> Reader:
    """The reader called ``name`` (imports its module on first use)."""
    if name in _READERS:
        return _READERS[name]
    mods = dict(ENTRIES)
    if name not in mods:
        raise ParameterError(f"format = {name!r}: must be one of {', '.join(names())}")
    module = importlib.import_module(mods[name])
    obj: Any = getattr(module, "READERS", {}).get(name) if hasattr(module, "READERS") else None
    if obj is None:
        obj = getattr(module, "READER", None)
    if obj is None or getattr(obj, "name", None) != name:
        raise ParameterError(f"format {name!r}: module {mods[name]} has no READER for it")
    _READERS[name] = obj
    return obj  # type: ignore[no-any-return]


def readers() -> list[Reader]:
    """Every registered reader, in sniffing order (imports all reader modules)."""
    return [reader(n) for n in names()]


def extra_installed(extra: str | None) -> bool:
    """Whether the optional dependency of ``extra`` is importable (True for ``None``)."""
    if extra is None:
        return True
    module = EXTRA_MODULES.get(extra, extra)
    return importlib.util.find_spec(module) is not None


def formats_table() -> list[dict[str, Any]]:
    """One row per format: name, title, suffixes (every one: NanoScope's ``.000`` …
    ``.999`` each), reads, extra, installed, and ``recognised_only`` (detected and
    described, no curve read from it) — what ``formats`` prints."""
    rows = []
    for r in readers():
        rows.append(
            {
                "name": r.name,
                "title": r.title,
                "suffixes": list(r.suffixes),
                "reads": r.reads,
                "extra": r.extra,
                "installed": extra_installed(r.extra),
                "recognised_only": bool(getattr(r, "recognised_only", False)),
            }
        )
    return rows


def suffix_text(suffixes: list[str] | tuple[str, ...], code: bool = False) -> str:
    """The suffixes for people: a run of :data:`NUMBERED_SUFFIXES` shown as its ends
    (``.000–.999``), the others as they are; ``code`` wraps each in backticks."""
    q = "`" if code else ""
    numbered = [s for s in suffixes if s in NUMBERED_SUFFIXES]
    out: list[str] = []
    for s in suffixes:
        if s in NUMBERED_SUFFIXES:
            if s == numbered[0]:
                out.append(
                    f"{q}{s}{q}" if len(numbered) == 1 else f"{q}{s}{q}–{q}{numbered[-1]}{q}"
                )
            continue
        out.append(f"{q}{s}{q}")
    return ", ".join(out)


def docs_table() -> str:
    """The Markdown table of every format (docs/data.md holds it; a test compares)."""
    out = [
        "| format | what | suffixes | reads | extra |",
        "|---|---|---|---|---|",
    ]
    for r in formats_table():
        suffixes = suffix_text(r["suffixes"], code=True)
        extra = f"`{r['extra']}`" if r["extra"] else "-"
        out.append(f"| `{r['name']}` | {r['title']} | {suffixes} | {r['reads']} | {extra} |")
    return "\n".join(out) + "\n"


def _check_file(p: Path) -> None:
    if p.is_dir():
        raise DataError(f"{p}: is a directory, not a data file")
    if not p.exists():
        raise DataError(f"{p}: no such file")
    try:
        size = p.stat().st_size
    except OSError as exc:
        raise DataError(f"{p}: cannot be read ({exc.strerror})") from None
    if size == 0:
        raise DataError(f"{p}: empty file (0 bytes)")


def detect(path: str | Path) -> Reader:
    """The first reader, in registry order, whose ``sniff`` accepts the file.

    The generic text table accepts any text, so every file gets a reader; a binary file no
    reader knows is refused by the table reader ("binary content ... unknown format").
    """
    p = Path(path)
    _check_file(p)
    for n in names():
        r = reader(n)
        if r.sniff(p):
            return r
    return reader("tabular")


def load(
    path: str | Path,
    *,
    sensitivity: float | None = None,
    invert: bool | None = None,
    format: str | None = None,
) -> CurveSet:
    """Read ``path`` with the reader ``format`` (default: the one that sniffs it)."""
    p = Path(path)
    _check_file(p)
    r = reader(format) if format is not None else detect(p)
    try:
        return r.read(p, sensitivity=sensitivity, invert=invert)
    except MemoryError:
        raise DataError(f"{p}: too large to read whole") from None


# ---------------------------------------------------------------- inspect rows


def describe(
    path: str | Path,
    *,
    sensitivity: float | None = None,
    invert: bool | None = None,
    format: str | None = None,
    deflection_sensitivity: float | None = None,
    spring_constant: float | None = None,
) -> dict[str, Any]:
    """What ``inspect`` shows: file, format, curves, and per channel its unit and calibration.

    Returns ``{"file", "format", "title", "n_curves", "channels": [row...], "metadata",
    "curves": [...], "usable", "reason"}``; each channel row is ``{"channel", "unit",
    "sensitivity", "sensitivity_unit", "source", "note"}`` (``source``: the header key the
    sensitivity came from, ``"--sensitivity"``, or ``"none"``).  A reader with a
    ``describe_func`` (NanoScope, the recognised-only formats) answers without needing an
    amplitude channel; others are read and summarised.  ``deflection_sensitivity`` [m/V]
    and ``spring_constant`` [N/m] replace the file's (see
    :meth:`~tapgrowth.io.curves.Curve.with_calibration`); ``metadata["sources"]`` says
    where each value came from, ``warnings`` what the header gets wrong.
    """
    p = Path(path)
    _check_file(p)
    r = reader(format) if format is not None else detect(p)
    fn = getattr(r, "describe_func", None)
    if fn is not None:
        d = dict(fn(p, sensitivity=sensitivity, invert=invert))
        d.setdefault("format", r.name)
        d.setdefault("title", r.title)
        return with_calibration(d, deflection_sensitivity, spring_constant)
    cs = r.read(p, sensitivity=sensitivity, invert=invert)
    cs = cs.with_calibration(
        deflection_sensitivity=deflection_sensitivity, spring_constant=spring_constant
    )
    d = summarise(cs, title=r.title, sensitivity=sensitivity)
    d["warnings"] = list(cs[0].metadata.warnings)
    if deflection_sensitivity is not None:
        for row in d["channels"]:
            if row["channel"] == "deflection":
                row.update(
                    sensitivity=deflection_sensitivity,
                    sensitivity_unit="m/V",
                    source="--deflection-sensitivity",
                )
    return d


#: channel names of a deflection in the ``describe`` rows of the readers
_DEFLECTION_NAMES = ("deflection", "vdeflection", "defl", "deflv", "deflection error")


def with_calibration(
    d: dict[str, Any], deflection_sensitivity: float | None, spring_constant: float | None
) -> dict[str, Any]:
    """A :func:`describe` dictionary with the user's deflection sensitivity [m/V] and spring
    constant [N/m] in place of the file's (channel rows, metadata, curves; sources say so).
    :class:`ParameterError` naming the option for a file without a deflection channel."""
    if deflection_sensitivity is None and spring_constant is None:
        return d
    rows = d.get("channels") or []
    if deflection_sensitivity is not None:
        defl = [
            row
            for row in rows
            if row.get("role") == "deflection" or str(row["channel"]).lower() in _DEFLECTION_NAMES
        ]
        if not defl:
            names = ", ".join(str(row["channel"]) for row in rows)
            raise ParameterError(
                f"--deflection-sensitivity: {d['file']} has no deflection channel "
                f"(channels: {names})"
            )
        for row in defl:
            if row.get("unit") not in ("V", "m"):
                raise ParameterError(
                    f"--deflection-sensitivity: the deflection of {d['file']} "
                    f"({row['channel']}) is in {row.get('unit') or 'no unit'}, not in V or m: "
                    "a deflection sensitivity alone cannot recalibrate it"
                )
        for row in defl:
            old = row.get("sensitivity") if row.get("sensitivity_unit") == "m/V" else None
            was = f"replaces the file's {old * 1e9:.6g} nm/V" if old else "the file states none"
            row.update(
                unit="m",
                sensitivity=deflection_sensitivity,
                sensitivity_unit="m/V",
                source="--deflection-sensitivity",
                note="; ".join(x for x in (row.get("note", ""), was) if x),
            )
    for md in [d.get("metadata") or {}, *(c.get("metadata") or {} for c in d.get("curves") or [])]:
        sources = dict(md.get("sources") or {})
        if deflection_sensitivity is not None:
            md["deflection_sensitivity"] = deflection_sensitivity
            sources["deflection_sensitivity"] = "--deflection-sensitivity"
        if spring_constant is not None:
            md["spring_constant"] = spring_constant
            sources["spring_constant"] = "--spring-constant"
        md["sources"] = sources
    if deflection_sensitivity is not None:
        for c in d.get("curves") or []:
            for seg in c.get("segments") or []:
                if "deflection" in seg.get("channels", {}):
                    seg["channels"]["deflection"] = "m"
    return d


def summarise(cs: CurveSet, *, title: str = "", sensitivity: float | None = None) -> dict[str, Any]:
    """The ``describe`` dictionary of curves already read."""
    curves = [c.summary_dict() for c in cs]
    c0 = cs[0]
    md = c0.metadata
    if sensitivity is not None and c0.amplitude_unit == "m":
        source = "--sensitivity"
    elif md.sensitivity is not None:
        source = "file header"
    else:
        source = "none"
    note = "" if c0.amplitude_unit == "m" else "amplitude stays in V: give --sensitivity"
    rows = [
        {
            "channel": ch,
            "unit": unit,
            "sensitivity": md.sensitivity if ch == "amplitude" else None,
            "sensitivity_unit": "m/V" if ch == "amplitude" and md.sensitivity else "",
            "source": source if ch == "amplitude" else "",
            "note": note if ch == "amplitude" else "",
        }
        for ch, unit in c0.segments[0].channels().items()
    ]
    return {
        "file": cs.source,
        "format": cs.format,
        "title": title,
        "n_curves": len(cs),
        "channels": rows,
        "metadata": md.summary(),
        "curves": curves,
        "usable": True,
        "reason": "",
    }


# ---------------------------------------------------------------- maps read lazily


class MapSource:
    """A force-volume map opened lazily: ``shape``, ``x``, ``y``, ``curve(iy, ix)``, close.

    The netCDF container (:class:`~tapgrowth.io.forcevolume.ForceVolume`) and NanoScope
    force-volume files (:class:`~tapgrowth.io.nanoscope.NanoscopeFile`) both provide it.
    """

    shape: tuple[int, int]
    x: Any
    y: Any

    def curve(self, iy: int, ix: int) -> Any:  # pragma: no cover - protocol
        raise NotImplementedError

    def close(self) -> None:  # pragma: no cover - protocol
        raise NotImplementedError


#: format -> (module, function(path, sensitivity=, invert=)) opening a map, or returning None
#: for a file that is not one; a reader module not listed here that defines ``open_map``
#: is used the same way
_MAP_OPENERS: dict[str, tuple[str, str]] = {
    "forcevolume": ("tapgrowth.io.forcevolume", "load_force_volume"),
}


def open_map(
    path: str | Path, *, sensitivity: float | None = None, invert: bool | None = None
) -> Any | None:
    """The file as a lazily read map (its curves read one by one), or None if it is not one.

    The caller closes it (a context manager).
    """
    p = Path(path)
    _check_file(p)
    r = detect(p)
    module, attr = _MAP_OPENERS.get(r.name, (dict(ENTRIES)[r.name], "open_map"))
    opener = getattr(importlib.import_module(module), attr, None)
    if opener is None:
        return None
    return opener(p, sensitivity=sensitivity, invert=invert)


_CACHE: dict[tuple[str, float | None, bool | None], tuple[int, int, Any]] = {}


def pixel_curve(
    path: str, iy: int, ix: int, sensitivity: float | None = None, invert: bool | None = None
) -> Any:
    """The curve of pixel (iy, ix) of a map file, from a per-process cache of open maps.

    For batch workers: the file is reopened when it changed (mtime) or in a new process.
    """
    key = (path, sensitivity, invert)
    mtime = os.stat(path).st_mtime_ns
    hit = _CACHE.get(key)
    if hit is None or hit[0] != os.getpid() or hit[1] != mtime:
        if hit is not None and hit[0] == os.getpid():
            hit[2].close()
        fv = open_map(path, sensitivity=sensitivity, invert=invert)
        if fv is None:
            raise DataError(f"{path}: not a force-volume map")
        _CACHE[key] = (os.getpid(), mtime, fv)
    return _CACHE[key][2].curve(iy, ix)


def close_cached() -> None:
    """Close the maps :func:`pixel_curve` opened in this process."""
    for key, (pid, _m, fv) in list(_CACHE.items()):
        if pid == os.getpid():
            fv.close()
        del _CACHE[key]


atexit.register(close_cached)


def iter_entries() -> Iterator[tuple[str, str]]:
    """``(name, module)`` of every registered reader."""
    yield from ENTRIES


def header_text(mapping: Mapping[str, str]) -> dict[str, str]:
    """A plain ``{key: text}`` copy of a header mapping (JSON-ready)."""
    return {str(k): str(v) for k, v in mapping.items()}
