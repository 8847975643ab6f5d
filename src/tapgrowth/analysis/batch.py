"""Batch growth rates and fits over many files and force-volume maps, one row per curve.

The work is a list of *items*, one per curve: a :class:`~tapgrowth.io.curves.Curve`
already read (from a small file), a :class:`PixelRef` (a pixel of a force-volume map, read
by the worker from the file: the driver never holds the map's curves), or a
:class:`LoadFailure` (a file that could not be read: it becomes a failure row, the batch
goes on).  :func:`run_batch` evaluates :func:`batch_row` on every item through an executor
of :mod:`tapgrowth.batch.execute` (serial, process pool, Dask), in chunks of items per task,
optionally resumable through a :class:`~tapgrowth.batch.store.PointStore`.

Rows (plain dicts, the same keys for every row of a batch; SI units):

==================  =============================================================
``file``            the source file
``curve``           the curve's label in its file (a map pixel: ``"iy,ix"``)
``y``, ``x``        pixel indices (0-based) for a map, None otherwise
``status``          ``ok`` or ``failed`` (rates also ``no growth event``)
``reason``          why not ok (empty when ok)
fits                ``model``, ``free_amplitude`` [m], ``piezo_velocity`` [m/s], ``t0`` [s],
                    ``n_points``, ``reduced_chi2``, ``success`` (bool: the minimiser
                    converged; None where failed), ``fit_warning`` (the least-squares
                    warnings, :attr:`~tapgrowth.analysis.fitting.FitResult.warnings`,
                    joined; empty when none), and for each parameter NAME of the
                    model (:data:`~tapgrowth.analysis.fit_models.FIT_MODELS`) ``NAME`` and
                    ``NAME_stderr`` [SI]; None / NaN where failed
fits, mcmc          also ``converged`` (bool), ``acceptance_fraction``,
                    ``n_effective_min``, ``rhat_max``, ``mcmc_message``, ``mcmc_steps``
                    (steps run), ``mcmc_stopped`` (why: ``steps``, ``converged`` or
                    ``max_steps``), ``mcmc_warnings`` (the posterior's warnings joined by
                    " | ", empty if none) and for each
                    parameter ``NAME_median``, ``NAME_q16``, ``NAME_q84``, ``NAME_q025``,
                    ``NAME_q975`` [SI] (the keys of ``"posterior"`` in ``fit --json``;
                    NaN for a fixed parameter)
fits, profile       also ``NAME_verdict``, ``NAME_profile_lower``, ``NAME_profile_upper``
                    (:func:`~tapgrowth.analysis.identifiability.identifiability`)
rates               the fields of :class:`~tapgrowth.analysis.rates.GrowthRate`
==================  =============================================================

:func:`nest_fit_row` turns a fit row into the JSON form of ``tapgrowth fit --json`` for
batches (``parameters: {NAME: {"value", "stderr"}}``, and ``posterior``, ``diagnostics``,
``identifiability`` when sampled / profiled).
"""

from __future__ import annotations

import collections
import dataclasses
import functools
import hashlib
import json
import math
import os
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tapgrowth.analysis.failures import BAD_INPUT, BUG_PREFIX, failure_reason
from tapgrowth.errors import DataError, ParameterError
from tapgrowth.io.curves import Curve

__all__ = [
    "METHODS",
    "POSTERIOR_KEYS",
    "PROFILE_KEYS",
    "BatchPlan",
    "LoadFailure",
    "MapInfo",
    "PixelRef",
    "batch_row",
    "columns",
    "failure_summary",
    "map_dataset",
    "nest_fit_row",
    "plan_batch",
    "reason_key",
    "require_some_ok",
    "row_columns",
    "rows_table",
    "run_batch",
    "short_reason",
    "single_curve",
    "uncertainty_row",
]

KINDS = ("rates", "fit")
METHODS = ("leastsq", "mcmc")
_BASE = ("file", "curve", "y", "x", "status", "reason")
_FIT_INFO = (
    "model",
    "free_amplitude",
    "piezo_velocity",
    "t0",
    "n_points",
    "reduced_chi2",
    "success",
    "fit_warning",
)
#: the per-parameter posterior columns NAME_KEY: the keys of ``"posterior"`` in ``fit --json``
POSTERIOR_KEYS = ("median", "q16", "q84", "q025", "q975")
_MCMC_INFO = (
    "converged",
    "acceptance_fraction",
    "n_effective_min",
    "rhat_max",
    "mcmc_message",
    "mcmc_steps",
    "mcmc_stopped",
    "mcmc_warnings",
)
#: the per-parameter profile columns NAME_KEY
PROFILE_KEYS = ("verdict", "profile_lower", "profile_upper")
#: columns that hold text or a flag (None where failed), not numbers
_NOT_NUMBERS = (
    "converged",
    "success",
    "mcmc_message",
    "mcmc_stopped",
    "mcmc_warnings",
    "fit_warning",
)


@dataclass(frozen=True)
class PixelRef:
    """Pixel (iy, ix) of the force-volume file ``path``, read where it is analysed.

    ``path`` is absolute (workers may run elsewhere); ``source`` is the file as the user
    named it (what rows show).  ``sensitivity`` [m/V] and ``invert`` as for
    :func:`tapgrowth.io.load`; ``deflection_sensitivity`` [m/V] and ``spring_constant``
    [N/m] as for :meth:`~tapgrowth.io.curves.Curve.with_calibration`.
    """

    path: str
    iy: int
    ix: int
    sensitivity: float | None = None
    invert: bool | None = None
    source: str = ""
    deflection_sensitivity: float | None = None
    spring_constant: float | None = None

    @property
    def label(self) -> str:
        from tapgrowth.io.forcevolume import pixel_label

        return pixel_label(self.iy, self.ix)

    def read(self) -> Curve:
        """The pixel's curve (from the per-process cache of open maps), named by ``source``,
        with the user's calibration."""
        from tapgrowth.io.registry import pixel_curve

        curve: Curve = pixel_curve(self.path, self.iy, self.ix, self.sensitivity, self.invert)
        if self.source:
            curve = curve.with_metadata(source=self.source)
        if self.deflection_sensitivity is not None or self.spring_constant is not None:
            curve = curve.with_calibration(
                deflection_sensitivity=self.deflection_sensitivity,
                spring_constant=self.spring_constant,
            )
        return curve


@dataclass(frozen=True)
class LoadFailure:
    """A file that could not be read (``reason``: the reader's one-line message)."""

    file: str
    reason: str


Item = Curve | PixelRef | LoadFailure


@dataclass(frozen=True)
class MapInfo:
    """What the outputs need to know about a force-volume file of the batch.

    Attributes
    ----------
    shape : tuple of int
        (ny, nx) pixels.
    x, y : ndarray or None
        Pixel positions [m], if the file has them.
    """

    shape: tuple[int, int]
    x: Any = None
    y: Any = None


@dataclass
class BatchPlan:
    """The items of a batch and what was learnt reading the files.

    Attributes
    ----------
    items : list
        One :class:`Curve`, :class:`PixelRef` or :class:`LoadFailure` per row.
    files : list of str
        The files, in order.
    maps : dict
        ``{file: MapInfo}`` for the force-volume files.
    """

    items: list[Item] = field(default_factory=list)
    files: list[str] = field(default_factory=list)
    maps: dict[str, MapInfo] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.items)


def _pick(cs: Any, which: str) -> Curve:
    for c in cs:
        if c.label == which:
            return c  # type: ignore[no-any-return]
    try:
        return cs[int(which)]  # type: ignore[no-any-return]
    except (ValueError, IndexError):
        labels = ", ".join(c.label for c in cs)
        raise DataError(f"{cs.source}: no curve {which!r} (curves: {labels})") from None


def _pixel(which: str, shape: tuple[int, int], src: str) -> tuple[int, int]:
    ny, nx = shape
    parts = [s.strip() for s in which.replace(";", ",").split(",")]
    try:
        if len(parts) == 2:
            iy, ix = int(parts[0]), int(parts[1])
        else:
            k = int(parts[0])
            iy, ix = divmod(k, nx) if 0 <= k < ny * nx else (-1, -1)
    except ValueError:
        iy = ix = -1
    if not (0 <= iy < ny and 0 <= ix < nx):
        raise DataError(
            f"{src}: no curve {which!r} in a {ny} × {nx} map (give 'iy,ix' or a flat index)"
        )
    return iy, ix


def plan_batch(
    files: Sequence[str | Path],
    *,
    sensitivity: float | None = None,
    invert: bool | None = None,
    curve: str | None = None,
    strict: bool = False,
    deflection_sensitivity: float | None = None,
    spring_constant: float | None = None,
) -> BatchPlan:
    """Read the files (a force-volume file: its header only) into the items of a batch.

    ``curve``: the label or index of one curve to take from each file (a map pixel:
    ``"iy,ix"``).  ``strict``: a file that cannot be read raises :class:`DataError` (the
    single-file behaviour) instead of becoming a :class:`LoadFailure` item.
    ``deflection_sensitivity`` [m/V] and ``spring_constant`` [N/m] replace the files'
    (:meth:`~tapgrowth.io.curves.Curve.with_calibration`; a map's pixels get them when read).
    """
    from tapgrowth.io import load, open_map

    plan = BatchPlan()
    for f in files:
        src = str(f)
        plan.files.append(src)
        try:
            p = Path(f)
            if not p.exists():
                raise DataError(f"{p}: no such file")
            fv = open_map(p, sensitivity=sensitivity, invert=invert)
            if fv is not None:  # a force-volume map: its pixels are read by the workers
                with fv:
                    shape, xs, ys = fv.shape, fv.x, fv.y
                plan.maps[src] = MapInfo(shape, xs, ys)
                path = os.path.abspath(p)
                if curve is not None:
                    iy, ix = _pixel(curve, shape, src)
                    pixels = [(iy, ix)]
                else:
                    pixels = [(iy, ix) for iy in range(shape[0]) for ix in range(shape[1])]
                plan.items.extend(
                    PixelRef(
                        path,
                        iy,
                        ix,
                        sensitivity,
                        invert,
                        src,
                        deflection_sensitivity,
                        spring_constant,
                    )
                    for iy, ix in pixels
                )
                continue
            cs = load(p, sensitivity=sensitivity, invert=invert)
            cs = cs.with_calibration(
                deflection_sensitivity=deflection_sensitivity, spring_constant=spring_constant
            )
            plan.items.extend([_pick(cs, curve)] if curve is not None else list(cs))
        except Exception as exc:
            if strict:
                raise
            msg = failure_reason(exc, src)
            if isinstance(exc, BAD_INPUT):
                msg = " ".join(msg.split())
                msg = msg if src in msg else f"{src}: {msg}"
            plan.items.append(LoadFailure(src, msg))
    return plan


def single_curve(plan: BatchPlan) -> Curve | None:
    """The one curve of a single-curve call (one file, one item; a map pixel is read from its
    file), else None: the caller then runs the batch."""
    if len(plan.files) != 1 or len(plan.items) != 1:
        return None
    item = plan.items[0]
    if isinstance(item, PixelRef):
        return item.read()
    if isinstance(item, LoadFailure):
        raise DataError(item.reason)
    return item


def require_some_ok(rows: Sequence[Mapping[str, Any]], what: str = "analysed") -> None:
    """Raise :class:`DataError` when every row of a batch failed (nothing to write)."""
    if rows and all(r["status"] == "failed" for r in rows):
        n = len(rows)
        raise DataError(
            f"no curve could be {what} ({n} curve{'s' if n != 1 else ''} failed; "
            f"first: {rows[0]['reason']})"
        )


# ---------------------------------------------------------------- rows


def columns(
    kind: str, model: str = "a11", *, method: str = "leastsq", profile: bool = False
) -> list[str]:
    """The keys of every row of a ``kind`` batch (``rates`` or ``fit`` with ``model``; a
    fit's ``method`` ``leastsq`` or ``mcmc`` and ``profile`` add their columns)."""
    if kind == "fit":
        from tapgrowth.analysis.fit_models import fit_model

        if method not in METHODS:
            raise ParameterError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
        names = fit_model(model).names
        pars = [k for n in names for k in (n, f"{n}_stderr")]
        cols = [*_BASE, *_FIT_INFO, *pars]
        if method == "mcmc":
            cols += [*_MCMC_INFO, *(f"{n}_{q}" for n in names for q in POSTERIOR_KEYS)]
        if profile:
            cols += [f"{n}_{k}" for n in names for k in PROFILE_KEYS]
        return cols
    if kind == "rates":
        from tapgrowth.analysis.rates import GrowthRate

        fields = [f.name for f in dataclasses.fields(GrowthRate) if f.name not in _BASE]
        return [*_BASE, *fields]
    raise ParameterError(f"kind = {kind!r}: must be one of {KINDS}")


def _where(item: Item) -> dict[str, Any]:
    if isinstance(item, PixelRef):
        return {"file": item.source or item.path, "curve": item.label, "y": item.iy, "x": item.ix}
    if isinstance(item, LoadFailure):
        return {"file": item.file, "curve": None, "y": None, "x": None}
    y = x = None
    if item.metadata.format in ("forcevolume", "nanoscope") and "," in item.label:
        a, b = item.label.split(",", 1)
        y, x = int(a), int(b)
    return {"file": item.metadata.source, "curve": item.label, "y": y, "x": x}


def _complete(
    row: Mapping[str, Any],
    kind: str,
    model: str,
    method: str = "leastsq",
    profile: bool = False,
) -> dict[str, Any]:
    cols = columns(kind, model, method=method, profile=profile)
    out: dict[str, Any] = {}
    for k in cols:
        if k in row:
            out[k] = row[k]
        elif k in _BASE or k.endswith(("_stderr", "_verdict")) or k == "model" or k in _NOT_NUMBERS:
            out[k] = None
        else:
            out[k] = math.nan
    if kind == "fit":
        out["model"] = model
    if out.get("reason") is None:
        out["reason"] = ""
    return out


def failure_row(
    item: Item,
    reason: str,
    kind: str,
    model: str = "a11",
    method: str = "leastsq",
    profile: bool = False,
) -> dict[str, Any]:
    """The row of an item that could not be analysed."""
    row = {**_where(item), "status": "failed", "reason": reason}
    return _complete(row, kind, model, method, profile)


def _fit_kind(options: Mapping[str, Any]) -> tuple[str, bool]:
    """(method, profile) of a fit batch's options."""
    method = str(options.get("method", "leastsq"))
    if method not in METHODS:
        raise ParameterError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    return method, bool(options.get("profile", False))


#: options of a fit batch that are not options of the fit itself
_RUN_OPTIONS = ("model", "method", "mcmc", "profile", "spectrum")


def check_spectrum_option(options: Mapping[str, Any]) -> None:
    """Raise :class:`ParameterError` when a fit batch's ``spectrum`` option (a creep-spectrum
    shape, :class:`tapgrowth.materials.CreepSpectrum`) is given with a model that takes none,
    or is not a solid spectrum."""
    shape = options.get("spectrum")
    if shape is None:
        return
    from tapgrowth.analysis.fit_models import spectrum_models, spectrum_shape, takes_spectrum

    model = str(options.get("model", "a11"))
    if not takes_spectrum(model):
        raise ParameterError(
            f"spectrum: model {model} takes no creep-spectrum shape (models that do: "
            f"{', '.join(spectrum_models())})"
        )
    with spectrum_shape(shape):  # checks the shape
        pass


def uncertainty_row(
    curve: Curve,
    model: str = "a11",
    *,
    method: str = "leastsq",
    mcmc: Mapping[str, Any] | None = None,
    profile: bool = False,
    **fit_options: Any,
) -> dict[str, Any]:
    """One batch row of a fit with its posterior (``method="mcmc"``: the least-squares row
    plus the posterior's quantiles and diagnostics) and/or its profile likelihoods
    (``profile``: a verdict and the 95 % profile interval per parameter).

    ``mcmc``: the keyword arguments of
    :func:`~tapgrowth.analysis.inference.sample_posterior` (``walkers``, ``steps``,
    ``burn``, ``seed``, ``priors``); each curve is sampled with the same seed, so that a row
    does not depend on which worker or chunk computed it.  Never raises (as
    :func:`~tapgrowth.analysis.fitting.fit_row`).
    """
    from tapgrowth.analysis.failures import failure_reason
    from tapgrowth.analysis.fitting import fit_curve, result_row

    base: dict[str, Any] = {"file": curve.metadata.source, "curve": curve.label, "model": model}
    try:
        res = fit_curve(curve, model, **fit_options)
        post = None
        if method == "mcmc":
            from tapgrowth.analysis.inference import sample_posterior

            post = sample_posterior(curve, model, fit=res, **dict(mcmc or {}), **fit_options)
        ident = None
        if profile:
            from tapgrowth.analysis.identifiability import identifiability

            ident = identifiability(curve, res, post, fix=fit_options.get("fix"))
    except Exception as exc:
        return {**base, "status": "failed", "reason": failure_reason(exc, base["file"])}
    row = result_row(base, res)
    if post is not None:
        dg = post.diagnostics()
        row["converged"] = bool(dg["converged"])
        row["acceptance_fraction"] = float(dg["acceptance_fraction"])
        row["n_effective_min"] = float(min(dg["n_effective"].values()))
        row["rhat_max"] = float(max(dg["rhat"].values()))
        row["mcmc_message"] = str(dg["message"])
        row["mcmc_steps"] = int(dg["steps"])
        row["mcmc_stopped"] = str(dg["stopped"])
        row["mcmc_warnings"] = " | ".join(post.warnings)
        for n, q in post.summary().items():
            for k in POSTERIOR_KEYS:
                row[f"{n}_{k}"] = float(q[k])
    if ident is not None:
        for n, d in ident.items():
            row[f"{n}_verdict"] = str(d["verdict"])
            row[f"{n}_profile_lower"] = float(d["profile_lower"])
            row[f"{n}_profile_upper"] = float(d["profile_upper"])
    return row


def batch_row(item: Item, kind: str, options: Mapping[str, Any]) -> dict[str, Any]:
    """The row of one item: read it (a map pixel), validate it, then rate or fit it.

    ``options``: keyword arguments of :func:`~tapgrowth.analysis.rates.rate_row` or of
    :func:`~tapgrowth.analysis.fitting.fit_row` (``model``, ``free_amplitude``, ...); a fit
    also ``method`` (``"mcmc"``: sampled, with ``mcmc`` the sampler's options),
    ``profile`` (:func:`uncertainty_row`) and ``spectrum`` (a creep-spectrum shape for a
    model that takes one, kv-spectrum: the fit runs inside
    :func:`~tapgrowth.analysis.fit_models.spectrum_shape`; a picklable value, so that it
    reaches process-pool and Dask workers).
    Never raises: bad input (a :class:`~tapgrowth.errors.TapgrowthError` or ``OSError``)
    goes into the row as its reason; any other exception too, marked as a bug with its type
    (:mod:`tapgrowth.analysis.failures`).
    """
    model = str(options.get("model", "a11"))
    method, profile = _fit_kind(options) if kind == "fit" else ("leastsq", False)
    where = _where(item)
    if isinstance(item, LoadFailure):
        return failure_row(item, item.reason, kind, model, method, profile)
    try:
        if isinstance(item, PixelRef):
            curve = item.read()
        else:
            curve = item
        curve.validate()
    except Exception as exc:
        reason = failure_reason(exc, str(where["file"]))
        return failure_row(item, reason, kind, model, method, profile)
    if kind == "rates":
        from tapgrowth.analysis.rates import rate_row

        row = rate_row(curve, **options)
        return _complete({**row, **where}, kind, model, method, profile)
    from tapgrowth.analysis.fit_models import spectrum_shape

    opts = {k: v for k, v in options.items() if k not in _RUN_OPTIONS}
    try:
        with spectrum_shape(options.get("spectrum")):
            if method == "leastsq" and not profile:
                from tapgrowth.analysis.fitting import fit_row

                row = fit_row(curve, model, **opts)
            else:
                row = uncertainty_row(
                    curve, model, method=method, mcmc=options.get("mcmc"), profile=profile, **opts
                )
    except Exception as exc:  # a bad shape: the row's reason (run_batch checks it first)
        reason = failure_reason(exc, str(where["file"]))
        return failure_row(item, reason, kind, model, method, profile)
    return _complete({**row, **where}, kind, model, method, profile)


def nest_fit_row(row: Mapping[str, Any], model: str) -> dict[str, Any]:
    """A fit row in the JSON form: ``parameters: {NAME: {"value", "stderr"}}``; a sampled
    row also ``posterior: {NAME: {"median", "q16", "q84", "q025", "q975", "unit"}}`` (the
    free parameters), ``diagnostics: {"converged", "acceptance_fraction",
    "n_effective_min", "rhat_max", "message", "steps", "stopped"}``, ``converged`` and
    ``warnings`` (a list), a profiled one ``identifiability: {NAME:
    {"verdict", "profile_lower", "profile_upper", "unit"}}``."""
    from tapgrowth.analysis.fit_models import fit_model

    fm = fit_model(model)
    names = list(fm.names)
    per_par = {
        f"{n}{suffix}"
        for n in names
        for suffix in ("", "_stderr", *(f"_{k}" for k in (*POSTERIOR_KEYS, *PROFILE_KEYS)))
    }
    out = {k: v for k, v in row.items() if k not in per_par and k not in _MCMC_INFO}
    ok = row.get("status") == "ok"
    out["parameters"] = {
        n: {
            "value": row.get(n) if ok else None,
            "stderr": row.get(f"{n}_stderr") if ok else None,
        }
        for n in names
    }
    units = fm.units
    if "converged" in row:
        sampled = [n for n in names if ok and _finite(row.get(f"{n}_median"))]
        out["posterior"] = {
            n: {**{k: row[f"{n}_{k}"] for k in POSTERIOR_KEYS}, "unit": units[n]} for n in sampled
        }
        out["diagnostics"] = {
            "converged": row.get("converged"),
            "acceptance_fraction": row.get("acceptance_fraction"),
            "n_effective_min": row.get("n_effective_min"),
            "rhat_max": row.get("rhat_max"),
            "message": row.get("mcmc_message"),
            "steps": row.get("mcmc_steps"),
            "stopped": row.get("mcmc_stopped"),
        }
        out["converged"] = row.get("converged")
        out["warnings"] = [w for w in str(row.get("mcmc_warnings") or "").split(" | ") if w]
    if any(f"{n}_verdict" in row for n in names):
        out["identifiability"] = {
            n: {
                "verdict": row[f"{n}_verdict"],
                "profile_lower": row.get(f"{n}_profile_lower"),
                "profile_upper": row.get(f"{n}_profile_upper"),
                "unit": units[n],
            }
            for n in names
            if ok and row.get(f"{n}_verdict") is not None
        }
    return out


def _finite(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


# ---------------------------------------------------------------- running


def _hash_file(path: str) -> str:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(functools.partial(fh.read, 1 << 20), b""):
                h.update(block)
    except OSError:
        return "unreadable"
    return h.hexdigest()


def batch_key(plan: BatchPlan, kind: str, options: Mapping[str, Any]) -> str:
    """Identifies a batch for a resumable store: the files' contents, the kind, the options
    and the items (a changed file or option gives another key; a creep-spectrum shape,
    option ``spectrum``, enters by its exact numbers)."""
    desc = {
        "kind": kind,
        "options": {k: repr(v) for k, v in sorted(options.items())},
        "files": [[os.path.abspath(f), _hash_file(f)] for f in plan.files],
        "items": hashlib.sha256(
            "\n".join(repr(_where(i)) for i in plan.items).encode()
        ).hexdigest(),
    }
    return hashlib.sha256(json.dumps(desc, sort_keys=True).encode()).hexdigest()


def _row_fn(item: Item, kind: str, options: Mapping[str, Any]) -> dict[str, Any]:
    return batch_row(item, kind, options)


def run_batch(
    plan: BatchPlan,
    kind: str,
    options: Mapping[str, Any],
    *,
    executor: Any = None,
    chunk_size: int | None = None,
    progress: Any = None,
    store: str | Path | None = None,
    overwrite: bool = False,
) -> list[dict[str, Any]]:
    """One row per item of ``plan`` (in order) through ``executor`` (default serial).

    ``store``: a directory where each finished chunk is kept (a
    :class:`~tapgrowth.batch.store.PointStore`); a batch started again with the same files
    and options computes only the missing curves; another batch is refused for an existing
    store unless ``overwrite``.  A sampled or profiled fit (``options["method"] ==
    "mcmc"`` or ``options["profile"]``; seconds a curve) defaults to one curve per task.
    """
    from tapgrowth.batch.execute import run_tasks
    from tapgrowth.batch.store import PointStore

    if kind not in KINDS:
        raise ParameterError(f"kind = {kind!r}: must be one of {KINDS}")
    model = str(options.get("model", "a11"))
    method, profile = _fit_kind(options) if kind == "fit" else ("leastsq", False)
    if kind == "fit":
        check_spectrum_option(options)
    if chunk_size is None and (method == "mcmc" or profile):
        chunk_size = 1  # seconds a curve: one per task balances the workers, stores each row
    point_store = None
    if store is not None:
        meta: dict[str, Any] = {"what": f"tapgrowth {kind} batch", "files": plan.files}
        if options.get("spectrum") is not None:
            from tapgrowth.analysis.fit_models import spectrum_record

            meta["spectrum"] = spectrum_record(options["spectrum"])
        point_store = PointStore(
            store,
            key=batch_key(plan, kind, options),
            n_items=len(plan.items),
            meta=meta,
            overwrite=overwrite,
        )
    func = functools.partial(_row_fn, kind=kind, options=dict(options))
    results = run_tasks(
        func,
        plan.items,
        executor=executor,
        chunk_size=chunk_size,
        store=point_store,
        progress=progress,
    )
    rows = []
    for r in results:
        if r.ok:
            rows.append(dict(r.value))
        else:  # batch_row never raises: a lost worker, or a bug outside its try
            reason = r.error or "failed"
            if not r.lost:
                reason = f"{BUG_PREFIX}: {reason} (please report it)"
            rows.append(failure_row(plan.items[r.index], reason, kind, model, method, profile))
    return rows


# ---------------------------------------------------------------- summaries and outputs

_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def short_reason(row: Mapping[str, Any]) -> str:
    """A row's reason without the ``file curve LABEL:`` it starts with."""
    text = str(row.get("reason") or row.get("status") or "")
    src = str(row.get("file") or "")
    if src and text.startswith(src):
        text = text[len(src) :].lstrip(": ")
    curve = row.get("curve")
    if curve is not None and text.startswith(f"curve {curve}"):
        text = text[len(f"curve {curve}") :].lstrip(": ")
    return text


def reason_key(row: Mapping[str, Any]) -> str:
    """A failure reason without its file, curve and numbers (to group failures)."""
    return _NUMBER.sub("#", short_reason(row)).strip() or "(no reason)"


def failure_summary(rows: Sequence[Mapping[str, Any]], limit: int = 8) -> list[str]:
    """Lines grouping the failed rows by reason, most frequent first (empty: no failure).

    "No growth event" is a result, not a failure: it is only counted in the first line.
    """
    bad = [r for r in rows if r.get("status") == "failed"]
    if not bad:
        return []
    groups: dict[str, list[Mapping[str, Any]]] = collections.defaultdict(list)
    for r in bad:
        groups[reason_key(r)].append(r)
    head = f"{len(bad)} of {len(rows)} curves failed"
    other = sum(1 for r in rows if r.get("status") not in ("ok", "failed"))
    if other:
        head += f" ({other} more without a growth event)"
    lines = [head + ":"]
    for reason, rs in sorted(groups.items(), key=lambda kv: -len(kv[1]))[:limit]:
        first = rs[0]
        where = f"{first.get('file')}" + (
            f" curve {first.get('curve')}" if first.get("curve") is not None else ""
        )
        lines.append(f"  {len(rs)} × {reason} (first: {where})")
    if len(groups) > limit:
        lines.append(f"  ... and {len(groups) - limit} other reasons")
    return lines


#: units of the row quantities in a map Dataset
_UNITS = {
    "free_amplitude": "m",
    "piezo_velocity": "m/s",
    "t0": "s",
    "n_points": "1",
    "reduced_chi2": "1",
    "slope": "1",
    "slope_stderr": "1",
    "rate": "m/s",
    "rate_stderr": "m/s",
    "height_rate": "m/s",
    "initial_rate": "m/s",
    "initial_rate_stderr": "m/s",
    "onset_travel": "m",
    "onset_time": "s",
    "window_start": "m",
    "window_end": "m",
    "n_window": "1",
    "amplitude_before": "m",
    "min_amplitude": "m",
    "drop": "m",
    "noise": "m",
}


def map_dataset(
    rows: Sequence[Mapping[str, Any]],
    info: MapInfo,
    kind: str,
    model: str = "a11",
    attrs: Mapping[str, Any] | None = None,
) -> Any:
    """The rows of one map as an xarray Dataset over (y, x): every numeric column (NaN where
    a pixel failed), ``status``/``reason`` as strings, ``failed`` as bool; units in attrs."""
    import xarray as xr

    ny, nx = info.shape
    units = dict(_UNITS)
    if kind == "fit":
        from tapgrowth.analysis.fit_models import fit_model

        for n, u in fit_model(model).units.items():
            su = u.replace("^", "**") or "1"
            for c in (n, f"{n}_stderr", f"{n}_profile_lower", f"{n}_profile_upper"):
                units[c] = su
            for q in POSTERIOR_KEYS:
                units[f"{n}_{q}"] = su
    cols = [
        c for c in row_columns(rows, kind, model) if c not in _BASE and c not in ("model", "note")
    ]
    if kind == "rates":
        cols = [c for c in cols if c != "amplitude_unit"]
    # text columns (a message, a verdict) and the convergence flag are not numbers
    texts = [
        c
        for c in cols
        if c in ("mcmc_message", "mcmc_stopped", "mcmc_warnings", "fit_warning")
        or c.endswith("_verdict")
    ]
    flags = [c for c in cols if c in ("converged", "success")]
    cols = [c for c in cols if c not in texts and c not in flags]
    data = {c: np.full((ny, nx), np.nan) for c in cols}
    text = {c: np.full((ny, nx), "", dtype=object) for c in texts}
    flag = {c: np.zeros((ny, nx), dtype=bool) for c in flags}
    status = np.full((ny, nx), "missing", dtype=object)
    reason = np.full((ny, nx), "", dtype=object)
    for r in rows:
        iy, ix = r.get("y"), r.get("x")
        if iy is None or ix is None:
            continue
        status[iy, ix] = str(r.get("status"))
        reason[iy, ix] = str(r.get("reason") or "")
        for c in cols:
            v = r.get(c)
            if isinstance(v, int | float) and not isinstance(v, bool):
                data[c][iy, ix] = float(v)
        for c in texts:
            text[c][iy, ix] = str(r.get(c) or "")
        for c in flags:
            flag[c][iy, ix] = r.get(c) is True
    dv: dict[str, Any] = {}
    for c in cols:
        a = {"units": units.get(c, "1")}
        if kind == "rates" and c.startswith(
            (
                "rate",
                "initial_rate",
                "height_rate",
                "amplitude",
                "min_amplitude",
                "drop",
                "noise",
                "slope",
            )
        ):
            a["note"] = "amplitude units: m once calibrated (V otherwise)"
        dv[c] = (("y", "x"), data[c], a)
    for c in texts:
        dv[c] = (("y", "x"), text[c])
    for c in flags:
        dv[c] = (("y", "x"), flag[c], {"note": "False where not sampled or failed"})
    dv["status"] = (("y", "x"), status)
    dv["reason"] = (("y", "x"), reason)
    dv["failed"] = (("y", "x"), status == "failed")
    coords: dict[str, Any] = {}
    if info.y is not None:
        coords["y"] = ("y", np.asarray(info.y), {"units": "m"})
    if info.x is not None:
        coords["x"] = ("x", np.asarray(info.x), {"units": "m"})
    from tapgrowth import __version__

    all_attrs = {"tapgrowth_version": __version__, "what": f"tapgrowth {kind}"}
    if kind == "fit":
        all_attrs["model"] = model
    all_attrs.update({k: v for k, v in (attrs or {}).items() if v is not None})
    return xr.Dataset(dv, coords=coords, attrs=all_attrs)


def row_columns(rows: Sequence[Mapping[str, Any]], kind: str, model: str = "a11") -> list[str]:
    """The :func:`columns` of a batch's rows: a fit's sampled (``converged``) and profiled
    (``NAME_verdict``) columns when the rows have them."""
    if kind != "fit" or not rows:
        return columns(kind, model)
    first = rows[0]
    method = "mcmc" if "converged" in first else "leastsq"
    profile = any(k.endswith("_verdict") for k in first)
    return columns(kind, model, method=method, profile=profile)


def rows_table(rows: Sequence[Mapping[str, Any]], kind: str, model: str = "a11") -> Any:
    """The rows as a pandas DataFrame with the columns of :func:`row_columns`."""
    import pandas as pd

    return pd.DataFrame(list(rows), columns=row_columns(rows, kind, model))


def item_count_label(plan: BatchPlan) -> str:
    """``"3 files, 1 map (32 × 32), 1029 curves"`` (for messages)."""
    maps = ", ".join(f"{i.shape[0]} × {i.shape[1]}" for i in plan.maps.values())
    s = f"{len(plan.files)} file{'s' if len(plan.files) != 1 else ''}"
    if maps:
        s += f" ({len(plan.maps)} map{'s' if len(plan.maps) != 1 else ''}: {maps})"
    return s + f", {len(plan.items)} curves"


RowFunction = Callable[[Item], dict[str, Any]]
