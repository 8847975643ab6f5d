"""``tapgrowth dynamics``: the time-domain tapping-mode simulator."""

from __future__ import annotations

import dataclasses
import io
import json
from pathlib import Path
from typing import Any

import click

from tapgrowth.cli.common import (
    Quantity,
    clean_errors,
    dump_json,
    given,
    jsonable,
    parameter_options,
)
from tapgrowth.dynamics.params import check_given
from tapgrowth.dynamics.system import DistanceRange, TappingSystem
from tapgrowth.errors import ParameterError

__all__ = ["ALIASES", "approach_retract_cmd", "dynamics"]

_CSV_COLUMNS = (
    ("zc", "zc_m"),
    ("direction", "direction"),
    ("amplitude", "amplitude_m"),
    ("phase_deg", "phase_deg"),
    ("mean_deflection", "mean_deflection_m"),
    ("min_gap", "min_gap_m"),
    ("max_force", "max_force_N"),
    ("dissipated_energy", "dissipated_energy_J"),
    ("virial", "virial_N_m"),
    ("height", "height_m"),
    ("sample_force", "sample_force_N"),
    ("residence_fraction", "residence_fraction"),
    ("contact_fraction", "contact_fraction"),
)


@click.group("dynamics")
def dynamics() -> None:
    """Time-domain simulation of the tapping cantilever over a (viscoelastic) surface."""


def _write_outputs(result: Any, out: Path, parameters: dict[str, Any]) -> list[Path]:
    """curve.csv, parameters.json and curve.png, each written atomically; the plot is rendered
    before anything is written so that a failure leaves no partial set."""
    from tapgrowth.fileio import atomic_write_bytes, atomic_write_text
    from tapgrowth.plotting import render_png
    from tapgrowth.plotting.dynamics import figure_curve

    if out.exists() and not out.is_dir():
        raise ParameterError(f"--out {out}: exists and is not a directory")
    buf = io.StringIO()
    buf.write(",".join(name for _, name in _CSV_COLUMNS) + "\n")
    for i in range(result.zc.size):
        cells = []
        for attr, _ in _CSV_COLUMNS:
            v = getattr(result, attr)[i]
            cells.append(str(v) if attr == "direction" else f"{float(v):.10g}")
        buf.write(",".join(cells) + "\n")
    png = render_png(figure_curve(result))
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "curve.csv", out / "parameters.json", out / "curve.png"]
    atomic_write_text(paths[0], buf.getvalue())
    atomic_write_text(paths[1], json.dumps(jsonable(parameters), indent=2) + "\n")
    atomic_write_bytes(paths[2], png)
    return paths


# historical flag spellings kept as aliases: {field name: (alias, ...)}
ALIASES: dict[str, tuple[str, ...]] = {
    "kind": ("--surface",),
    "compliance": ("--surface-compliance",),
    "relaxation_time": ("--surface-relaxation-time",),
}

_DEFAULT_TEXT = {
    "drive_frequency": "the resonance frequency",
    "compliance": "J0·F_ext / F_ext(a0) = 15 nm / (HR/6a0²) = 4.9 m/N, the paper's Fig. 7",
    "j0_fext": "15nm, giving the default --compliance",
    "kind": "rigid",
    "zc_start": "A_f + 12 nm",
    "zc_stop": "A_f − 4 nm",
}


def _quantity_list(unit: str) -> Any:
    """A click callback: a comma-separated list of quantities (``45kHz,280kHz``) as SI floats."""

    def convert(ctx: click.Context, param: click.Parameter, value: str | None) -> Any:
        if value is None:
            return None
        q = Quantity(unit)
        return [q.convert(item.strip(), param, ctx) for item in value.split(",") if item.strip()]

    return convert


def _system_fields() -> dict[str, dataclasses.Field[Any]]:
    """The inputs of :meth:`TappingSystem.from_flat` and of the distance range: every field of
    the parameter classes becomes an option with no edit here."""
    return {
        **TappingSystem.flat_fields(),
        **{f.name: f for f in dataclasses.fields(DistanceRange)},
    }


@dynamics.command("approach-retract")
@parameter_options(_system_fields(), aliases=ALIASES, default_text=_DEFAULT_TEXT)
@click.option(
    "--retrace/--no-retrace",
    default=True,
    show_default=True,
    help="Come back from --zc-stop to --zc-start.",
)
@click.option(
    "--prony",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    default=None,
    help="Prony series of the generalized-Maxwell surface: two columns τ_i [s] and G_i [Pa], "
    "whitespace-separated, # comments.",
)
@click.option(
    "--from-rest",
    is_flag=True,
    help="Start every point from rest over an undeformed surface (each point computed "
    "independently) instead of carrying the state from point to point.",
)
@click.option(
    "--mode-frequency",
    callback=_quantity_list("Hz"),
    default=None,
    help="Resonance frequencies of 1 to 3 flexural eigenmodes, comma-separated, the first "
    "first (45kHz,280kHz,792kHz); replaces --resonance-frequency.  Needs --mode-stiffness and "
    "--mode-quality.",
)
@click.option(
    "--mode-stiffness",
    callback=_quantity_list("N/m"),
    default=None,
    help="Stiffness of each eigenmode [N/m], comma-separated; replaces --spring-constant.",
)
@click.option(
    "--mode-quality",
    callback=_quantity_list(""),
    default=None,
    help="Quality factor of each eigenmode, comma-separated; replaces --quality-factor.",
)
@click.option("--json", "as_json", is_flag=True, help="Print the points as JSON (SI).")
@click.option(
    "--out",
    type=click.Path(path_type=Path),
    default=None,
    help="Write curve.csv, parameters.json and curve.png into this directory.",
)
@clean_errors
def approach_retract_cmd(
    retrace: bool,
    as_json: bool,
    out: Path | None,
    prony: Path | None,
    from_rest: bool,
    mode_frequency: list[float] | None,
    mode_stiffness: list[float] | None,
    mode_quality: list[float] | None,
    **values: Any,
) -> None:
    """Stepwise approach-retract curve: amplitude, phase (lag behind the drive, 90° free at
    resonance), mean deflection, minimum gap, peak force, dissipated energy and surface height
    against the rest-position distance zc, the state carried from point to point.

    Every field of the cantilever, tip, contact model, surface and numerics is an option; one
    not given keeps its default."""
    from tapgrowth.dynamics.spectroscopy import approach_retract, distance_points

    fields = TappingSystem.flat_fields()
    flat = given(values, fields)
    flat.setdefault("kind", "rigid")
    check_given(flat["kind"], flat)
    if prony is not None:
        from tapgrowth.materials import read_prony_file

        spectrum = read_prony_file(prony)
        flat["prony_times"], flat["prony_moduli"] = spectrum.times, spectrum.moduli
    elif flat["kind"] == "generalized-maxwell":
        raise ParameterError("--surface generalized-maxwell: needs --prony FILE")
    for key, lst in (
        ("mode_frequency", mode_frequency),
        ("mode_stiffness", mode_stiffness),
        ("mode_quality", mode_quality),
    ):
        if lst is not None:
            flat[key] = lst
    system = TappingSystem.from_flat(**flat)
    distances = DistanceRange(**given(values, [f.name for f in dataclasses.fields(DistanceRange)]))
    start, stop, zc_step = distances.resolve(system.free_amplitude)
    try:
        zc, _ = distance_points(start, stop, zc_step, retrace)
    except ValueError as exc:  # too many points: a bad choice of the distance options
        raise ParameterError(f"--zc-start/--zc-stop/--zc-step: {exc}") from None
    numerics = system.numerics
    n_steps = zc.size * numerics.periods_per_point * numerics.steps_per_period
    if out is not None and out.exists() and not out.is_dir():
        raise ParameterError(f"--out {out}: exists and is not a directory")

    bar = None
    if n_steps > 5_000_000:
        from tqdm import tqdm

        bar = tqdm(total=int(zc.size), unit="pt", desc="approach-retract", leave=False)
    try:
        result = approach_retract(
            system,
            start,
            stop,
            zc_step,
            retrace,
            progress=bar.update if bar is not None else None,
            from_rest=from_rest,
        )
    finally:
        if bar is not None:
            bar.close()
    parameters = {k: d["value"] for k, d in system.describe().items()}
    parameters |= {"zc_start": start, "zc_stop": stop, "zc_step": zc_step, "retrace": retrace}
    parameters |= {"from_rest": from_rest, "modes": system.n_modes}
    if out is not None:
        _write_outputs(result, out, parameters)
    if as_json:
        click.echo(dump_json({"points": result.points()}))
    else:
        click.echo(
            f"{'zc [nm]':>9} {'dir':>8} {'A [nm]':>9} {'phase':>8} {'min gap':>9} "
            f"{'F_peak [nN]':>11} {'E_dis [eV]':>11} {'h [nm]':>8}"
        )
        for p in result.points():
            click.echo(
                f"{p['zc_m'] * 1e9:9.3f} {p['direction']:>8} {p['amplitude_m'] * 1e9:9.4f} "
                f"{p['phase_deg']:8.3f} {p['min_gap_m'] * 1e9:9.4f} "
                f"{p['max_force_N'] * 1e9:11.4f} {p['dissipated_energy_J'] / 1.602176634e-19:11.4f}"
                f" {p['height_m'] * 1e9:8.4f}"
            )
        if out is not None:
            click.echo(f"written to {out}")
