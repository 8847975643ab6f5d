"""``tapgrowth inspect``, ``rates`` and ``fit``: experimental curves from instrument files."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import click

from tapgrowth.cli.common import Quantity, clean_errors, dump_json
from tapgrowth.errors import DataError

__all__ = ["fit", "inspect", "rates"]

_SENS_HELP = "amplitude sensitivity (e.g. 12nm/V) to calibrate an amplitude recorded in V"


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


def _inspect_dict(cs: Any) -> dict[str, Any]:
    curves = []
    for c in cs:
        segs = []
        for s in c.segments:
            segs.append(
                {
                    "kind": s.kind,
                    "n_points": s.n_points,
                    "channels": s.channels(),
                    "piezo_range_m": [float(s.piezo[0]), float(s.piezo[-1])],
                    "amplitude_range": [float(s.amplitude.min()), float(s.amplitude.max())],
                    "duration_s": float(s.time[-1] - s.time[0]) if s.time is not None else None,
                }
            )
        curves.append(
            {
                "label": c.label,
                "amplitude_unit": c.amplitude_unit,
                "segments": segs,
                "metadata": c.metadata.summary(),
            }
        )
    return {"file": cs.source, "format": cs.format, "n_curves": len(cs), "curves": curves}


@click.command("inspect")
@click.argument("file", type=click.Path(dir_okay=True))
@click.option("--sensitivity", type=Quantity("m/V"), default=None, help=_SENS_HELP)
@_invert_option
@click.option("--json", "as_json", is_flag=True, help="print JSON")
@clean_errors
def inspect(file: str, sensitivity: float | None, invert: bool | None, as_json: bool) -> None:
    """Show the curves, segments, channels (units, points) and metadata of FILE."""
    cs = _load(file, sensitivity, invert)
    d = _inspect_dict(cs)
    if as_json:
        click.echo(dump_json(d))
        return
    click.echo(f"{d['file']}: {d['format']}, {d['n_curves']} curve(s)")
    md0 = cs[0].metadata
    for key, unit in (
        ("spring_constant", "N/m"),
        ("resonance_frequency", "Hz"),
        ("quality_factor", ""),
        ("piezo_velocity", "m/s"),
        ("free_amplitude", "m" if cs[0].amplitude_unit == "m" else "V"),
    ):
        v = getattr(md0, key)
        if v is not None:
            click.echo(f"  {key}: {_fmt(v, unit)}")
    if md0.set_point is not None:
        click.echo(f"  set_point: {md0.set_point:g} {md0.set_point_unit}")
    for c in d["curves"]:
        cal = ", ".join(c["metadata"]["calibration"]) or "none"
        click.echo(f"  curve {c['label']}: amplitude in {c['amplitude_unit']} (calibration: {cal})")
        for s in c["segments"]:
            ch = ", ".join(f"{k} [{u}]" for k, u in s["channels"].items())
            z0, z1 = s["piezo_range_m"]
            a0, a1 = s["amplitude_range"]
            click.echo(
                f"    {s['kind']:8s} {s['n_points']:6d} pts  piezo {_fmt(z0, 'm')} → "
                f"{_fmt(z1, 'm')}  amplitude {a0:.4g} … {a1:.4g} "
                f"{c['amplitude_unit']}  channels: {ch}"
            )


@click.command("rates")
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@click.option(
    "--piezo-velocity",
    type=Quantity("m/s"),
    default=None,
    help="v_p (default: the file's metadata or its time channel)",
)
@click.option("--sensitivity", type=Quantity("m/V"), default=None, help=_SENS_HELP)
@_invert_option
@click.option("--json", "as_json", is_flag=True, help="print JSON (one row per curve)")
@clean_errors
def rates(
    files: tuple[str, ...],
    piezo_velocity: float | None,
    sensitivity: float | None,
    invert: bool | None,
    as_json: bool,
) -> None:
    """Growth rates (Fig. 4): the initial slope of the abrupt decrease on each retract."""
    from tapgrowth.analysis.rates import rate_row

    sets = [_load(f, sensitivity, invert) for f in files]  # any unreadable file: exit 2
    rows = [rate_row(c, piezo_velocity) for cs in sets for c in cs]
    if as_json:
        click.echo(dump_json({"rows": rows}))
        return
    for r in rows:
        head = f"{r['file']} curve {r['curve']}: "
        if r["status"] != "ok":
            click.echo(head + f"{r['status']}: {r.get('reason', '')}")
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


def _parse_fix(items: tuple[str, ...], model: str) -> dict[str, float]:
    from tapgrowth.analysis.fitting import PARAMETERS
    from tapgrowth.units import UnitError, parse_quantity

    out: dict[str, float] = {}
    units = PARAMETERS[model]
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not value.strip():
            raise click.BadParameter(f"{item!r}: expected NAME=VALUE", param_hint="--fix")
        if name not in units:
            raise click.BadParameter(
                f"{name!r}: model {model} has parameters {', '.join(units)}", param_hint="--fix"
            )
        try:
            out[name] = parse_quantity(
                value.strip(), units[name].replace("^", "**"), name=f"--fix {name}"
            )
        except UnitError as exc:
            raise click.BadParameter(str(exc), param_hint="--fix") from None
    return out


def _t0(value: str) -> float | str:
    from tapgrowth.units import UnitError, parse_quantity

    if value.strip().lower() == "auto":
        return "auto"
    try:
        return parse_quantity(value, "s", name="--t0")
    except UnitError as exc:
        raise click.BadParameter(str(exc), param_hint="--t0") from None


def _pick_curve(cs: Any, which: str | None) -> Any:
    if which is None:
        return cs[0]
    for c in cs:
        if c.label == which:
            return c
    try:
        return cs[int(which)]
    except (ValueError, IndexError):
        labels = ", ".join(c.label for c in cs)
        raise DataError(f"{cs.source}: no curve {which!r} (curves: {labels})") from None


@click.command("fit")
@click.argument("file", type=click.Path(dir_okay=True))
@click.option(
    "--model",
    type=click.Choice(["a11", "a9", "kv", "map"]),
    default="a11",
    show_default=True,
    help="Eq. A11 as printed, the Eq. A9 variant, or a nonlinear model of the core",
)
@click.option(
    "--free-amplitude", type=Quantity("m"), default=None, help="A_f (default: the file's metadata)"
)
@click.option(
    "--piezo-velocity",
    type=Quantity("m/s"),
    default=None,
    help="v_p (default: the file's metadata or its time channel)",
)
@click.option(
    "--t0",
    "t0_text",
    default="auto",
    show_default=True,
    help="start of the growth on the retract: auto, or a time (e.g. 1.2ms)",
)
@click.option(
    "--fix",
    "fix_items",
    multiple=True,
    metavar="NAME=VALUE",
    help="hold a parameter fixed (SI or with units), repeatable",
)
@click.option("--curve", "which", default=None, help="curve label or index (default: first)")
@click.option("--sensitivity", type=Quantity("m/V"), default=None, help=_SENS_HELP)
@_invert_option
@click.option("--json", "as_json", is_flag=True, help="print JSON")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="write data + fitted curve (fit.csv), fit.json and fit.png here",
)
@clean_errors
def fit(
    file: str,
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
) -> None:
    """Fit Eq. A11 / A9 or a nonlinear growth model to the retract segment of FILE."""
    from tapgrowth.analysis.fitting import fit_curve

    fix = _parse_fix(fix_items, model)
    t0 = _t0(t0_text)
    cs = _load(file, sensitivity, invert)
    curve = _pick_curve(cs, which)
    try:
        res = fit_curve(
            curve,
            model,
            free_amplitude=free_amplitude,
            piezo_velocity=piezo_velocity,
            t0=t0,
            fix=fix,
        )
    except DataError as exc:
        raise DataError(f"{file}: {exc}" if file not in str(exc) else str(exc)) from None
    d = res.to_json_dict()
    if out_dir is not None:
        _write_fit(Path(out_dir), res, d)
    if as_json:
        click.echo(dump_json(d))
        return
    click.echo(
        f"{file} curve {curve.label}: {model} fit, {res.n_points} points, "
        f"reduced chi2 = {res.reduced_chi2:.4g}, t0 = {_fmt(res.t0, 's')}"
    )
    for k, v in res.parameters.items():
        se = (
            "fixed" if not v["vary"] else ("± -" if v["stderr"] is None else f"± {v['stderr']:.4g}")
        )
        click.echo(f"  {k:16s} = {v['value']:.6g} {se} {v['unit']}")
    if out_dir is not None:
        click.echo(f"wrote {out_dir}/fit.csv, fit.json, fit.png")


def _write_fit(out: Path, res: Any, d: dict[str, Any]) -> None:
    """Render everything first, then write each file atomically (temp + rename)."""
    import numpy as np

    from tapgrowth.plotting.curves import plot_fit, save_png
    from tapgrowth.reproduce.base import atomic_write_text

    cols = np.column_stack(
        [res.time, res.amplitude, res.z, res.amplitude_fit, res.z_fit, res.residuals]
    )
    lines = ["time_s,amplitude_m,z_m,amplitude_fit_m,z_fit_m,residual_m"]
    lines += [",".join(f"{v:.9g}" for v in row) for row in cols]
    csv_text = "\n".join(lines) + "\n"
    json_text = dump_json(d) + "\n"
    fig = plot_fit(res)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "fit.csv", csv_text)
    atomic_write_text(out / "fit.json", json_text)
    save_png(fig, out / "fit.png")
    json.loads(json_text)  # sanity: valid JSON
