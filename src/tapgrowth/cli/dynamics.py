"""``tapgrowth dynamics``: the time-domain tapping-mode simulator (issue 5)."""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import click

from tapgrowth.cli.common import Quantity, clean_errors, dump_json, jsonable

__all__ = ["approach_retract_cmd", "dynamics"]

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
    from tapgrowth.plotting import pyplot
    from tapgrowth.plotting.dynamics import plot_curve_figure
    from tapgrowth.reproduce.base import atomic_write_bytes, atomic_write_text

    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: exists and is not a directory")
    buf = io.StringIO()
    buf.write(",".join(name for _, name in _CSV_COLUMNS) + "\n")
    for i in range(result.zc.size):
        cells = []
        for attr, _ in _CSV_COLUMNS:
            v = getattr(result, attr)[i]
            cells.append(str(v) if attr == "direction" else f"{float(v):.10g}")
        buf.write(",".join(cells) + "\n")
    fig = plot_curve_figure(result)
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=110, metadata={"Software": None})
    pyplot().close(fig)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "curve.csv", out / "parameters.json", out / "curve.png"]
    atomic_write_text(paths[0], buf.getvalue())
    atomic_write_text(paths[1], json.dumps(jsonable(parameters), indent=2) + "\n")
    atomic_write_bytes(paths[2], png.getvalue())
    return paths


@dynamics.command("approach-retract")
@click.option(
    "--spring-constant",
    type=Quantity("N/m"),
    default="40N/m",
    show_default=True,
    help="k (not stated by the paper).",
)
@click.option(
    "--resonance-frequency",
    type=Quantity("Hz"),
    default="293.23kHz",
    show_default=True,
    help="ν_r.",
)
@click.option("--quality-factor", type=Quantity(""), default="450", show_default=True, help="Q.")
@click.option(
    "--drive-frequency",
    type=Quantity("Hz"),
    default=None,
    help="ν [default: the resonance frequency].",
)
@click.option(
    "--free-amplitude",
    type=Quantity("m"),
    default="10nm",
    show_default=True,
    help="A_f, the free amplitude at the drive frequency.",
)
@click.option("--tip-radius", type=Quantity("m"), default="10nm", show_default=True)
@click.option("--hamaker-constant", type=Quantity("J"), default="5e-20J", show_default=True)
@click.option(
    "--contact-distance",
    type=Quantity("m"),
    default="0.165nm",
    show_default=True,
    help="a0: vdW below, DMT contact above.",
)
@click.option(
    "--effective-modulus",
    type=Quantity("Pa"),
    default="1GPa",
    show_default=True,
    help="E* of the DMT contact.",
)
@click.option(
    "--contact-damping",
    type=Quantity("Pa*s"),
    default="0",
    show_default=True,
    help="η of the viscous contact force η√(Rδ)dδ/dt.",
)
@click.option(
    "--surface",
    type=click.Choice(["rigid", "kelvin-voigt", "sls"]),
    default="rigid",
    show_default=True,
)
@click.option(
    "--surface-compliance",
    type=Quantity("m/N"),
    default=None,
    help="J0 [default: the paper's Fig. 7, 15 nm / (HR/6a0²) = 4.9 m/N].",
)
@click.option(
    "--surface-relaxation-time", type=Quantity("s"), default="143us", show_default=True, help="τN."
)
@click.option(
    "--glassy-compliance",
    type=Quantity("m/N"),
    default="0",
    show_default=True,
    help="J_g, the instantaneous compliance of the SLS surface.",
)
@click.option(
    "--zc-start",
    type=Quantity("m"),
    default=None,
    help="First rest-position distance [default: A_f + 12 nm].",
)
@click.option(
    "--zc-stop", type=Quantity("m"), default=None, help="Turning distance [default: A_f − 4 nm]."
)
@click.option("--zc-step", type=Quantity("m"), default="0.5nm", show_default=True)
@click.option(
    "--retrace/--no-retrace",
    default=True,
    show_default=True,
    help="Come back from --zc-stop to --zc-start.",
)
@click.option("--periods-per-point", type=int, default=600, show_default=True)
@click.option("--steps-per-period", type=int, default=512, show_default=True)
@click.option("--json", "as_json", is_flag=True, help="Print the points as JSON (SI).")
@click.option(
    "--out",
    type=click.Path(path_type=Path),
    default=None,
    help="Write curve.csv, parameters.json and curve.png into this directory.",
)
@clean_errors
def approach_retract_cmd(
    spring_constant: float,
    resonance_frequency: float,
    quality_factor: float,
    drive_frequency: float | None,
    free_amplitude: float,
    tip_radius: float,
    hamaker_constant: float,
    contact_distance: float,
    effective_modulus: float,
    contact_damping: float,
    surface: str,
    surface_compliance: float | None,
    surface_relaxation_time: float,
    glassy_compliance: float,
    zc_start: float | None,
    zc_stop: float | None,
    zc_step: float,
    retrace: bool,
    periods_per_point: int,
    steps_per_period: int,
    as_json: bool,
    out: Path | None,
) -> None:
    """Stepwise approach-retract curve: amplitude, phase (lag behind the drive, 90° free at
    resonance), mean deflection, minimum gap, peak force, dissipated energy and surface height
    against the rest-position distance zc, the state carried from point to point."""
    from tapgrowth.dynamics import ContactModel, Numerics, Surface, TappingSystem
    from tapgrowth.dynamics.spectroscopy import approach_retract, distance_points
    from tapgrowth.params import Cantilever, Tip

    cant = Cantilever(
        resonance_frequency=resonance_frequency,
        quality_factor=quality_factor,
        drive_frequency=resonance_frequency if drive_frequency is None else drive_frequency,
        spring_constant=spring_constant,
    )
    tip = Tip(
        hamaker_constant=hamaker_constant, tip_radius=tip_radius, contact_distance=contact_distance
    )
    contact = ContactModel(
        force_law="vdw-dmt-viscous" if contact_damping > 0 else "vdw-dmt",
        effective_modulus=effective_modulus,
        contact_damping=contact_damping,
    )
    j0 = 15e-9 / tip.force_at_contact if surface_compliance is None else surface_compliance
    surf = Surface(
        kind=surface,
        compliance=j0,
        relaxation_time=surface_relaxation_time,
        glassy_compliance=glassy_compliance if surface == "sls" else 0.0,
    )
    num = Numerics(steps_per_period=steps_per_period, periods_per_point=periods_per_point)
    system = TappingSystem(
        cantilever=cant,
        tip=tip,
        contact=contact,
        surface=surf,
        free_amplitude=free_amplitude,
        numerics=num,
    )
    start = free_amplitude + 12e-9 if zc_start is None else zc_start
    stop = free_amplitude - 4e-9 if zc_stop is None else zc_stop
    zc, _ = distance_points(start, stop, zc_step, retrace)
    n_steps = zc.size * periods_per_point * steps_per_period
    if out is not None and out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: exists and is not a directory")

    bar = None
    if n_steps > 5_000_000:
        from tqdm import tqdm

        bar = tqdm(total=int(zc.size), unit="pt", desc="approach-retract", leave=False)
    try:
        result = approach_retract(
            system, start, stop, zc_step, retrace, progress=bar.update if bar is not None else None
        )
    finally:
        if bar is not None:
            bar.close()
    parameters = {k: d["value"] for k, d in system.describe().items()}
    parameters |= {"zc_start": start, "zc_stop": stop, "zc_step": zc_step, "retrace": retrace}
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
