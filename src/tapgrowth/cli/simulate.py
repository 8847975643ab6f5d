"""``tapgrowth simulate``: run one growth model and print or write its results."""

from __future__ import annotations

import io
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click
import numpy as np

from tapgrowth.cli._spectrum import spectrum_options
from tapgrowth.cli.common import (
    clean_errors,
    dump_json,
    given,
    jsonable,
    parameter_options,
)
from tapgrowth.errors import ParameterError
from tapgrowth.growth import MODELS, OPTIONS, ModelOption
from tapgrowth.params import GrowthParameters

F = TypeVar("F", bound=Callable[..., Any])

__all__ = [
    "ALIASES",
    "model_option",
    "model_options",
    "parameters_json",
    "simulate",
    "write_outputs",
]

_UNIT_TAGS = {
    "m": "m",
    "s": "s",
    "Hz": "Hz",
    "J": "J",
    "N/m": "N_per_m",
    "m/s": "m_per_s",
    "m/N": "m_per_N",
    "": "",
}


def parameters_json(result: Any) -> dict[str, Any]:
    """Flat SI parameters with their unit in the key (``free_amplitude_m``) and the options."""
    from tapgrowth.params import describe

    out: dict[str, Any] = {"model": result.model, **result.options}
    for name, d in describe(result.parameters).items():
        tag = _UNIT_TAGS.get(d["unit"], d["unit"].replace("/", "_per_"))
        out[f"{name}_{tag}" if tag else name] = d["value"]
    return out


def write_outputs(result: Any, out: Path, document: dict[str, Any]) -> list[Path]:
    """Write trajectory.csv, summary.json and amplitude.png into ``out``, each atomically."""
    from tapgrowth.errors import ParameterError
    from tapgrowth.fileio import atomic_write_bytes, atomic_write_text

    if out.exists() and not out.is_dir():
        raise ParameterError(f"--out {out}: exists and is not a directory")
    cols = result.columns()
    buf = io.StringIO()
    np.savetxt(
        buf,
        np.column_stack(list(cols.values())),
        delimiter=",",
        fmt="%.12g",
        header=",".join(cols),
        comments="",
    )
    # render the plot before writing anything, so a failure leaves no partial output set
    from tapgrowth.plotting import pyplot, render_png

    fig, ax = pyplot().subplots(figsize=(6, 4), layout="constrained")
    result.plot(ax=ax)
    ax.set_title(f"{result.model} {result.options}", fontsize=8)
    png = render_png(fig)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "trajectory.csv", out / "summary.json", out / "amplitude.png"]
    atomic_write_text(paths[0], buf.getvalue())
    atomic_write_text(paths[1], json.dumps(jsonable(document), indent=2) + "\n")
    atomic_write_bytes(paths[2], png)
    return paths


# historical flag spellings kept as aliases: {field name: (alias, ...)}
ALIASES: dict[str, tuple[str, ...]] = {"j0_fext": ("--j0fext",)}

_DEFAULT_TEXT = {
    "duration": "until the amplitude is back at A_f, at most the time to retract "
    "--retract-distance",
    "compliance": "J0·F_ext / F_ext(a_0), used by --static-force exact only",
}


def model_option(o: ModelOption) -> Callable[[F], F]:
    """The click option of growth-model option ``o`` (:data:`tapgrowth.growth.OPTIONS`)."""
    users = [name for name, m in MODELS.items() if o.name in m.options]
    flag = "--" + o.name.replace("_", "-")
    default = str(o.default).lower() if o.kind == "bool" else str(o.default)
    text = f"{o.doc[0].upper()}{o.doc[1:]} ({', '.join(users)} only).  [default: {default}]"
    if o.kind == "bool":
        decl = f"{flag}/--no-{flag[2:]}"
        return click.option(decl, o.name, default=None, help=text)
    kind: click.ParamType[Any] = (
        click.Choice(list(o.choices)) if o.kind == "choice" else click.IntRange(min=o.low)
    )
    return click.option(flag, o.name, type=kind, default=None, help=text)


def model_options(func: F) -> F:
    """One option per growth-model option of the registry (:data:`tapgrowth.growth.OPTIONS`
    of the options some model takes)."""
    taken = {n for m in MODELS.values() for n in m.options}
    for o in reversed([o for name, o in OPTIONS.items() if name in taken]):
        func = model_option(o)(func)
    return func


@click.command("simulate")
@click.option(
    "--model",
    type=click.Choice(list(MODELS)),
    default="kv",
    show_default=True,
    help="; ".join(f"{n}: {m.title} ({m.equations})" for n, m in MODELS.items()) + ".",
)
@model_options
@parameter_options(GrowthParameters.flat_fields(), aliases=ALIASES, default_text=_DEFAULT_TEXT)
@spectrum_options
@click.option(
    "--wlf",
    default=None,
    metavar="C1,C2,T_REF",
    help="WLF shift of the spectrum (C2, T_REF in K): with --temperature every retardation "
    "time is multiplied by a_T.",
)
@click.option("--json", "as_json", is_flag=True, help="Print parameters and summary as JSON.")
@click.option(
    "--out",
    type=click.Path(path_type=Path),
    default=None,
    help="Write trajectory.csv, summary.json and amplitude.png here.",
)
@clean_errors
def simulate(
    model: str,
    as_json: bool,
    out: Path | None,
    prony: Path | None,
    equilibrium_modulus: float,
    creep_spectrum: Path | None,
    glassy_compliance: float,
    wlf: str | None,
    **values: Any,
) -> None:
    """Simulate the growth of the protuberance during a retraction (default: the Fig. 7 set).

    Every parameter of tapgrowth.GrowthParameters and every option of the growth models is a
    flag; a parameter not given keeps the paper's value.  With --static-force exact,
    J0 = J0·F_ext / F_ext(0.165 nm), F_ext(d) = HR/(6d²).

    With --prony (or --creep-spectrum) the polymer has that spectrum's creep function: J0·F_ext
    = J_e F_ext/Φ and τ_N = the mean retardation time (Eq. 8, Φ = 2R) unless --j0-fext and
    --relaxation-time are given, which then scale and shift the fixed shape (as does
    --log10-time-shift, and --temperature with --wlf).
    """
    from tapgrowth.growth import simulate as run
    from tapgrowth.materials import WLF, load_spectrum

    flat = given(values, GrowthParameters.flat_fields())
    spectrum = load_spectrum(prony, equilibrium_modulus, creep_spectrum, glassy_compliance)
    shift = WLF.parse(wlf) if wlf is not None else None
    if spectrum is None:
        if shift is not None:
            raise ParameterError("--wlf: needs a spectrum (--prony or --creep-spectrum)")
    if shift is not None and "temperature" not in flat:
        raise ParameterError(
            "--wlf: needs --temperature (without it the spectrum stays at T_ref, a_T = 1, and "
            "--wlf would change nothing)"
        )
    if spectrum is None:
        params = GrowthParameters.from_flat(**flat)
    else:
        params = GrowthParameters.from_flat_spectrum(spectrum, wlf=shift, **flat)
    options = given(values, OPTIONS)
    m = MODELS[model]
    for name in options:
        if name not in m.options:
            raise ParameterError(
                f"--{name.replace('_', '-')}: model {model!r} takes no option {name!r}; "
                f"it takes {list(m.options)}"
            )
    if out is not None and out.exists() and not out.is_dir():
        raise ParameterError(f"--out {out}: exists and is not a directory")
    result = run(params, model, **options)
    document = {"parameters": parameters_json(result), "summary": result.summary.to_json_dict()}
    if spectrum is not None:
        document["parameters"]["spectrum_file"] = str(prony or creep_spectrum)
        document["parameters"]["spectrum_elements"] = len(spectrum.times)
    if out is not None:
        write_outputs(result, out, document)
    s = result.summary
    if s.collapsed:
        click.echo(
            f"note: the amplitude collapsed (τres = T) at t = {s.collapse_time:.6g} s, "
            f"cycle {s.collapse_cycle}",
            err=True,
        )
    if as_json:
        click.echo(dump_json(document))
    else:
        from tapgrowth.units import format_si

        lines = [
            f"model {result.model} {result.options}",
            f"  minimum amplitude   {format_si(s.min_amplitude, 'm')} at "
            f"{format_si(s.time_of_min, 's')}",
            f"  initial dh/dt       {format_si(s.initial_growth_rate, 'm/s')}",
            f"  10-90 % slope       {format_si(s.slope_10_90, 'm/s')}",
            f"  recovery time       {format_si(s.recovery_time, 's')}",
            f"  collapsed           {s.collapsed}"
            + (f" at {format_si(s.collapse_time, 's')}" if s.collapsed else ""),
        ]
        if out is not None:
            lines.append(f"  written to          {out}")
        click.echo("\n".join(lines))
