"""The result of a sweep as an :class:`xarray.Dataset`, and its netCDF / Zarr files.

Dimensions are the axes (in config order), each a coordinate with ``units``; every summary
quantity of the model is a variable on the grid with ``units`` and ``long_name``; ``failed``
(bool) and ``error`` (the reason, ``""`` where the point succeeded) record failures per point.
Attributes: ``title``, ``model``, ``options`` and ``fixed_parameters`` (JSON, SI values with
units), ``config_toml`` (the config as written), ``config_hash``, ``tapgrowth_version``,
``n_points`` and ``n_failed``; for a config whose options name files (a Prony or creep
spectrum), ``option_files`` (JSON: option -> SHA-256 of the file read).

The file format follows the suffix: ``.nc`` (netCDF-4 via h5netcdf), ``.zarr`` (a Zarr
directory).  Files are written under a temporary name and renamed, so a reader never sees half
a file.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tapgrowth.batch.store import PointResult
from tapgrowth.errors import ParameterError
from tapgrowth.sweep.config import SweepConfig

if TYPE_CHECKING:  # pragma: no cover
    import xarray as xr

__all__ = ["FORMATS", "build_dataset", "dataset_format", "open_dataset", "write_dataset"]

FORMATS = {".nc": "netcdf", ".nc4": "netcdf", ".h5": "netcdf", ".zarr": "zarr"}


def dataset_format(path: str | Path) -> str:
    """``"netcdf"`` or ``"zarr"`` from the suffix of ``path`` (ParameterError otherwise)."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise ParameterError(
            f"{path}: output must end in .nc (netCDF) or .zarr (Zarr), "
            f"not {suffix or 'no suffix'!r}"
        )
    return FORMATS[suffix]


def build_dataset(config: SweepConfig, results: Sequence[PointResult]) -> xr.Dataset:
    """Assemble the Dataset of a sweep from one result per grid point (in point order)."""
    import xarray as xr

    from tapgrowth import __version__

    adapter = config.adapter
    shape = config.shape
    dims = tuple(a.name for a in config.axes)
    if len(results) != config.size:
        raise ValueError(f"{len(results)} results for a grid of {config.size} points")
    failed = np.array([not r.ok for r in results], dtype=bool)
    errors = np.array([r.error or "" for r in results], dtype=object)
    data_vars: dict[str, tuple[tuple[str, ...], np.ndarray, dict[str, str]]] = {}
    for name, spec in adapter.quantities.items():
        arr: np.ndarray
        if spec.kind == "bool":
            arr = np.zeros(config.size, dtype=bool)
        elif spec.kind == "int":
            arr = np.full(config.size, spec.fill, dtype=np.int64)
        else:
            arr = np.full(config.size, np.nan, dtype=np.float64)
        for r in results:
            if r.ok:
                arr[r.index] = r.value[name]
        data_vars[name] = (
            dims,
            arr.reshape(shape),
            {"units": spec.unit or "1", "long_name": spec.doc},
        )
    data_vars["failed"] = (
        dims,
        failed.reshape(shape),
        {"long_name": "the point failed (see error)"},
    )
    data_vars["error"] = (
        dims,
        errors.reshape(shape),
        {"long_name": "why the point failed (empty: it did not)"},
    )
    coords = {
        a.name: (a.name, np.array(a.values, dtype=np.float64), {"units": a.unit or "1"})
        for a in config.axes
    }
    fixed = {k: {"value": v, "unit": adapter.parameters[k]} for k, v in config.fixed.items()}
    attrs = {
        "title": config.title or f"tapgrowth sweep of model {config.model}",
        "model": config.model,
        "model_title": adapter.title,
        "options": json.dumps(dict(config.options), sort_keys=True),
        "fixed_parameters": json.dumps(fixed, sort_keys=True),
        "config_toml": config.text,
        "config_hash": config.config_hash,
        "tapgrowth_version": __version__,
        "n_points": int(config.size),
        "n_failed": int(failed.sum()),
    }
    if config.files:
        attrs["option_files"] = json.dumps(dict(config.files), sort_keys=True)
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)


def write_dataset(ds: xr.Dataset, path: str | Path, *, overwrite: bool = True) -> Path:
    """Write ``ds`` to ``path`` as netCDF (``.nc``) or Zarr (``.zarr``), atomically."""
    p = Path(path)
    fmt = dataset_format(p)
    if p.exists() and not overwrite:
        raise ParameterError(f"{p}: exists (use --overwrite)")
    out = ds.copy()
    if "error" in out:  # variable-length strings: vlen str in netCDF-4, string dtype in Zarr
        out["error"] = out["error"].astype(object)
    from tapgrowth.fileio import atomic_path

    with atomic_path(p) as tmp:
        if fmt == "netcdf":
            try:
                import h5netcdf  # noqa: F401
            except ImportError:
                from tapgrowth.errors import MissingExtraError

                raise MissingExtraError("h5netcdf", "netcdf") from None
            out.to_netcdf(tmp, engine="h5netcdf")
        else:
            try:
                import zarr  # noqa: F401
            except ImportError:
                from tapgrowth.errors import MissingExtraError

                raise MissingExtraError("zarr", "zarr") from None
            out.to_zarr(tmp, mode="w", consolidated=False)
    return p


def open_dataset(path: str | Path) -> xr.Dataset:
    """Read a sweep Dataset written by :func:`write_dataset` (loaded into memory)."""
    import xarray as xr

    p = Path(path)
    fmt = dataset_format(p)
    if not p.exists():
        raise FileNotFoundError(f"{p}: no such file or directory")
    if fmt == "netcdf":
        ds = xr.open_dataset(p, engine="h5netcdf")
    else:
        ds = xr.open_zarr(p, consolidated=False)
    with ds:
        loaded = ds.load()
    if "error" in loaded:
        loaded["error"] = loaded["error"].astype(object)
    if "failed" in loaded:
        loaded["failed"] = loaded["failed"].astype(bool)
    return loaded
