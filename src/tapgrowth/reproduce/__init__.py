"""``tapgrowth reproduce``: the paper's figures and numbers regenerated, in one report.

Registry.  :data:`FIGURE_MODULES` lists the figure modules in report order.  Each meets the
contract of :mod:`tapgrowth.reproduce.base` (``ID``, ``TITLE``, ``run(outdir) ->
FigureResult``).  ``fig_fits`` and ``fig_dynamics`` are written separately; they are included
when their module exists and skipped otherwise.

Entry point.  :func:`run_all` runs the figures (all, or the ids in ``only``), writes
``paper_checks.csv`` (the checks of :mod:`tapgrowth.reproduce.checks` plus those of each
figure) and ``index.html`` (:mod:`tapgrowth.reproduce.report`), every file written under a
temporary name and renamed.  A module that sets ``SEPARATE_CHECKS = True`` (a study beyond
the paper's printed numbers, as ``fig11_study``) writes its checks to a CSV of its own; they
are in the report's table but not in ``paper_checks.csv``.

Shared pieces for the figure modules live here too: the model variants every figure overlays
(:data:`VARIANTS`), the paper's parameter sets, the CSV writer with fixed float formatting.
"""

from __future__ import annotations

import csv
import importlib
import io
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.errors import ParameterError
from tapgrowth.fileio import atomic_write_text
from tapgrowth.params import GrowthParameters
from tapgrowth.reproduce.base import Check, FigureResult

__all__ = [
    "FIGURE_MODULES",
    "PAPER_SETS",
    "VARIANTS",
    "ProgressCallback",
    "ReproduceReport",
    "Variant",
    "figure_ids",
    "figure_modules",
    "format_value",
    "paper_parameters",
    "run_all",
    "run_variant",
    "thin_indices",
    "write_csv",
]

#: Figure modules in report order (module names under ``tapgrowth.reproduce``).
FIGURE_MODULES: tuple[str, ...] = (
    "fig6",
    "fig7",
    "fig_continuation",
    "fig8",
    "fig9",
    "adiabatic",
    "collapse",
    "fig_fits",
    "fig11_study",
    "fig_dynamics",
)
#: Modules written by others: skipped when absent.
OPTIONAL_MODULES = frozenset({"fig_fits", "fig_dynamics"})

#: ``progress(label, done, total)``: called before each figure and once at the end.
ProgressCallback = Callable[[str, int, int], None]

FLOAT_FORMAT = "%.10g"


# ---------------------------------------------------------------------------------------------
# shared pieces for the figure modules


@dataclass(frozen=True)
class Variant:
    """A model and its options, as overlaid in every figure."""

    key: str
    label: str
    model: str
    options: Mapping[str, str] = field(default_factory=dict)


#: The model readings every figure overlays (map readings of Eq. 13, continuous KV, linear).
VARIANTS: tuple[Variant, ...] = (
    Variant("map-literal", "map, Eq. 13 literal", "map", {"reading": "literal"}),
    Variant("map-elapsed", "map, Eq. 13 elapsed", "map", {"reading": "elapsed"}),
    Variant("map-kelvin-voigt", "map, Kelvin-Voigt per cycle", "map", {"reading": "kelvin-voigt"}),
    Variant("kv", "continuous KV", "kv", {}),
    Variant("kv-exact", "continuous KV, exact force (Eq. 5)", "kv", {"static_force": "exact"}),
    Variant("linear", "linearized (Eq. A9)", "linear", {}),
)
VARIANT_BY_KEY: dict[str, Variant] = {v.key: v for v in VARIANTS}

#: The paper's parameter sets [SI].  Fig. 9 does not state v_p: 400 nm/s (20 nm at 10 Hz).
PAPER_SETS: dict[str, dict[str, float]] = {
    "fig7": {
        "j0_fext": 15e-9,
        "relaxation_time": 143e-6,
        "cutoff_distance": 3e-9,
        "piezo_velocity": 400e-9,
    },
    "fig8": {
        "j0_fext": 14e-9,
        "relaxation_time": 143e-6,
        "cutoff_distance": 3e-9,
        "free_amplitude": 15e-9,
    },
    "fig9-Mw23000": {
        "j0_fext": 20e-9,
        "relaxation_time": 143e-6,
        "cutoff_distance": 4e-9,
        "piezo_velocity": 400e-9,
    },
    "fig9-Mw95000": {
        "j0_fext": 8e-9,
        "relaxation_time": 67e-6,
        "cutoff_distance": 3e-9,
        "piezo_velocity": 400e-9,
    },
}

_PRETTY = {
    "j0_fext": ("J0·F_ext", 1e9, "nm"),
    "relaxation_time": ("τN", 1e6, "µs"),
    "cutoff_distance": ("d_c", 1e9, "nm"),
    "piezo_velocity": ("v_p", 1e9, "nm/s"),
    "free_amplitude": ("A_f", 1e9, "nm"),
    "duration": ("duration", 1e3, "ms"),
}


def paper_parameters(values: Mapping[str, float]) -> dict[str, str]:
    """``{symbol: "value unit"}`` in the paper's units for a parameter dict (SI in)."""
    out: dict[str, str] = {}
    for k, v in values.items():
        sym, scale, unit = _PRETTY.get(k, (k, 1.0, ""))
        out[sym] = f"{v * scale:g} {unit}".strip()
    return out


def parameter_line(values: Mapping[str, float]) -> str:
    """``"J0·F_ext = 15 nm, τN = 143 µs, ..."`` for captions."""
    return ", ".join(f"{k} = {v}" for k, v in paper_parameters(values).items())


def run_variant(variant: Variant, **changes: float | None) -> Any:
    """Run ``variant`` on the default parameters with ``changes`` (flat SI field names)."""
    from tapgrowth.growth import simulate

    params = GrowthParameters().replace(**changes)
    return simulate(params, model=variant.model, **dict(variant.options))


def format_value(value: Any) -> str:
    """One CSV cell: floats as ``%.10g`` (``nan``/``inf`` spelled out), bools true/false."""
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return FLOAT_FORMAT % v
    return str(value)


def csv_text(columns: Mapping[str, Sequence[Any] | NDArray[Any]]) -> str:
    """CSV text of equal-length columns, header first, ``\\n`` line ends, fixed formatting."""
    names = list(columns)
    cols = [list(columns[n]) for n in names]
    lengths = {len(c) for c in cols}
    if len(lengths) > 1:
        raise ValueError(f"csv columns of unequal lengths: {sorted(lengths)}")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    for row in zip(*cols, strict=True):
        w.writerow([format_value(v) for v in row])
    return buf.getvalue()


def write_csv(path: Path, columns: Mapping[str, Sequence[Any] | NDArray[Any]]) -> Path:
    """Write :func:`csv_text` of ``columns`` atomically to ``path``; return the path."""
    atomic_write_text(path, csv_text(columns))
    return Path(path)


def thin_indices(n: int, max_points: int, keep: Iterable[int] = ()) -> NDArray[np.intp]:
    """At most ~``max_points`` evenly spaced indices of ``range(n)``, always with 0, n − 1 and
    the indices in ``keep`` (e.g. the minimum), sorted and unique.  Deterministic."""
    if n <= 0:
        return np.zeros(0, dtype=np.intp)
    step = max(1, math.ceil(n / max_points))
    idx = set(range(0, n, step))
    idx.update({n - 1, *[int(k) for k in keep if 0 <= int(k) < n]})
    return np.array(sorted(idx), dtype=np.intp)


class Columns:
    """Accumulates long-format CSV columns curve by curve."""

    def __init__(self) -> None:
        self.data: dict[str, list[Any]] = {}

    def add(self, **cols: Any) -> None:
        """Append one block: scalars are repeated to the length of the array columns."""
        n = max(
            (len(v) for v in cols.values() if isinstance(v, list | tuple | np.ndarray)), default=1
        )
        if not self.data:
            self.data = {k: [] for k in cols}
        if set(cols) != set(self.data):
            raise ValueError(f"columns {sorted(cols)} differ from {sorted(self.data)}")
        for k, v in cols.items():
            if isinstance(v, list | tuple | np.ndarray):
                self.data[k].extend(np.asarray(v).tolist())
            else:
                self.data[k].extend([v] * n)


# ---------------------------------------------------------------------------------------------
# registry


def figure_modules() -> dict[str, ModuleType]:
    """``{figure id: module}`` in report order; an absent optional module is skipped, and so
    is a module whose ``REQUIRES`` (module names) lists one."""
    out: dict[str, ModuleType] = {}
    absent: set[str] = set()
    for name in FIGURE_MODULES:
        full = f"{__name__}.{name}"
        try:
            mod = importlib.import_module(full)
        except ModuleNotFoundError as exc:
            if name in OPTIONAL_MODULES and exc.name == full:
                absent.add(name)
                continue
            raise
        if absent & set(getattr(mod, "REQUIRES", ())):
            continue  # it builds on an optional module that is absent
        out[str(mod.ID)] = mod
    return out


def figure_ids() -> list[str]:
    """The figure ids :func:`run_all` accepts in ``only``, in report order."""
    return list(figure_modules())


@dataclass(frozen=True)
class ReproduceReport:
    """What :func:`run_all` wrote."""

    outdir: Path
    figures: tuple[FigureResult, ...]
    checks: tuple[Check, ...]
    checks_csv: Path
    index: Path


def _select(mods: dict[str, ModuleType], only: Iterable[str] | None) -> list[str]:
    if only is None:
        return list(mods)
    wanted = [s.strip() for s in only if s.strip()]
    if not wanted:
        raise ParameterError(f"no figure id given; valid ids: {', '.join(mods)}")
    unknown = [s for s in wanted if s not in mods]
    if unknown:
        raise ParameterError(
            f"unknown figure id {', '.join(map(repr, unknown))}; valid ids: {', '.join(mods)}"
        )
    return [i for i in mods if i in wanted]


def run_all(
    outdir: Path | str,
    only: Iterable[str] | None = None,
    progress: ProgressCallback | None = None,
    *,
    command: str | None = None,
) -> ReproduceReport:
    """Run the figures (all, or the ids in ``only``) into ``outdir``, then write
    ``paper_checks.csv`` and ``index.html``.

    Raises ValueError naming the valid ids when ``only`` holds an unknown one (before anything
    is written).  ``command`` is the command line recorded in the report.
    """
    from tapgrowth.reproduce import checks as checks_mod
    from tapgrowth.reproduce import report as report_mod

    mods = figure_modules()
    only = None if only is None else list(only)
    ids = _select(mods, only)
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    total = len(ids) + 1
    results: list[FigureResult] = []
    for i, fid in enumerate(ids):
        if progress is not None:
            progress(fid, i, total)
        results.append(mods[fid].run(out))
    if progress is not None:
        progress("paper_checks + index.html", len(ids), total)
    all_checks = [*checks_mod.general_checks()]
    paper_checks = list(all_checks)
    for fid, r in zip(ids, results, strict=True):
        all_checks.extend(r.checks)
        # a study's own checks (SEPARATE_CHECKS) are in its own CSV, not in paper_checks.csv
        if not getattr(mods[fid], "SEPARATE_CHECKS", False):
            paper_checks.extend(r.checks)
    checks_csv = checks_mod.write_checks(out / "paper_checks.csv", paper_checks)
    index = report_mod.write_report(
        out / "index.html", results, all_checks, command=command or _default_command(out, only)
    )
    if progress is not None:
        progress("done", total, total)
    return ReproduceReport(out, tuple(results), tuple(all_checks), checks_csv, index)


def _default_command(out: Path, only: Iterable[str] | None) -> str:
    cmd = f"tapgrowth reproduce --out {out}"
    if only is not None:
        cmd += f" --only {','.join(only)}"
    return cmd
