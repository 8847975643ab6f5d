"""Amplitude force-volume maps: a simple self-describing netCDF-4/HDF5 container.

No maintained reader exists for amplitude force-volume data, so tapgrowth defines one
(format version 1), written and read with xarray/h5netcdf (extra ``netcdf``):

Dimensions ``(y, x, sample)``: ``ny × nx`` pixels, ``sample`` points per curve.

=====================  ===================  ==========================================
variable               dimensions           meaning (``units`` attribute)
=====================  ===================  ==========================================
``amplitude``          (y, x, sample)       oscillation amplitude; ``m`` (any length
                                            unit, e.g. ``nm``) or ``V`` (uncalibrated)
``piezo``              (sample) or          piezo (sample) displacement; a length unit
                       (y, x, sample)
``time`` (optional)    (sample) or          acquisition time; a time unit
                       (y, x, sample)
``phase`` (optional)   (y, x, sample)       phase; ``rad`` or ``deg``
``deflection`` (opt.)  (y, x, sample)       static deflection; ``m``, ``N`` or ``V``
``segment`` (opt.)     (sample)             0 approach, 1 retract, 2 unknown, 3 pause,
                                            4 modulation (``flag_values``/
                                            ``flag_meanings``); absent: one segment of
                                            unknown direction, analysed as the retract;
                                            a pause or modulation needs ``time`` (its
                                            x axis)
``free_amplitude``     (y, x)               A_f per pixel (optional); same unit family
(optional)                                  as ``amplitude``
``y``, ``x`` (coords)  (y), (x)             pixel positions (optional), a length unit
=====================  ===================  ==========================================

Global attributes: ``tapgrowth_format = "force-volume"`` and ``tapgrowth_format_version = 1``
(these mark the file; :func:`is_force_volume` checks them), and optionally
``free_amplitude`` [m] (all pixels; a per-pixel variable wins), ``piezo_velocity`` [m/s],
``spring_constant`` [N/m], ``resonance_frequency`` [Hz], ``quality_factor`` [1],
``sensitivity`` [m/V] (recorded, not applied), ``title``.  Attribute values are SI.

Arrays are in acquisition order (time increasing) along ``sample``.

Reading is lazy: :func:`load_force_volume` opens the file and reads nothing but the
header; :meth:`ForceVolume.curve` reads one pixel (``n_samples`` values of each channel,
one HDF5 hyperslab) and :meth:`ForceVolume.iter_curves` walks the pixels one map row at a
time, so a 128 × 128 map never exists as 16 384 :class:`Curve` objects at once.  Batch
workers reopen the file by path (:func:`pixel_curve`, a per-process cache), so on a
cluster the file must be visible to the workers at the same path.

>>> from tapgrowth.analysis.synthetic import synthetic_force_volume   # doctest: +SKIP
>>> m = synthetic_force_volume(8, 8, seed=1)                          # doctest: +SKIP
>>> write_force_volume("map.nc", **m.arrays())                        # doctest: +SKIP
>>> fv = load_force_volume("map.nc"); fv.shape                        # doctest: +SKIP
(8, 8)
"""

from __future__ import annotations

import atexit
import itertools
import math
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.errors import DataError, MissingExtraError, ParameterError
from tapgrowth.io.curves import DWELL_KINDS, Curve, CurveMetadata, CurveSet, Segment

__all__ = [
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "READER",
    "SEGMENT_CODES",
    "ForceVolume",
    "is_force_volume",
    "load_force_volume",
    "pixel_curve",
    "pixel_label",
    "write_force_volume",
]

FORMAT_NAME = "force-volume"
FORMAT_VERSION = 1
#: segment code -> kind, in the ``segment`` variable (every kind of
#: :data:`tapgrowth.io.curves.SEGMENT_KINDS`; a test checks that none is missing)
SEGMENT_CODES = {0: "approach", 1: "retract", 2: "unknown", 3: "pause", 4: "modulation"}
_HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"
_SUFFIXES = {".nc", ".nc4", ".h5", ".hdf5", ".cdf"}
_META_ATTRS = {
    "piezo_velocity": "m/s",
    "spring_constant": "N/m",
    "resonance_frequency": "Hz",
    "quality_factor": "",
    "sensitivity": "m/V",
}
FloatArray = NDArray[np.float64]


def pixel_label(iy: int, ix: int) -> str:
    """The curve label of pixel (iy, ix): ``"iy,ix"`` (what ``--curve`` accepts)."""
    return f"{iy},{ix}"


def _h5netcdf() -> Any:
    try:
        import h5netcdf
    except ImportError:
        raise MissingExtraError("h5netcdf", "netcdf") from None
    return h5netcdf


def _text(v: Any) -> str:
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray) and v.size == 1:
        return _text(v.reshape(-1)[0])
    return str(v)


def _number(v: Any) -> float | None:
    try:
        x = float(np.asarray(v).reshape(-1)[0])
    except (TypeError, ValueError, IndexError):
        return None
    return x if math.isfinite(x) else None


def is_force_volume(path: str | Path) -> bool:
    """Whether ``path`` is an HDF5/netCDF-4 file carrying ``tapgrowth_format = force-volume``."""
    p = Path(path)
    if p.suffix.lower() not in _SUFFIXES or not p.is_file():
        return False
    with open(p, "rb") as fh:
        if fh.read(8) != _HDF5_MAGIC:
            return False
    try:
        import h5py
    except ImportError:  # pragma: no cover - h5py comes with h5netcdf
        return False
    try:
        with h5py.File(p, "r") as f:
            return _text(f.attrs.get("tapgrowth_format", "")) == FORMAT_NAME
    except OSError:
        return False


def _unit_scale(unit: str, kinds: Mapping[str, str], what: str, src: str) -> tuple[float, str]:
    """(factor to SI, SI unit) for ``unit``, trying each SI unit of ``kinds`` in turn."""
    from tapgrowth.units import UnitError, scale_to_si

    u = unit.strip()
    if u in kinds:
        return 1.0, kinds[u]
    for si in dict.fromkeys(kinds.values()):
        try:
            return scale_to_si(u or si, si), si
        except UnitError:
            continue
    raise DataError(
        f"{src}: {what} unit {unit!r} unknown (expected one of {', '.join(sorted(kinds))})"
    )


@dataclass
class ForceVolume:
    """An opened force-volume file (reads pixels on demand); a context manager.

    Attributes
    ----------
    path : str
        The file.
    shape : tuple of int
        (ny, nx) pixels.
    n_samples : int
        Points per curve.
    channels : dict
        ``{channel: unit as stored}`` (``amplitude``, ``piezo``, ``time``...).
    dims : dict
        ``{dimension: length}``.
    amplitude_unit : str
        ``"m"`` or ``"V"`` once scaled to SI.
    metadata : CurveMetadata
        The file-level metadata shared by every pixel (SI).
    attrs : dict
        The global attributes as text.
    x, y : ndarray or None
        Pixel positions [m] if the file has them.
    """

    path: str
    shape: tuple[int, int]
    n_samples: int
    channels: dict[str, str]
    dims: dict[str, int]
    amplitude_unit: str
    metadata: CurveMetadata
    attrs: dict[str, str] = field(default_factory=dict)
    x: FloatArray | None = None
    y: FloatArray | None = None
    _file: Any = None
    _scales: dict[str, float] = field(default_factory=dict)
    _kinds: list[tuple[str, int, int]] = field(default_factory=list)
    _shared: dict[str, FloatArray] = field(default_factory=dict)
    _free_amplitude: FloatArray | None = None
    _invert: bool = False
    _sensitivity: float | None = None

    def __len__(self) -> int:
        return self.shape[0] * self.shape[1]

    def __enter__(self) -> ForceVolume:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the file (idempotent)."""
        if self._file is not None:
            self._file.close()
            self._file = None

    def _var(self, name: str) -> Any:
        if self._file is None:
            raise DataError(f"{self.path}: the force-volume file is closed")
        return self._file.variables[name]

    def free_amplitude_at(self, iy: int, ix: int) -> float | None:
        """A_f of pixel (iy, ix) [m, or V while uncalibrated], None if not stated."""
        if self._free_amplitude is not None:
            return _number(self._free_amplitude[iy, ix])
        return self.metadata.free_amplitude

    def _channel(self, name: str, iy: int, ix: int) -> FloatArray | None:
        if name in self._shared:
            return self._shared[name]
        if name not in self._scales:
            return None
        raw = np.asarray(self._var(name)[iy, ix, :], dtype=np.float64)
        return raw * self._scales[name]

    def curve(self, iy: int, ix: int) -> Curve:
        """The curve of pixel (iy, ix) (0-based; y the slow axis), read from the file."""
        ny, nx = self.shape
        if not (0 <= iy < ny and 0 <= ix < nx):
            raise DataError(f"{self.path}: no pixel ({iy}, {ix}) in a {ny} × {nx} map")
        amp = self._channel("amplitude", iy, ix)
        assert amp is not None
        piezo = self._channel("piezo", iy, ix)
        assert piezo is not None
        time = self._channel("time", iy, ix)
        phase = self._channel("phase", iy, ix)
        defl = self._channel("deflection", iy, ix)
        segs = []
        for kind, a, b in self._kinds:
            segs.append(
                Segment(
                    kind=kind,
                    piezo=piezo[a:b],
                    amplitude=amp[a:b],
                    amplitude_unit=self.amplitude_unit,
                    time=None if time is None else time[a:b] - time[a],
                    phase=None if phase is None else phase[a:b],
                    deflection=None if defl is None else defl[a:b],
                    deflection_unit=self.channels.get("deflection_si", ""),
                )
            )
        md = self.metadata
        a_f = self.free_amplitude_at(iy, ix)
        c = Curve(
            index=iy * nx + ix,
            segments=tuple(segs),
            metadata=CurveMetadata(**{**_md_fields(md), "free_amplitude": a_f}),
            label=pixel_label(iy, ix),
        )
        if self._invert:
            c = c.inverted()
        if self._sensitivity is not None:
            c = c.calibrated(self._sensitivity)
        return c

    def iter_curves(self) -> Iterator[tuple[tuple[int, int], Curve]]:
        """``((iy, ix), curve)`` for every pixel, row by row, read lazily."""
        ny, nx = self.shape
        for iy in range(ny):
            for ix in range(nx):
                yield (iy, ix), self.curve(iy, ix)

    def to_curveset(self) -> CurveSet:
        """Every pixel as a :class:`CurveSet` (materialises all curves: small maps only)."""
        return CurveSet(
            source=self.path,
            format="forcevolume",
            curves=tuple(c for _, c in self.iter_curves()),
            header=dict(self.attrs),
        )

    def describe(self) -> dict[str, Any]:
        """What ``tapgrowth inspect`` shows: dims, channels with units, segments, metadata."""
        return {
            "file": self.path,
            "format": "forcevolume",
            "dims": dict(self.dims),
            "shape": list(self.shape),
            "n_curves": len(self),
            "n_samples": self.n_samples,
            "channels": {k: v for k, v in self.channels.items() if not k.endswith("_si")},
            "amplitude_unit": self.amplitude_unit,
            "segments": [{"kind": k, "start": a, "stop": b} for k, a, b in self._kinds],
            "free_amplitude_per_pixel": self._free_amplitude is not None,
            "metadata": self.metadata.summary(),
            "attrs": dict(self.attrs),
        }


def _md_fields(md: CurveMetadata) -> dict[str, Any]:
    import dataclasses

    return {f.name: getattr(md, f.name) for f in dataclasses.fields(md)}


_LENGTH = {"m": "m"}
_AMPLITUDE = {"m": "m", "V": "V"}
_TIME = {"s": "s"}
_PHASE = {"rad": "rad", "deg": "deg"}
_DEFLECTION = {"m": "m", "N": "N", "V": "V"}


def load_force_volume(
    path: str | Path, *, sensitivity: float | None = None, invert: bool | None = None
) -> ForceVolume:
    """Open a force-volume container (format in the module docstring); reads the header.

    ``sensitivity`` [m/V] calibrates an amplitude stored in V; ``invert`` changes its sign.
    Close it (or use ``with``) when done.

    Raises
    ------
    DataError
        Not a force-volume file, a missing amplitude/piezo variable, wrong dimensions or units.
    """
    p = Path(path)
    src = str(p)
    if p.is_dir():
        raise DataError(f"{p}: is a directory, not a data file")
    if not p.exists():
        raise DataError(f"{p}: no such file")
    h5netcdf = _h5netcdf()
    try:
        f = h5netcdf.File(p, "r")
    except Exception as exc:  # h5py raises OSError and others on a damaged file
        raise DataError(f"{src}: not a readable netCDF-4/HDF5 file ({exc})") from None
    try:
        return _open(f, src, sensitivity, invert)
    except BaseException:
        f.close()
        raise


def _open(f: Any, src: str, sensitivity: float | None, invert: bool | None) -> ForceVolume:
    from tapgrowth.units import scale_to_si

    attrs = {str(k): _text(v) for k, v in f.attrs.items()}
    if attrs.get("tapgrowth_format") != FORMAT_NAME:
        raise DataError(
            f"{src}: not a tapgrowth force-volume file (no attribute "
            f"tapgrowth_format = {FORMAT_NAME!r})"
        )
    version = _number(f.attrs.get("tapgrowth_format_version", FORMAT_VERSION))
    if version is not None and int(version) > FORMAT_VERSION:
        raise DataError(
            f"{src}: force-volume format version {int(version)} is newer than this reader"
        )
    names = set(f.variables)
    for need in ("amplitude", "piezo"):
        if need not in names:
            raise DataError(
                f"{src}: force-volume file has no {need!r} variable; variables found: "
                f"{', '.join(sorted(names)) or 'none'}"
            )
    amp = f.variables["amplitude"]
    if tuple(amp.dimensions) != ("y", "x", "sample"):
        raise DataError(
            f"{src}: amplitude has dimensions {tuple(amp.dimensions)}, expected (y, x, sample)"
        )
    ny, nx, ns = (int(n) for n in amp.shape)
    if ny * nx == 0:
        raise DataError(f"{src}: the map has no pixel ({ny} × {nx})")
    channels: dict[str, str] = {}
    scales: dict[str, float] = {}
    shared: dict[str, FloatArray] = {}
    table = {
        "amplitude": _AMPLITUDE,
        "piezo": _LENGTH,
        "time": _TIME,
        "phase": _PHASE,
        "deflection": _DEFLECTION,
    }
    amplitude_unit = "m"
    for name, kinds in table.items():
        if name not in names:
            continue
        var = f.variables[name]
        dims = tuple(var.dimensions)
        allowed = [("y", "x", "sample")] + ([("sample",)] if name in ("piezo", "time") else [])
        if dims not in allowed:
            raise DataError(
                f"{src}: {name} has dimensions {dims}, expected "
                + " or ".join(str(a) for a in allowed)
            )
        if var.shape[-1] != ns:
            raise DataError(f"{src}: {name} has {var.shape[-1]} samples, amplitude {ns}")
        unit = _text(var.attrs.get("units", ""))
        if name == "phase" and unit.strip() in ("", "radian", "radians"):
            unit = "rad"
        if name == "phase" and unit.strip() in ("degree", "degrees"):
            unit = "deg"
        factor, si = _unit_scale(unit, kinds, name, src)
        if name == "phase" and si == "deg":
            factor, si = math.pi / 180.0, "rad"
        channels[name] = unit or si
        if name == "deflection":
            channels["deflection_si"] = si
        if name == "amplitude":
            amplitude_unit = si
        scales[name] = factor
        if dims == ("sample",):
            shared[name] = np.asarray(var[:], dtype=np.float64) * factor
    kinds_list: list[tuple[str, int, int]]
    if "segment" in names:
        seg = np.asarray(f.variables["segment"][:]).astype(int).reshape(-1)
        if seg.size != ns:
            raise DataError(f"{src}: segment has {seg.size} samples, amplitude {ns}")
        bad = set(np.unique(seg).tolist()) - set(SEGMENT_CODES)
        if bad:
            known = ", ".join(f"{k} {v}" for k, v in SEGMENT_CODES.items())
            raise DataError(f"{src}: segment codes {sorted(bad)} unknown ({known})")
        edges = [0, *(np.flatnonzero(np.diff(seg)) + 1).tolist(), ns]
        kinds_list = [(SEGMENT_CODES[int(seg[a])], a, b) for a, b in itertools.pairwise(edges)]
        dwells = sorted({k for k, _a, _b in kinds_list if k in DWELL_KINDS})
        if dwells and "time" not in names:
            raise DataError(
                f"{src}: {' and '.join(dwells)} segments without a time variable "
                "(the x axis of a dwell is time)"
            )
    else:
        kinds_list = [("unknown", 0, ns)]
    md: dict[str, Any] = {"source": src, "format": "forcevolume"}
    for key in _META_ATTRS:
        if key in f.attrs:
            md[key] = _number(f.attrs[key])
    fa_attr = _number(f.attrs["free_amplitude"]) if "free_amplitude" in f.attrs else None
    md["free_amplitude"] = fa_attr
    free_px = None
    if "free_amplitude" in names:
        var = f.variables["free_amplitude"]
        if tuple(var.dimensions) != ("y", "x"):
            raise DataError(
                f"{src}: free_amplitude has dimensions {tuple(var.dimensions)}, expected (y, x)"
            )
        u = _text(var.attrs.get("units", "")) or amplitude_unit
        fac, _ = _unit_scale(u, _AMPLITUDE, "free_amplitude", src)
        free_px = np.asarray(var[:], dtype=np.float64) * fac
    md["header"] = attrs
    coords: dict[str, FloatArray | None] = {"x": None, "y": None}
    for c in ("x", "y"):
        if c in names:
            u = _text(f.variables[c].attrs.get("units", "")) or "m"
            try:
                coords[c] = np.asarray(f.variables[c][:], dtype=np.float64) * scale_to_si(u, "m")
            except Exception:
                coords[c] = np.asarray(f.variables[c][:], dtype=np.float64)
    fv = ForceVolume(
        path=src,
        shape=(ny, nx),
        n_samples=ns,
        channels=channels,
        dims={"y": ny, "x": nx, "sample": ns},
        amplitude_unit=amplitude_unit,
        metadata=CurveMetadata(**md),
        attrs=attrs,
        x=coords["x"],
        y=coords["y"],
        _file=f,
        _scales=scales,
        _kinds=kinds_list,
        _shared=shared,
        _free_amplitude=free_px,
        _invert=bool(invert),
        _sensitivity=sensitivity,
    )
    return fv


# ---------------------------------------------------------------- workers' per-process cache

_CACHE: dict[tuple[str, float | None, bool], tuple[int, int, ForceVolume]] = {}


def pixel_curve(
    path: str, iy: int, ix: int, sensitivity: float | None = None, invert: bool | None = None
) -> Curve:
    """The curve of one pixel, from a per-process cache of open files (for batch workers).

    The file is reopened when it changed (mtime) or in a new (forked) process.
    """
    key = (path, sensitivity, bool(invert))
    mtime = os.stat(path).st_mtime_ns
    hit = _CACHE.get(key)
    if hit is None or hit[0] != os.getpid() or hit[1] != mtime:
        if hit is not None and hit[0] == os.getpid():
            hit[2].close()
        _CACHE[key] = (
            os.getpid(),
            mtime,
            load_force_volume(path, sensitivity=sensitivity, invert=invert),
        )
    return _CACHE[key][2].curve(iy, ix)


def close_cached() -> None:
    """Close the files :func:`pixel_curve` opened in this process."""
    for key, (pid, _m, fv) in list(_CACHE.items()):
        if pid == os.getpid():
            fv.close()
        del _CACHE[key]


atexit.register(close_cached)


# ---------------------------------------------------------------- writer


def write_force_volume(
    path: str | Path,
    amplitude: Any,
    piezo: Any,
    *,
    time: Any = None,
    phase: Any = None,
    deflection: Any = None,
    deflection_unit: str = "m",
    segment: Any = None,
    free_amplitude: Any = None,
    piezo_velocity: float | None = None,
    spring_constant: float | None = None,
    resonance_frequency: float | None = None,
    quality_factor: float | None = None,
    sensitivity: float | None = None,
    amplitude_unit: str = "m",
    x: Any = None,
    y: Any = None,
    title: str = "",
    attrs: Mapping[str, Any] | None = None,
) -> Path:
    """Write a force-volume container (module docstring), atomically (temp file + rename).

    Parameters
    ----------
    amplitude : array (ny, nx, n_samples)
        Amplitude [m] (or [V] with ``amplitude_unit="V"``); NaN allowed (a bad pixel).
    piezo : array (n_samples,) or (ny, nx, n_samples)
        Piezo displacement [m].
    time : array, optional
        Acquisition time [s], shape of ``piezo``.
    phase, deflection : array (ny, nx, n_samples), optional
        Phase [rad]; deflection in ``deflection_unit`` (m, N or V).
    segment : array of str or int (n_samples,), optional
        Segment of each sample: a kind (``approach``, ``retract``, ``unknown``, ``pause``,
        ``modulation``) or its code in :data:`SEGMENT_CODES` (0–4); a pause or modulation
        needs ``time``.
    free_amplitude : float or array (ny, nx), optional
        A_f [m] (or [V]) for all pixels or per pixel.
    piezo_velocity, spring_constant, resonance_frequency, quality_factor, sensitivity : float
        Metadata [m/s, N/m, Hz, 1, m/V].
    x, y : array, optional
        Pixel positions [m].
    """
    import xarray as xr

    _h5netcdf()
    a = np.asarray(amplitude, dtype=np.float64)
    if a.ndim != 3:
        raise ParameterError(f"amplitude: expected shape (ny, nx, n_samples), got {a.shape}")
    ny, nx, ns = a.shape
    if amplitude_unit not in ("m", "V"):
        raise ParameterError(f"amplitude_unit = {amplitude_unit!r}: 'm' or 'V'")

    def along(
        name: str, v: Any, unit: str, shared_ok: bool
    ) -> tuple[tuple[str, ...], Any, dict[str, Any]]:
        arr = np.asarray(v, dtype=np.float64)
        if shared_ok and arr.shape == (ns,):
            return ("sample",), arr, {"units": unit}
        if arr.shape != (ny, nx, ns):
            raise ParameterError(f"{name}: shape {arr.shape}, expected {(ny, nx, ns)}")
        return ("y", "x", "sample"), arr, {"units": unit}

    data: dict[str, Any] = {"amplitude": (("y", "x", "sample"), a, {"units": amplitude_unit})}
    data["piezo"] = along("piezo", piezo, "m", True)
    if time is not None:
        data["time"] = along("time", time, "s", True)
    if phase is not None:
        data["phase"] = along("phase", phase, "rad", False)
    if deflection is not None:
        data["deflection"] = along("deflection", deflection, deflection_unit, False)
    if segment is not None:
        codes = {v: k for k, v in SEGMENT_CODES.items()}
        s = np.asarray(segment)
        if s.dtype.kind in "US":
            try:
                s = np.array([codes[str(v)] for v in s])
            except KeyError as exc:
                raise ParameterError(f"segment {exc}: expected one of {', '.join(codes)}") from None
        if s.shape != (ns,):
            raise ParameterError(f"segment: shape {s.shape}, expected ({ns},)")
        bad = set(np.unique(s).tolist()) - set(SEGMENT_CODES)
        if bad:
            raise ParameterError(
                f"segment codes {sorted(bad)}: expected codes of {dict(SEGMENT_CODES)}"
            )
        if time is None and any(SEGMENT_CODES[int(c)] in DWELL_KINDS for c in np.unique(s)):
            raise ParameterError("segment: a pause or modulation needs time (its x axis)")
        data["segment"] = (
            ("sample",),
            s.astype(np.int8),
            {
                "flag_values": np.array(list(SEGMENT_CODES), np.int8),
                "flag_meanings": " ".join(SEGMENT_CODES.values()),
            },
        )
    gattrs: dict[str, Any] = {
        "tapgrowth_format": FORMAT_NAME,
        "tapgrowth_format_version": FORMAT_VERSION,
    }
    if free_amplitude is not None:
        fa = np.asarray(free_amplitude, dtype=np.float64)
        if fa.ndim == 0:
            gattrs["free_amplitude"] = float(fa)
        elif fa.shape == (ny, nx):
            data["free_amplitude"] = (("y", "x"), fa, {"units": amplitude_unit})
        else:
            raise ParameterError(f"free_amplitude: shape {fa.shape}, expected () or {(ny, nx)}")
    for k, v in (
        ("piezo_velocity", piezo_velocity),
        ("spring_constant", spring_constant),
        ("resonance_frequency", resonance_frequency),
        ("quality_factor", quality_factor),
        ("sensitivity", sensitivity),
    ):
        if v is not None:
            gattrs[k] = float(v)
    if title:
        gattrs["title"] = title
    for k, v in (attrs or {}).items():
        gattrs[str(k)] = v
    coords: dict[str, Any] = {}
    if x is not None:
        coords["x"] = ("x", np.asarray(x, dtype=np.float64), {"units": "m"})
    if y is not None:
        coords["y"] = ("y", np.asarray(y, dtype=np.float64), {"units": "m"})
    ds = xr.Dataset(data, coords=coords, attrs=gattrs)
    from tapgrowth.fileio import atomic_path

    p = Path(path)
    with atomic_path(p) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
    return p


# ---------------------------------------------------------------- the reader of the registry


def _sniff(path: Path) -> bool:
    """HDF5 magic bytes and a netCDF/HDF5 suffix (the attribute is checked on reading)."""
    if path.suffix.lower() not in _SUFFIXES:
        return False
    with open(path, "rb") as fh:
        return fh.read(8) == _HDF5_MAGIC


def _read(path: Path, *, sensitivity: float | None = None, invert: bool | None = None) -> CurveSet:
    # every pixel as a curve; batches read the map lazily instead (registry.open_map)
    with load_force_volume(path, sensitivity=sensitivity, invert=invert) as fv:
        return fv.to_curveset()


def _reader() -> Any:
    from tapgrowth.io.registry import FunctionReader

    return FunctionReader(
        name="forcevolume",
        title="force-volume map, tapgrowth netCDF-4/HDF5 container",
        suffixes=tuple(sorted(_SUFFIXES)),
        reads="amplitude, phase, deflection, time per pixel on a shared or per-pixel piezo "
        "axis; segments along the sample axis",
        extra="netcdf",
        sniff_func=_sniff,
        read_func=_read,
    )


#: the registry's reader of this format (:mod:`tapgrowth.io.registry`)
READER = _reader()
