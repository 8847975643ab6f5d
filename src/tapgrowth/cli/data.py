"""``tapgrowth inspect``, ``rates`` and ``fit``: experimental curves from instrument files."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import click
import numpy as np

from tapgrowth.analysis.fit_models import fit_model_names
from tapgrowth.cli._spectrum import spectrum_options
from tapgrowth.cli.common import SETTINGS, checked_option, clean_errors, dump_json
from tapgrowth.cli.sweep import executor_options
from tapgrowth.errors import DataError, ParameterError
from tapgrowth.params import Calibration, Cantilever, Experiment

__all__ = ["fit", "inspect", "rates"]

#: a batch of more curves than this prints a summary line instead of one line per curve
_MAX_LINES = 100
_SENS_HELP = "amplitude sensitivity (e.g. 12nm/V) to calibrate an amplitude recorded in V"


def _field(cls: type, name: str) -> Any:
    """The dataclass field ``name`` of parameter class ``cls`` (its unit and range)."""
    import dataclasses

    return next(f for f in dataclasses.fields(cls) if f.name == name)


def _calibration_options(f: Any) -> Any:
    """``--sensitivity``, ``--deflection-sensitivity`` and ``--spring-constant``: the user's
    calibration instead of the file's, checked against :class:`tapgrowth.params.Calibration`
    and :attr:`tapgrowth.params.Cantilever.spring_constant`."""
    f = checked_option(
        "--spring-constant",
        _field(Cantilever, "spring_constant"),
        "spring constant of the lever (e.g. 0.1N/m) instead of the file's; recorded with the "
        "result (rates and fits read the amplitude only)",
    )(f)
    f = checked_option(
        "--deflection-sensitivity",
        _field(Calibration, "deflection_sensitivity"),
        "deflection sensitivity, InvOLS (e.g. 50nm/V) instead of the file's: rescales the "
        "deflection channel; recorded with the result",
    )(f)
    return checked_option("--sensitivity", _field(Calibration, "sensitivity"), _SENS_HELP)(f)


def _piezo_velocity_option(f: Any) -> Any:
    return checked_option(
        "--piezo-velocity",
        SETTINGS["piezo_velocity"],
        "v_p (default: the file's metadata or its time channel)",
    )(f)


def _calibration_json(plan: Any) -> dict[str, Any]:
    """``{file: CurveMetadata.calibration_record()}`` of the batch's files (a map: its first
    pixel's), for the JSON of ``rates`` and ``fit``."""
    from tapgrowth.analysis.batch import LoadFailure

    out: dict[str, Any] = {}
    for item in plan.items:
        if isinstance(item, LoadFailure):
            continue
        key = getattr(item, "source", None) or getattr(item, "path", None)
        if key is None:
            key = item.metadata.source
        if key in out:
            continue
        try:
            curve = _item_curve(item)
        except Exception:  # the row records the failure
            continue
        out[key] = curve.metadata.calibration_record()
    return out


def _calibration_text(record: dict[str, Any]) -> str:
    """One line of what calibration a result used: value and source of each."""
    parts = []
    for key, what, unit in (
        ("spring_constant", "spring constant", "N/m"),
        ("deflection_sensitivity", "deflection sensitivity", "m/V"),
    ):
        v = record[f"{key}_{unit.replace('/', '_per_')}"]
        if v is not None:
            parts.append(f"{what} {_fmt(v, unit)} ({record['sources'].get(key, 'file')})")
    return "calibration: " + (", ".join(parts) or "none stated")


def _calibration_lines(record: dict[str, Any]) -> list[str]:
    """The calibration lines of a text output: the values and their sources when the user
    gave one (an option), and the header's warnings."""
    lines = []
    if any(v.startswith("--") for v in record["sources"].values()):
        lines.append(_calibration_text(record))
    return lines + [f"WARNING: {w}" for w in record["warnings"]]


def _echo_calibration(records: dict[str, Any]) -> None:
    """:func:`_calibration_lines` of each file of a batch."""
    for file, rec in records.items():
        for line in _calibration_lines(rec):
            click.echo(f"{file}: {line}")


def _load(path: str, sensitivity: float | None, invert: bool | None) -> Any:
    from tapgrowth.io import load

    p = Path(path)
    if not p.exists():
        raise DataError(f"{p}: no such file")
    return load(p, sensitivity=sensitivity, invert=invert)


def _fmt(v: Any, unit: str = "") -> str:
    from tapgrowth.units import format_si

    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, float | int) and unit:
        return format_si(float(v), unit)
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def _invert_option(f: Any) -> Any:
    return click.option(
        "--invert/--no-invert",
        default=None,
        help="change the amplitude's sign (default: the reader decides)",
    )(f)


def _inspect_force_volume(
    file: str,
    sensitivity: float | None,
    invert: bool | None,
    as_json: bool,
    deflection_sensitivity: float | None = None,
    spring_constant: float | None = None,
) -> None:
    """``inspect`` of a force-volume map: dims, channels and units, segments, metadata."""
    from tapgrowth.io.forcevolume import load_force_volume

    with load_force_volume(file, sensitivity=sensitivity, invert=invert) as fv:
        d = fv.describe()
        first = fv.curve(0, 0).with_calibration(
            deflection_sensitivity=deflection_sensitivity, spring_constant=spring_constant
        )
    if deflection_sensitivity is not None or spring_constant is not None:
        d["metadata"] = {**d["metadata"], **first.metadata.calibration_record()}
        d["metadata"]["spring_constant"] = first.metadata.spring_constant
        d["metadata"]["deflection_sensitivity"] = first.metadata.deflection_sensitivity
        if deflection_sensitivity is not None:
            d["channels"] = {**d["channels"], "deflection": "m"}
    d["amplitude_range_first_pixel"] = [
        float(np.nanmin(first.retract.amplitude)),
        float(np.nanmax(first.retract.amplitude)),
    ]
    if as_json:
        click.echo(dump_json(d))
        return
    ny, nx = d["shape"]
    click.echo(
        f"{d['file']}: force-volume map, {ny} × {nx} pixels = {d['n_curves']} curve(s), "
        f"{d['n_samples']} samples each"
    )
    click.echo("  dims: " + ", ".join(f"{k} = {v}" for k, v in d["dims"].items()))
    click.echo(
        "  channels: "
        + ", ".join(f"{k} [{u}]" for k, u in d["channels"].items())
        + f" (amplitude in {d['amplitude_unit']} after scaling to SI)"
    )
    click.echo(
        "  segments: "
        + ", ".join(f"{s['kind']} (samples {s['start']}–{s['stop'] - 1})" for s in d["segments"])
    )
    md = d["metadata"]
    for key, unit in (
        ("free_amplitude", "m" if d["amplitude_unit"] == "m" else "V"),
        ("piezo_velocity", "m/s"),
        ("spring_constant", "N/m"),
        ("resonance_frequency", "Hz"),
        ("quality_factor", ""),
        ("sensitivity", "m/V"),
        ("deflection_sensitivity", "m/V"),
    ):
        if md.get(key) is not None:
            src = (md.get("sources") or {}).get(key)
            click.echo(f"  {key}: {_fmt(md[key], unit)}" + (f" (from {src})" if src else ""))
    if d["free_amplitude_per_pixel"]:
        click.echo("  free_amplitude: per pixel (variable free_amplitude)")
    if "title" in d["attrs"]:
        click.echo(f"  title: {d['attrs']['title']}")


@click.command("inspect")
@click.argument("file", type=click.Path(dir_okay=True))
@_calibration_options
@_invert_option
@click.option("--json", "as_json", is_flag=True, help="print JSON")
@clean_errors
def inspect(
    file: str,
    sensitivity: float | None,
    invert: bool | None,
    as_json: bool,
    deflection_sensitivity: float | None = None,
    spring_constant: float | None = None,
) -> None:
    """Show the curves, segments, channels (units, calibration) and metadata of FILE."""
    from tapgrowth.cli.formats import describe_lines
    from tapgrowth.io import describe, detect_format

    if Path(file).exists() and detect_format(file) == "forcevolume":
        _inspect_force_volume(
            file, sensitivity, invert, as_json, deflection_sensitivity, spring_constant
        )
        return
    d = describe(
        file,
        sensitivity=sensitivity,
        invert=invert,
        deflection_sensitivity=deflection_sensitivity,
        spring_constant=spring_constant,
    )
    if as_json:
        click.echo(dump_json(d))
        return
    for line in describe_lines(d):
        click.echo(line)


def _batch_options(f: Any) -> Any:
    """Options shared by the batch commands (after ``executor_options``)."""
    f = click.option(
        "--progress/--no-progress",
        default=None,
        help="progress bar on stderr (default: for batches of more than 50 curves)",
    )(f)
    f = click.option("--overwrite", is_flag=True, help="discard a --store made by another batch")(f)
    f = click.option(
        "--store",
        "store",
        type=click.Path(file_okay=False),
        default=None,
        help="keep finished curves in this directory; the same command run again after an "
        "interruption computes only the missing ones",
    )(f)
    f = checked_option(
        "--chunk-size",
        SETTINGS["chunk_size"],
        "curves per task (default: about 16 tasks per worker, at most 64 curves)",
    )(f)
    return executor_options(f)


def _run_batch(
    plan: Any,
    kind: str,
    options: dict[str, Any],
    *,
    workers: int | None,
    scheduler: str | None,
    use_dask: bool,
    chunk_size: int | None,
    store: str | None,
    overwrite: bool,
    progress: bool | None,
) -> list[dict[str, Any]]:
    """Rows of the batch through the executor the options ask for; failures on stderr."""
    from tapgrowth.analysis.batch import failure_summary, run_batch
    from tapgrowth.batch.execute import make_executor
    from tapgrowth.cli.sweep import ProgressBar

    n = len(plan)
    bar = ProgressBar(n > 50 if progress is None else progress, desc=kind, unit="curve")
    executor = make_executor(workers, scheduler, use_dask)
    try:
        try:
            rows = run_batch(
                plan,
                kind,
                options,
                executor=executor,
                chunk_size=chunk_size,
                progress=bar,
                store=store,
                overwrite=overwrite,
            )
        finally:
            bar.close()
            executor.close()
    except KeyboardInterrupt:
        if store is not None:
            click.echo(
                f"interrupted: finished curves are kept in {store}; run the same command "
                "again to resume",
                err=True,
            )
        sys.exit(130)
    for line in failure_summary(rows):
        click.echo(line, err=True)
    return rows


@click.command(
    "rates", short_help="Growth rates of the abrupt decrease (Fig. 4), one row per curve."
)
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@_piezo_velocity_option
@click.option("--curve", "which", default=None, help="one curve of each file: label or index")
@_calibration_options
@_invert_option
@click.option("--json", "as_json", is_flag=True, help="print JSON (one row per curve)")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="write rates.csv here (maps: rates.nc and map_rate.png, map_initial_rate.png)",
)
@_batch_options
@clean_errors
def rates(
    files: tuple[str, ...],
    piezo_velocity: float | None,
    which: str | None,
    sensitivity: float | None,
    invert: bool | None,
    as_json: bool,
    out_dir: str | None,
    chunk_size: int | None,
    store: str | None,
    overwrite: bool,
    progress: bool | None,
    workers: int | None,
    scheduler: str | None,
    use_dask: bool,
    deflection_sensitivity: float | None = None,
    spring_constant: float | None = None,
) -> None:
    """Growth rates (Fig. 4): the initial slope of the abrupt decrease on each retract.

    FILE... are curve files or force-volume maps; one row per curve.  With several files a
    file that cannot be read is a failed row; with one it is an error (exit 2).
    """
    from tapgrowth.analysis.batch import plan_batch, require_some_ok, short_reason
    from tapgrowth.analysis.outputs import write_batch_outputs

    plan = plan_batch(
        files,
        sensitivity=sensitivity,
        invert=invert,
        curve=which,
        strict=len(files) == 1,
        deflection_sensitivity=deflection_sensitivity,
        spring_constant=spring_constant,
    )
    rows = _run_batch(
        plan,
        "rates",
        {"piezo_velocity": piezo_velocity},
        workers=workers,
        scheduler=scheduler,
        use_dask=use_dask,
        chunk_size=chunk_size,
        store=store,
        overwrite=overwrite,
        progress=progress,
    )
    require_some_ok(rows, "analysed")
    written: list[str] = []
    if out_dir is not None:
        written = write_batch_outputs(out_dir, plan, rows, "rates", "", ["rate", "initial_rate"])
    n_failed = sum(1 for r in rows if r["status"] == "failed")
    calibration = _calibration_json(plan)
    if as_json:
        click.echo(
            dump_json(
                {
                    "rows": rows,
                    "n_curves": len(rows),
                    "n_failed": n_failed,
                    "n_no_event": sum(1 for r in rows if r["status"] == "no growth event"),
                    "calibration": calibration,
                }
            )
        )
        return
    _echo_calibration(calibration)
    for r in rows if len(rows) <= _MAX_LINES else []:
        head = f"{r['file']}" + (f" curve {r['curve']}: " if r["curve"] is not None else ": ")
        if r["status"] != "ok":
            click.echo(head + f"{r['status']}: {short_reason(r)}")
            continue
        u = r["amplitude_unit"]
        w0, w1 = r["window_start"], r["window_end"]
        rate = (
            f"{_fmt(r['rate'], f'{u}/s')} ± {_fmt(r['rate_stderr'], f'{u}/s')}"
            if math.isfinite(r["rate"])
            else "rate unknown (no piezo velocity)"
        )
        click.echo(
            head + f"rate {rate} (slope {r['slope']:.4g} {u}/m), window "
            f"{_fmt(w0, 'm')} → {_fmt(w1, 'm')} of travel ({r['n_window']} pts)"
            + (f"; note: {r['note']}" if r.get("note") else "")
        )
    if len(rows) > _MAX_LINES:
        ok = [r["rate"] for r in rows if r["status"] == "ok" and math.isfinite(r["rate"])]
        med = f", median rate {_fmt(float(np.median(ok)), 'm/s')}" if ok else ""
        click.echo(f"{len(rows)} curves: {len(ok)} rates{med}, {n_failed} failed")
    if written:
        click.echo(f"wrote {', '.join(f'{out_dir}/{w}' for w in written)}")


class FixError(ParameterError, click.BadParameter):
    """A bad ``--fix`` item: a :class:`~tapgrowth.errors.ParameterError`, so that the command
    says it in one line (exit 2) instead of click's usage block, and still the
    :class:`click.BadParameter` that :func:`_parse_fix` raised before."""

    def __init__(self, message: str) -> None:
        click.BadParameter.__init__(self, message)

    def __str__(self) -> str:
        return self.message


def _parse_fix(items: tuple[str, ...], model: str) -> dict[str, float]:
    """``--fix NAME=VALUE`` items; ``model`` one model or ``M1,M2,...`` (any has NAME)."""
    from tapgrowth.analysis.fit_models import fit_model
    from tapgrowth.units import UnitError, parse_quantity

    out: dict[str, float] = {}
    units: dict[str, str] = {}
    for m in model.split(","):
        units.update(fit_model(m.strip()).units)
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not value.strip():
            raise FixError(f"--fix {item!r}: expected NAME=VALUE")
        if name not in units:
            raise FixError(f"--fix {name!r}: model {model} has parameters {', '.join(units)}")
        try:
            out[name] = parse_quantity(
                value.strip(), units[name].replace("^", "**"), name=f"--fix {name}"
            )
        except UnitError as exc:
            raise FixError(f"--fix: {exc}") from None
    return out


# the options of `fit` that only the posterior sampling reads
_MCMC_ONLY = {"walkers": "--walkers", "steps": "--steps", "burn": "--burn", "seed": "--seed",
              "max_steps": "--max-steps", "prior_items": "--prior"}  # fmt: skip


def _refuse_mcmc_options(ctx: click.Context, method: str) -> None:
    """Refuse the sampling options given on the command line with a method that does not
    sample (they would be ignored)."""
    given = [
        flag
        for name, flag in _MCMC_ONLY.items()
        if ctx.get_parameter_source(name) not in (None, click.core.ParameterSource.DEFAULT)
    ]
    if given:
        raise ParameterError(
            f"{', '.join(given)}: only with --method mcmc (--method {method} does not sample)"
        )


def _t0(value: str | float) -> float | str:
    from tapgrowth.units import UnitError, parse_quantity

    if isinstance(value, float):  # checked by the option (CheckedValue)
        return value
    if value.strip().lower() == "auto":
        return "auto"
    try:
        return parse_quantity(value, "s", name="--t0")
    except UnitError as exc:
        raise click.BadParameter(str(exc), param_hint="--t0") from None


def _fit_spectrum(
    model: str,
    compare_text: str | None,
    prony: Path | None,
    equilibrium_modulus: float,
    creep_spectrum: Path | None,
    glassy_compliance: float,
) -> tuple[Any, dict[str, Any] | None]:
    """The creep-spectrum shape of ``fit``'s --prony / --creep-spectrum (None when not
    given) and where it came from; ParameterError for a model that takes no shape."""
    from tapgrowth.analysis.fit_models import spectrum_models, takes_spectrum
    from tapgrowth.cli._spectrum import given_spectrum_flags, spectrum_source
    from tapgrowth.materials import load_spectrum

    flags = given_spectrum_flags(click.get_current_context())
    if not flags:
        return None, None
    models = [m.strip() for m in (compare_text or model).split(",") if m.strip()]
    if not any(takes_spectrum(m) for m in models):
        which = f"--compare {','.join(models)}" if compare_text is not None else f"model {model}"
        raise ParameterError(
            f"{flags[0]}: {which} takes no creep-spectrum shape (models that do: "
            f"{', '.join(spectrum_models())})"
        )
    if prony is None and creep_spectrum is None:
        raise ParameterError(f"{flags[0]}: only with --prony or --creep-spectrum")
    if prony is None and "--equilibrium-modulus" in flags:
        raise ParameterError("--equilibrium-modulus: only with --prony")
    if creep_spectrum is None and "--glassy-compliance" in flags:
        raise ParameterError("--glassy-compliance: only with --creep-spectrum")
    shape = load_spectrum(prony, equilibrium_modulus, creep_spectrum, glassy_compliance)
    from tapgrowth.analysis.fit_models import spectrum_shape

    with spectrum_shape(shape):  # a fluid or a glassy part alone: refused here, once
        pass
    return shape, spectrum_source(prony, equilibrium_modulus, creep_spectrum, glassy_compliance)


def _shape_json(model: str, source: dict[str, Any] | None) -> dict[str, Any] | None:
    """The ``"spectrum"`` entry of a fit's JSON: the shape ``model`` used (normalised) and
    its source (a file, or the registered default); None for a model without a shape."""
    from tapgrowth.analysis.fit_models import fit_model, spectrum_record

    fm = fit_model(model)
    if fm.spectrum is None:
        return None
    return {**spectrum_record(fm.spectrum), "source": source or "registered default"}


def _with_spectrum_shape(func: Any) -> Any:
    """Read ``fit``'s --prony / --creep-spectrum options into a creep-spectrum shape and run
    the command inside :func:`~tapgrowth.analysis.fit_models.spectrum_shape` of it (given as
    ``shape`` and ``shape_source``)."""
    import functools

    @functools.wraps(func)
    def wrapper(
        *,
        prony: Path | None,
        equilibrium_modulus: float,
        creep_spectrum: Path | None,
        glassy_compliance: float,
        **kwargs: Any,
    ) -> Any:
        from tapgrowth.analysis.fit_models import spectrum_shape

        shape, source = _fit_spectrum(
            kwargs["model"],
            kwargs.get("compare_text"),
            prony,
            equilibrium_modulus,
            creep_spectrum,
            glassy_compliance,
        )
        with spectrum_shape(shape):
            return func(**kwargs, shape=shape, shape_source=source)

    return wrapper


@click.command("fit", short_help="Fit Eq. A11, A9 or a nonlinear model to retract curves.")
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@click.option(
    "--model",
    type=click.Choice(list(fit_model_names())),
    default="a11",
    show_default=True,
    help="Eq. A11 as printed, the Eq. A9 variant, or a nonlinear model of the core",
)
@checked_option(
    "--free-amplitude",
    _field(Experiment, "free_amplitude"),
    "A_f (default: the file's metadata)",
)
@_piezo_velocity_option
@checked_option(
    "--t0",
    SETTINGS["t0"],
    "start of the growth on the retract: auto, or a time (e.g. 1.2ms)",
    name="t0_text",
    default="auto",
    show_default=True,
    words=("auto",),
)
@click.option(
    "--fix",
    "fix_items",
    multiple=True,
    metavar="NAME=VALUE",
    help="hold a parameter fixed (SI or with units), repeatable",
)
@click.option(
    "--curve",
    "which",
    default=None,
    help="one curve of each file: label or index (a map pixel: 'iy,ix'); default: all",
)
@_calibration_options
@_invert_option
@click.option("--json", "as_json", is_flag=True, help="print JSON")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="one curve: fit.csv (data + fitted curve), fit.json, fit.png; a batch: fits.csv, "
    "fit_parameters.png (Fig. 11) when A_f varies, fits.nc and map_NAME.png for a map",
)
@click.option(
    "--method",
    type=click.Choice(["leastsq", "mcmc"]),
    default="leastsq",
    show_default=True,
    help="least squares (values, stderr, correlations) or posterior sampling (emcee; "
    "medians, 68/95 % intervals, convergence diagnostics; docs/inference.md)",
)
@checked_option(
    "--walkers", SETTINGS["walkers"], "mcmc: ensemble size (even)", default=32, show_default=True
)
@checked_option(
    "--steps",
    SETTINGS["steps"],
    "mcmc: steps per walker of a fixed-length run (burn-in default 1000); default: sample "
    "until converged (kept chain ≥ 50 τ, τ settled to 1 %, R-hat < 1.01), checked every 100 "
    "steps, up to --max-steps",
)
@checked_option(
    "--burn",
    SETTINGS["burn"],
    "mcmc: steps discarded as burn-in; default 1000 with --steps, else 5 τ",
)
@checked_option(
    "--max-steps",
    SETTINGS["max_steps"],
    "mcmc: the longest run sampled until converged (not with --steps; at least one check of "
    "100 steps)  [default: 20000]",
)
@checked_option("--seed", SETTINGS["seed"], "mcmc: seed of the run", default=0, show_default=True)
@click.option(
    "--prior",
    "prior_items",
    multiple=True,
    metavar="NAME=LO:HI",
    help="mcmc: uniform prior of a parameter (SI or with units), repeatable; default uniform "
    "within the parameter's bounds",
)
@click.option(
    "--profile",
    "profile",
    is_flag=True,
    help="profile likelihood of each parameter and a verdict (determined, bounded on one "
    "side, not determined); a batch: columns NAME_verdict, NAME_profile_lower/upper",
)
@click.option(
    "--compare",
    "compare_text",
    default=None,
    metavar="M1,M2,...",
    help="compare models on each curve: chi2, AIC, BIC (and WAIC, PSIS-LOO with --method "
    "mcmc), the preferred model",
)
@spectrum_options
@_batch_options
@clean_errors
@_with_spectrum_shape
def fit(
    files: tuple[str, ...],
    model: str,
    free_amplitude: float | None,
    piezo_velocity: float | None,
    t0_text: str,
    fix_items: tuple[str, ...],
    which: str | None,
    sensitivity: float | None,
    invert: bool | None,
    as_json: bool,
    out_dir: str | None,
    chunk_size: int | None,
    store: str | None,
    overwrite: bool,
    progress: bool | None,
    workers: int | None,
    scheduler: str | None,
    use_dask: bool,
    method: str = "leastsq",
    walkers: int = 32,
    steps: int | None = None,
    burn: int | None = None,
    max_steps: int | None = None,
    seed: int = 0,
    prior_items: tuple[str, ...] = (),
    compare_text: str | None = None,
    profile: bool = False,
    shape: Any = None,
    shape_source: dict[str, Any] | None = None,
    deflection_sensitivity: float | None = None,
    spring_constant: float | None = None,
) -> None:
    """Fit Eq. A11 / A9 or a nonlinear growth model to the retract segment of each curve.

    FILE... are curve files or force-volume maps.  One curve (one file with one curve, or
    --curve): the fit in detail.  More: one row per curve, failures recorded with their
    reason; exit code 2 only when no curve could be fitted.

    --prony FILE (or --creep-spectrum FILE) gives kv-spectrum the creep-spectrum shape of
    that file instead of its registered one (read as tapgrowth simulate reads it); the fit
    keeps the shape and varies its amplitude J0·F_ext and time shift τN.  The JSON records
    the shape used.
    """
    from tapgrowth.analysis.batch import (
        nest_fit_row,
        plan_batch,
        require_some_ok,
        short_reason,
        single_curve,
    )
    from tapgrowth.analysis.fit_models import fit_model
    from tapgrowth.analysis.outputs import write_batch_outputs

    if compare_text is not None:
        compare_text = ",".join(m.strip() for m in compare_text.split(",") if m.strip())
        if not compare_text:
            raise ParameterError("--compare: give the models, e.g. a11,a9,kv")
        for m in compare_text.split(","):
            fit_model(m)
    fix = _parse_fix(fix_items, compare_text or model)
    t0 = _t0(t0_text)
    plan = plan_batch(
        files,
        sensitivity=sensitivity,
        invert=invert,
        curve=which,
        strict=len(files) == 1,
        deflection_sensitivity=deflection_sensitivity,
        spring_constant=spring_constant,
    )

    options: dict[str, Any] = {
        "model": model,
        "free_amplitude": free_amplitude,
        "piezo_velocity": piezo_velocity,
        "t0": t0,
        "fix": fix,
    }
    mcmc: dict[str, Any] | None = None
    if method == "mcmc":
        from tapgrowth.analysis.inference import DEFAULT_BURN, DEFAULT_MAX_STEPS, parse_priors

        if steps is not None and max_steps is not None:
            raise ParameterError(
                "--max-steps: only for the run sampled until converged, not with --steps"
            )
        mcmc = {
            "walkers": walkers,
            "steps": steps,
            "burn": DEFAULT_BURN if steps is not None and burn is None else burn,
            "seed": seed,
            "priors": parse_priors(prior_items, model),
        }
        if steps is None:  # a fixed-length run's options (and --store key) are as before
            max_steps = DEFAULT_MAX_STEPS if max_steps is None else max_steps
            mcmc["max_steps"] = max_steps
    else:
        _refuse_mcmc_options(click.get_current_context(), method)
    if compare_text is not None:
        if prior_items or profile:
            raise ParameterError("--compare: not with --prior or --profile (one model each)")
        _compare(plan, compare_text, options, method, mcmc, as_json, out_dir, shape_source)
        return
    spectrum_json = _shape_json(model, shape_source)
    curve = single_curve(plan)
    if curve is not None:
        if mcmc is not None:
            _posterior_one(curve, options, mcmc, as_json, out_dir, profile, spectrum_json)
        else:
            _fit_one(curve, options, as_json, out_dir, profile, spectrum_json)
        return
    if shape is not None:
        options["spectrum"] = shape  # to the workers, and into the --store key
    if mcmc is not None:
        from tapgrowth.analysis.inference import DEFAULT_BURN, check_adaptive, check_run

        n_free = len([n for n in fit_model(model).names if n not in fix])
        if steps is None:
            assert max_steps is not None
            check_adaptive(walkers, max_steps, burn, n_free)
        else:
            check_run(walkers, steps, DEFAULT_BURN if burn is None else burn, n_free)
        options["method"] = "mcmc"
        options["mcmc"] = mcmc
    if profile:
        options["profile"] = True
    rows = _run_batch(
        plan,
        "fit",
        options,
        workers=workers,
        scheduler=scheduler,
        use_dask=use_dask,
        chunk_size=chunk_size,
        store=store,
        overwrite=overwrite,
        progress=progress,
    )
    require_some_ok(rows, "fitted")
    names = list(fit_model(model).names)
    written: list[str] = []
    if out_dir is not None:
        written = write_batch_outputs(out_dir, plan, rows, "fit", model, names)
        if spectrum_json is not None:
            from tapgrowth.fileio import atomic_write_text

            atomic_write_text(Path(out_dir) / "spectrum.json", dump_json(spectrum_json) + "\n")
            written.append("spectrum.json")
    n_failed = sum(1 for r in rows if r["status"] != "ok")
    calibration = _calibration_json(plan)
    if as_json:
        doc: dict[str, Any] = {
            "model": model,
            "rows": [nest_fit_row(r, model) for r in rows],
            "n_curves": len(rows),
            "n_failed": n_failed,
            "calibration": calibration,
        }
        if spectrum_json is not None:
            doc["spectrum"] = spectrum_json
        click.echo(dump_json(doc))
        return
    if len(rows) <= _MAX_LINES:
        for r in rows:
            head = f"{r['file']}" + (f" curve {r['curve']}: " if r["curve"] is not None else ": ")
            if r["status"] != "ok":
                click.echo(head + f"failed: {short_reason(r)}")
                continue
            if mcmc is not None:
                click.echo(head + _posterior_text(r, names))
            else:
                pars = ", ".join(
                    f"{n} = {r[n]:.5g}" + (f" ± {r[n + '_stderr']:.2g}" if r[n + "_stderr"] else "")
                    for n in names
                )
                click.echo(
                    head + f"{pars}; reduced chi2 = {r['reduced_chi2']:.3g}, {r['n_points']} pts"
                )
                if r.get("fit_warning"):
                    click.echo(f"  WARNING: {r['fit_warning']}")
            if profile:
                click.echo(
                    "  identifiability: "
                    + ", ".join(
                        f"{n} {r[n + '_verdict']}"
                        for n in names
                        if r.get(n + "_verdict") is not None
                    )
                )
    else:
        ok = [r for r in rows if r["status"] == "ok"]
        key = "_median" if mcmc is not None else ""
        med = ", ".join(
            f"{n} {float(np.nanmedian([r[n + key] for r in ok])):.5g}"
            for n in names
            if any(np.isfinite(r[n + key]) for r in ok)
        )
        what = "posterior" if mcmc is not None else "fit"
        click.echo(
            f"{model} {what} of {len(rows)} curves: {len(ok)} ok, {n_failed} failed; "
            f"medians: {med} (SI; --json or --out for every row)"
        )
        n_warn = sum(1 for r in ok if r.get("fit_warning"))
        if mcmc is None and n_warn:
            click.echo(
                f"WARNING: {n_warn} of {len(ok)} fits with unreliable standard errors (column "
                "fit_warning): a ridge of χ²; use --profile, or --fix a parameter"
            )
        if mcmc is not None:
            n_conv = sum(1 for r in ok if r["converged"])
            if n_conv < len(ok):
                click.echo(
                    f"WARNING: {len(ok) - n_conv} of {len(ok)} posteriors NOT CONVERGED (column "
                    "converged, reason in mcmc_message): raise --max-steps (or, with --steps, "
                    "run more --steps or a longer --burn)"
                )
    if spectrum_json is not None:
        click.echo(_shape_line(spectrum_json).strip())
    _echo_calibration(calibration)
    if written:
        click.echo(f"wrote {', '.join(f'{out_dir}/{w}' for w in written)}")


def _posterior_text(row: dict[str, Any], names: list[str]) -> str:
    """One batch row of ``fit --method mcmc`` as text: median and 68 % interval of each
    sampled parameter, and whether the run converged."""
    pars = ", ".join(
        f"{n} {row[n + '_median']:.5g} [{row[n + '_q16']:.5g}, {row[n + '_q84']:.5g}]"
        for n in names
        if isinstance(row.get(n + "_median"), float) and math.isfinite(row[n + "_median"])
    )
    conv = "converged" if row["converged"] else "WARNING: NOT CONVERGED"
    return f"{pars} (median [68 %]); {conv}"


def _identifiability_json(ident: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    return {n: {k: v for k, v in d.items() if k != "profile"} for n, d in ident.items()}


def _name_width(names: Any) -> int:
    """The column width of parameter names in the text output: 16, or the longest name."""
    return max([16, *(len(str(n)) for n in names)])


def _echo_identifiability(ident: dict[str, dict[str, Any]]) -> None:
    """The profile intervals; an end where the scan met a bound is open: ``(1e-18 at
    bound, 3.2e-08]``."""
    click.echo("  identifiability (profile likelihood, 95 %):")
    w = _name_width(ident)
    for n, d in ident.items():
        lo_open, hi_open = d.get("lower_at_bound", False), d.get("upper_at_bound", False)
        lo = f"{d['profile_lower']:.5g}" + (" at bound" if lo_open else "")
        hi = f"{d['profile_upper']:.5g}" + (" at bound" if hi_open else "")
        click.echo(
            f"    {n:{w}s} {d['verdict']:15s} {'(' if lo_open else '['}{lo}, {hi}"
            f"{')' if hi_open else ']'} {d['unit']}"
        )
        for side in ("lower", "upper"):
            note = str(d.get(f"{side}_note", ""))
            if note.startswith("the model's domain"):
                click.echo(f"    {'':{w}s} {side} end at {note}")
    low = {n: d["chi2_below_fit"] for n, d in ident.items() if d.get("chi2_below_fit", 0) < -0.1}
    if low:
        click.echo(
            "WARNING: the profile found χ² below the least-squares fit's (by "
            + ", ".join(f"{-v:.3g} along {n}" for n, v in low.items())
            + "): the fit stopped on a ridge, not at the minimum; its values and the "
            "intervals above are relative to that point (--fix a parameter of the ridge)"
        )


def _fit_one(
    curve: Any,
    options: dict[str, Any],
    as_json: bool,
    out_dir: str | None,
    profile: bool = False,
    spectrum_json: dict[str, Any] | None = None,
) -> None:
    """The single-curve ``fit``: any failure is an error (exit 2)."""
    from tapgrowth.analysis.fitting import fit_curve

    file = curve.metadata.source
    opts = {k: v for k, v in options.items() if k != "model"}
    model = options["model"]
    try:
        res = fit_curve(curve, model, **opts)
    except DataError as exc:
        raise DataError(f"{file}: {exc}" if file not in str(exc) else str(exc)) from None
    d = res.to_json_dict()
    if spectrum_json is not None:
        d["spectrum"] = spectrum_json
    ident = None
    if profile:
        from tapgrowth.analysis.identifiability import identifiability

        ident = identifiability(curve, res, fix=opts.get("fix"))
        d["identifiability"] = _identifiability_json(ident)
    if out_dir is not None:
        from tapgrowth.analysis.outputs import write_fit_outputs

        write_fit_outputs(out_dir, res, dump_json(d) + "\n")
    if as_json:
        click.echo(dump_json(d))
        return
    click.echo(
        f"{file} curve {curve.label}: {model} fit, {res.n_points} points, "
        f"reduced chi2 = {res.reduced_chi2:.4g}, t0 = {_fmt(res.t0, 's')}"
    )
    w = _name_width(res.parameters)
    for k, v in res.parameters.items():
        se = (
            "fixed" if not v["vary"] else ("± -" if v["stderr"] is None else f"± {v['stderr']:.4g}")
        )
        click.echo(f"  {k:{w}s} = {v['value']:.6g} {se} {v['unit']}")
    for line in _calibration_lines(d["calibration"]):
        click.echo(f"  {line}")
    if not res.success:
        click.echo(
            "WARNING: the least-squares fit stopped before converging "
            f"({' '.join(res.message.split()) or 'no reason given'}): the values may not be the "
            "optimum; --method mcmc explores the likelihood, --t0 or --fix may help"
        )
    for warning in res.warnings:
        click.echo(f"WARNING: {warning}")
    if spectrum_json is not None:
        click.echo(_shape_line(spectrum_json))
    if ident is not None:
        _echo_identifiability(ident)
    if out_dir is not None:
        click.echo(f"wrote {out_dir}/fit.csv, fit.json, fit.png")


def _shape_line(spectrum_json: dict[str, Any]) -> str:
    """The text line naming the creep-spectrum shape of a fit."""
    src = spectrum_json["source"]
    where = src["file"] if isinstance(src, dict) else src
    return (
        f"  creep-spectrum shape: {spectrum_json['elements']} element(s) from {where} "
        f"(digest {spectrum_json['digest']})"
    )


#: the text of Posterior.stopped
_STOPPED = {
    "steps": "a fixed-length run",
    "converged": "sampled until converged",
    "max_steps": "stopped at --max-steps",
}


def _posterior_one(
    curve: Any,
    options: dict[str, Any],
    mcmc: dict[str, Any],
    as_json: bool,
    out_dir: str | None,
    profile: bool = False,
    spectrum_json: dict[str, Any] | None = None,
) -> None:
    """The single-curve ``fit --method mcmc``: the posterior, its diagnostics and, with
    ``--out``, the chain, a corner plot and the predictive band."""
    from tapgrowth.analysis.inference import _arviz, sample_posterior

    if out_dir is not None:
        _arviz()  # posterior.nc is an ArviZ InferenceData: refused before sampling
    file = curve.metadata.source
    opts = {k: v for k, v in options.items() if k != "model"}
    model = options["model"]
    try:
        post = sample_posterior(curve, model, **mcmc, **opts)
    except DataError as exc:
        raise DataError(f"{file}: {exc}" if file not in str(exc) else str(exc)) from None
    d = post.to_json_dict()
    if spectrum_json is not None:
        d["spectrum"] = spectrum_json
    ident = None
    if profile:
        from tapgrowth.analysis.identifiability import identifiability

        ident = identifiability(curve, post.fit, post, fix=opts.get("fix"))
        d["identifiability"] = _identifiability_json(ident)
    written: list[str] = []
    if out_dir is not None:
        from tapgrowth.analysis.outputs import write_posterior_outputs

        written = [p.name for p in write_posterior_outputs(out_dir, post, dump_json(d) + "\n")]
    if as_json:
        click.echo(dump_json(d))
        return
    dg = post.diagnostics()
    click.echo(
        f"{file} curve {curve.label}: {model} posterior, {post.problem.t.size} points, "
        f"{dg['walkers']} walkers × {post.steps} steps (burn {post.burn}; "
        f"{_STOPPED[post.stopped]}), acceptance {dg['acceptance_fraction']:.2f}"
    )
    summary = post.summary()
    w = _name_width(summary)
    for k, q in summary.items():
        click.echo(
            f"  {k:{w}s} median {q['median']:.6g}  68 % [{q['q16']:.6g}, {q['q84']:.6g}]  "
            f"95 % [{q['q025']:.6g}, {q['q975']:.6g}] {q['unit']}  "
            f"(tau {dg['autocorr_time'][k]:.3g}, n_eff {dg['n_effective'][k]:.0f}, "
            f"R-hat {dg['rhat'][k]:.4f})"
        )
    click.echo(("" if post.converged else "WARNING: ") + post.message)
    for warning in post.warnings:
        click.echo("WARNING: " + warning)
    for line in _calibration_lines(d["calibration"]):
        click.echo(f"  {line}")
    if spectrum_json is not None:
        click.echo(_shape_line(spectrum_json))
    if ident is not None:
        _echo_identifiability(ident)
    if written:
        click.echo(f"wrote {', '.join(f'{out_dir}/{w}' for w in written)}")


def _item_curve(item: Any) -> Any:
    """A batch item as a Curve (a map pixel read)."""
    from tapgrowth.analysis.batch import PixelRef

    if isinstance(item, PixelRef):
        return item.read()
    return item


def _compare(
    plan: Any,
    compare_text: str,
    options: dict[str, Any],
    method: str,
    mcmc: dict[str, Any] | None,
    as_json: bool,
    out_dir: str | None,
    shape_source: dict[str, Any] | None = None,
) -> None:
    """``fit --compare M1,M2,...``: the comparison table of each curve (a model that takes a
    creep-spectrum shape with the shape of the block it runs in)."""
    from tapgrowth.analysis.batch import require_some_ok
    from tapgrowth.analysis.comparison import COMPARISON_COLUMNS, compare_batch
    from tapgrowth.analysis.fit_models import fit_model

    models = [m.strip() for m in compare_text.split(",") if m.strip()]
    for m in models:
        fit_model(m)
    opts = {k: v for k, v in options.items() if k != "model"}
    if mcmc is not None:
        from tapgrowth.analysis.inference import _arviz

        _arviz()  # WAIC and PSIS-LOO: refused before the first fit
        mcmc = {k: v for k, v in mcmc.items() if k != "priors"}
    curves = [_item_curve(c) for c in plan.items if not hasattr(c, "reason")]
    table = compare_batch(curves, models, method=method, mcmc=mcmc, **opts)
    rows = table.to_dict("records")
    require_some_ok([{"status": r["status"], "reason": r["reason"]} for r in rows], "compared")
    if out_dir is not None:
        from pathlib import Path

        from tapgrowth.fileio import atomic_write_text

        Path(out_dir).mkdir(parents=True, exist_ok=True)
        atomic_write_text(Path(out_dir) / "compare.csv", table.to_csv(index=False))
    shapes = {m: j for m in models if (j := _shape_json(m, shape_source)) is not None}
    if as_json:
        by_curve: dict[str, Any] = {}
        for r in rows:
            key = f"{r['file']}#{r['curve']}"
            entry = by_curve.setdefault(
                key, {"file": r["file"], "curve": r["curve"], "status": r["status"], "models": []}
            )
            if r["status"] != "ok":
                entry["reason"] = r["reason"]
                continue
            entry["models"].append({c: r[c] for c in COMPARISON_COLUMNS})
            if r["preferred"]:
                entry["preferred"] = r["model"]
        doc: dict[str, Any] = {"method": method, "curves": list(by_curve.values())}
        if shapes:
            doc["spectra"] = shapes
        click.echo(dump_json(doc))
        return
    crit = "loo" if method == "mcmc" else "aic"
    last: tuple[Any, Any] | None = None
    for r in rows:
        here = (r["file"], r["curve"])
        if here != last:
            click.echo(f"{r['file']} curve {r['curve']}:")
            last = here
        if r["status"] != "ok":
            click.echo(f"  failed: {r['reason']}")
            continue
        extra = (
            f"  WAIC {r['waic']:.1f} ± {r['waic_se']:.1f}  LOO {r['loo']:.1f} ± {r['loo_se']:.1f}"
            if method == "mcmc"
            else ""
        )
        click.echo(
            f"  {'*' if r['preferred'] else ' '} {r['model']:5s} k={r['k']}  chi2 {r['chi2']:.1f}"
            f"  AIC {r['aic']:.1f}  BIC {r['bic']:.1f}{extra}  delta {crit} {r['delta']:.1f}"
        )
    click.echo(f"* preferred (lowest {crit.upper()}; within 2: fewest parameters, first listed)")
    for m, j in shapes.items():
        click.echo(f"{m}:" + _shape_line(j)[1:])
    if out_dir is not None:
        click.echo(f"wrote {out_dir}/compare.csv")
