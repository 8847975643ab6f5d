"""The options that give a polymer a creep-spectrum shape from a file, shared by
``tapgrowth simulate`` and ``tapgrowth fit``: ``--prony FILE [--equilibrium-modulus G_e]``
(a generalized-Maxwell relaxation spectrum, converted exactly to its creep spectrum) or
``--creep-spectrum FILE [--glassy-compliance J_g]`` (a generalized Kelvin-Voigt spectrum);
the files are read by :func:`tapgrowth.materials.load_spectrum`."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

from tapgrowth.cli.common import SETTINGS, checked_option
from tapgrowth.fileio import file_sha256

F = TypeVar("F", bound=Callable[..., Any])

__all__ = ["SPECTRUM_FLAGS", "given_spectrum_flags", "spectrum_options", "spectrum_source"]

#: the flags of :func:`spectrum_options`, by parameter name
SPECTRUM_FLAGS = {
    "prony": "--prony",
    "equilibrium_modulus": "--equilibrium-modulus",
    "creep_spectrum": "--creep-spectrum",
    "glassy_compliance": "--glassy-compliance",
}


def spectrum_options(func: F) -> F:
    """``--prony``, ``--equilibrium-modulus``, ``--creep-spectrum``, ``--glassy-compliance``
    (parameters ``prony``, ``equilibrium_modulus``, ``creep_spectrum``, ``glassy_compliance``;
    pass them to :func:`tapgrowth.materials.load_spectrum`)."""
    func = checked_option(
        "--glassy-compliance",
        SETTINGS["glassy_compliance"],
        "J_g of --creep-spectrum [1/Pa]",
        default=0.0,
        show_default=True,
    )(func)
    func = click.option(
        "--creep-spectrum",
        type=click.Path(exists=True, dir_okay=False, path_type=Path),
        default=None,
        help="The polymer's creep spectrum (generalized Kelvin-Voigt) instead: two columns "
        "λ_i [s] and J_i [1/Pa].",
    )(func)
    func = checked_option(
        "--equilibrium-modulus",
        SETTINGS["equilibrium_modulus"],
        "G_e of --prony [Pa] (0: a fluid, which the growth models refuse)",
        default=0.0,
        show_default=True,
    )(func)
    func = click.option(
        "--prony",
        type=click.Path(exists=True, dir_okay=False, path_type=Path),
        default=None,
        help="The polymer's relaxation spectrum (generalized Maxwell): two columns τ_i [s] and "
        "G_i [Pa], whitespace-separated, # comments; converted exactly to its creep spectrum.",
    )(func)
    return func


def given_spectrum_flags(ctx: click.Context) -> list[str]:
    """The flags of :func:`spectrum_options` given on the command line (not defaults)."""
    return [
        flag
        for name, flag in SPECTRUM_FLAGS.items()
        if ctx.get_parameter_source(name) not in (None, click.core.ParameterSource.DEFAULT)
    ]


def spectrum_source(
    prony: str | os.PathLike[str] | None,
    equilibrium_modulus: float,
    creep_spectrum: str | os.PathLike[str] | None,
    glassy_compliance: float,
) -> dict[str, Any]:
    """Where a shape came from, for a result's JSON: the file, its kind (``prony`` or
    ``creep-spectrum``), the SHA-256 of its bytes, and G_e [Pa] or J_g [1/Pa]."""
    path = prony if prony is not None else creep_spectrum
    assert path is not None
    out: dict[str, Any] = {"file": os.fspath(path), "sha256": file_sha256(path)}
    if prony is not None:
        out.update(kind="prony", equilibrium_modulus_Pa=equilibrium_modulus)
    else:
        out.update(kind="creep-spectrum", glassy_compliance_per_Pa=glassy_compliance)
    return out
