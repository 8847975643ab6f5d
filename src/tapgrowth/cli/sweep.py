"""``tapgrowth sweep``: run a parameter grid from a TOML config; plot a map of the result."""

from __future__ import annotations

import collections
import contextlib
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, TypeVar

import click

from tapgrowth.batch.store import PointResult
from tapgrowth.cli.common import SETTINGS, checked_option, clean_errors, dump_json, fail
from tapgrowth.errors import ParameterError, TapgrowthError

__all__ = ["ProgressBar", "executor_options", "sweep"]

_RESULT_SUFFIXES = (".nc", ".nc4", ".h5", ".zarr")
F = TypeVar("F", bound=Callable[..., Any])


def executor_options(func: F) -> F:
    """The executor options of ``sweep``, for any batch command (``fit``, ``rates``):
    ``--workers N``, ``--scheduler ADDRESS``, ``--dask``; pass the three values to
    :func:`tapgrowth.sweep.make_executor`."""
    func = click.option(
        "--dask",
        "use_dask",
        is_flag=True,
        help="Run on a Dask LocalCluster of --workers processes (default: all cores).",
    )(func)
    func = click.option(
        "--scheduler",
        metavar="ADDRESS",
        help="Run on a Dask cluster: scheduler address (tcp://host:8786) or scheduler file.",
    )(func)
    func = checked_option(
        "--workers",
        SETTINGS["workers"],
        "Local workers: N >= 2 a process pool of N, 0 one per core, 1 serial "
        "(default).  With --dask: the LocalCluster's worker count.",
    )(func)
    return func


class ProgressBar:
    """A :class:`tapgrowth.sweep.ProgressHook` drawing tqdm on stderr: count done, rate, time
    left, failures so far."""

    def __init__(self, enabled: bool = True, desc: str = "sweep", unit: str = "pt") -> None:
        self.enabled = enabled
        self.desc = desc
        self.unit = unit
        self.bar: Any = None
        self.failed = 0

    def start(self, total: int, todo: int) -> None:
        from tqdm import tqdm

        self.bar = tqdm(
            total=total,
            initial=total - todo,
            unit=self.unit,
            desc=self.desc,
            file=sys.stderr,
            disable=not self.enabled or todo == 0,
            dynamic_ncols=True,
            smoothing=0.1,
        )

    def advance(self, results: Sequence[PointResult]) -> None:
        bad = sum(1 for r in results if not r.ok)
        if self.bar is not None:
            if bad:
                self.failed += bad
                self.bar.set_postfix(failed=self.failed, refresh=False)
            self.bar.update(len(results))

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _failure_summary(failures: Sequence[PointResult], point: Any, limit: int = 5) -> list[str]:
    groups: dict[str, list[int]] = collections.defaultdict(list)
    for r in failures:
        groups[r.error or ""].append(r.index)
    lines = [f"{len(failures)} point{'s' if len(failures) != 1 else ''} failed:"]
    for reason, idx in sorted(groups.items(), key=lambda kv: -len(kv[1]))[:limit]:
        where = f" (first at {_axes_text(point(idx[0]))})" if point is not None else ""
        lines.append(f"  {len(idx)} × {reason}{where}")
    if len(groups) > limit:
        lines.append(f"  ... and {len(groups) - limit} other reasons")
    return lines


def _axes_text(params: dict[str, float]) -> str:
    return ", ".join(f"{k}={v:.6g}" for k, v in params.items())


@contextlib.contextmanager
def _bad_input() -> Iterator[None]:
    """A ValueError of the executor or plot options (``--workers``, ``--x``...) is bad input."""
    try:
        yield
    except TapgrowthError:
        raise
    except ValueError as exc:
        raise ParameterError(str(exc)) from None


def _parse_at(values: Sequence[str], units: dict[str, str]) -> dict[str, float]:
    """``NAME=VALUE`` items → ``{name: SI value}``; ``units`` maps each axis to its unit."""
    from tapgrowth.units import parse_quantity

    out: dict[str, float] = {}
    for item in values:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name or not text.strip():
            raise ParameterError(f"--at {item!r}: expected NAME=VALUE (e.g. cutoff_distance=3nm)")
        if name not in units:
            raise ParameterError(f"--at {name}: not an axis of the sweep; axes are {list(units)}")
        unit = units[name]
        out[name] = parse_quantity(text.strip(), "" if unit == "1" else unit, name=f"--at {name}")
    return out


@click.command("sweep")
@click.argument("config", type=click.Path(path_type=Path, dir_okay=True))
@click.option(
    "--out",
    "-o",
    type=click.Path(path_type=Path),
    help="Result file: .nc (netCDF) or .zarr (Zarr).  Default: CONFIG's name with "
    ".nc in the current directory.  Finished points go to OUT.sweep/ meanwhile.",
)
@executor_options
@click.option(
    "--chunk-size",
    type=click.IntRange(min=1),
    default=None,
    help="Points per task (default: about 16 tasks per worker, at most 64 points).",
)
@click.option(
    "--overwrite",
    is_flag=True,
    help="Discard an existing result or point store made by another config.",
)
@click.option("--retry-failed", is_flag=True, help="Compute again the points that failed.")
@click.option(
    "--progress/--no-progress", default=True, show_default=True, help="Progress bar on stderr."
)
@click.option("--json", "as_json", is_flag=True, help="Print a JSON report on stdout.")
@click.option(
    "--plot",
    "plot_quantity",
    metavar="QUANTITY",
    help="Also draw a map of QUANTITY (e.g. min_amplitude, collapsed).  CONFIG may "
    "then be a finished result (.nc/.zarr) instead of a config.",
)
@click.option("--x", "x_axis", metavar="AXIS", help="Plot x axis (default: the first axis).")
@click.option("--y", "y_axis", metavar="AXIS", help="Plot y axis (default: the second axis).")
@click.option(
    "--at",
    "at_values",
    multiple=True,
    metavar="NAME=VALUE",
    help="Value of another axis for the plot (repeatable; nearest grid value).",
)
@click.option(
    "--plot-out",
    type=click.Path(path_type=Path),
    help="Plot file (default: OUT's name + _QUANTITY.png).",
)
@clean_errors
def sweep(
    config: Path,
    out: Path | None,
    workers: int | None,
    scheduler: str | None,
    use_dask: bool,
    chunk_size: int | None,
    overwrite: bool,
    retry_failed: bool,
    progress: bool,
    as_json: bool,
    plot_quantity: str | None,
    x_axis: str | None,
    y_axis: str | None,
    at_values: tuple[str, ...],
    plot_out: Path | None,
) -> None:
    """Run the parameter grid of CONFIG.toml with any growth model or the time-domain
    simulator; write an xarray Dataset (summary quantities on the grid).

    A sweep stopped midway resumes: run the same command again and only the missing points
    are computed.  Executors: serial (default), a local process pool (--workers N), Dask
    (--dask for a LocalCluster, --scheduler ADDRESS for a running cluster).
    """
    from tapgrowth.sweep.dataset import dataset_format, open_dataset

    report: dict[str, Any] = {}
    ds: Any = None
    if config.suffix.lower() in _RESULT_SUFFIXES:
        if plot_quantity is None:
            raise ParameterError(
                f"{config}: is a result; give --plot QUANTITY to draw it "
                "(or a .toml config to run a sweep)"
            )
        if out is not None or workers is not None or scheduler or use_dask:
            raise ParameterError(
                f"--out/--workers/--scheduler/--dask run a sweep; {config} is already a result"
            )
        ds = open_dataset(config)
        out_path = config
        at = _parse_at(at_values, {str(d): str(ds[d].attrs.get("units", "")) for d in ds.dims})
        report.update(
            {
                "output": str(config),
                "points": int(ds.attrs.get("n_points", 0)),
                "failed": int(ds.attrs.get("n_failed", 0)),
            }
        )
    else:
        from tapgrowth.batch.execute import make_executor
        from tapgrowth.sweep.config import load_config
        from tapgrowth.sweep.grid import Grid
        from tapgrowth.sweep.run import run_sweep, store_path_for

        cfg = load_config(config)
        out_path = out if out is not None else Path(config.stem + ".nc")
        dataset_format(out_path)
        if (
            plot_quantity is not None
            and plot_quantity not in cfg.adapter.quantities
            and plot_quantity != "failed"
        ):
            raise ParameterError(
                f"--plot {plot_quantity}: model {cfg.model!r} has no quantity "
                f"{plot_quantity!r}; it has {list(cfg.adapter.quantities)}"
            )
        for opt, name in (("--x", x_axis), ("--y", y_axis)):
            if name is not None and name not in [a.name for a in cfg.axes]:
                raise ParameterError(
                    f"{opt} {name}: not an axis of the sweep; axes are {[a.name for a in cfg.axes]}"
                )
        at = _parse_at(at_values, {a.name: a.unit for a in cfg.axes})
        grid = Grid(cfg.axes)
        bar = ProgressBar(progress)
        with _bad_input():
            executor = make_executor(workers, scheduler, use_dask)
        described = executor.describe()
        link = getattr(executor, "dashboard_link", None)
        if link and progress:
            click.echo(f"{described}; dashboard: {link}", err=True)
        try:
            try:
                outcome = run_sweep(
                    cfg,
                    out_path,
                    executor=executor,
                    chunk_size=chunk_size,
                    overwrite=overwrite,
                    retry_failed=retry_failed,
                    progress=bar,
                )
            finally:
                bar.close()
                executor.close()
        except KeyboardInterrupt:
            click.echo(
                f"interrupted: finished points are kept in {store_path_for(out_path)}; "
                "run the same command again to resume",
                err=True,
            )
            sys.exit(130)
        report.update(
            {
                "output": str(out_path),
                "points": outcome.total,
                "computed": outcome.computed,
                "reused": outcome.reused,
                "failed": len(outcome.failures),
                "lost": len(outcome.lost),
                "executor": described,
                "failures": [
                    {"index": r.index, "parameters": grid.point(r.index), "error": r.error}
                    for r in outcome.failures
                ],
            }
        )
        if outcome.failures:
            for line in _failure_summary(outcome.failures, grid.point):
                click.echo(line, err=True)
        if not outcome.complete:
            if as_json:
                click.echo(dump_json(report))
            fail(
                f"{len(outcome.lost)} points were lost ({outcome.lost[0].error}); the "
                f"others are in {outcome.store}: run the same command again to compute them"
            )
            return
        ds = outcome.dataset
    if plot_quantity is not None:
        from tapgrowth.plotting.sweep import save_sweep_map

        target = (
            plot_out
            if plot_out is not None
            else out_path.with_name(f"{out_path.stem}_{plot_quantity}.png")
        )
        with _bad_input():
            save_sweep_map(ds, plot_quantity, target, x=x_axis, y=y_axis, at=at)
        report["plot"] = str(target)
    if as_json:
        click.echo(dump_json(report))
    elif "computed" in report:
        click.echo(
            f"wrote {report['output']}: {report['points']} points "
            f"({report['computed']} computed, {report['reused']} from an earlier run, "
            f"{report['failed']} failed) with {report['executor']}"
        )
    if "plot" in report and not as_json:
        click.echo(f"wrote {report['plot']}")
