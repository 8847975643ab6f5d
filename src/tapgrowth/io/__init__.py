"""Readers of instrument files into the curve data model (:mod:`tapgrowth.io.curves`).

One module per format family, each exposing a ``READER`` that follows the contract of
:mod:`tapgrowth.io.reader`; :mod:`tapgrowth.io.registry` lists them in sniffing order and
imports a module only when its reader is needed.  ``tapgrowth formats`` prints the list:
NanoScope force files and force volumes (:mod:`~tapgrowth.io.nanoscope`), WSxM ``.curves``
(:mod:`~tapgrowth.io.wsxm`), Nanonis (:mod:`~tapgrowth.io.extras`), Igor ``.ibw``
(:mod:`~tapgrowth.io.igor`), tapgrowth's netCDF force-volume container
(:mod:`~tapgrowth.io.forcevolume`), text tables (:mod:`~tapgrowth.io.tabular`), and the
formats recognised and refused with their channels named (:mod:`~tapgrowth.io.others`).

>>> from tapgrowth.io import load                                  # doctest: +SKIP
>>> cs = load("curve.csv", sensitivity=12e-9)                      # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tapgrowth.io.curves import CurveSet

__all__ = ["FORMATS", "calibrate", "describe", "detect_format", "load", "open_map"]


def __getattr__(name: str) -> Any:
    if name == "FORMATS":  # computed on first use: it imports every reader module
        from tapgrowth.io.registry import readers

        return {r.name: r.title + (f" (extra: {r.extra})" if r.extra else "") for r in readers()}
    raise AttributeError(f"module 'tapgrowth.io' has no attribute {name!r}")


def detect_format(path: str | Path) -> str:
    """The name of the format of ``path``, from its content (see :mod:`~tapgrowth.io.registry`)."""
    from tapgrowth.io.registry import detect

    return detect(path).name


def load(
    path: str | Path,
    *,
    sensitivity: float | None = None,
    invert: bool | None = None,
    format: str | None = None,
) -> CurveSet:
    """Read any supported file into a :class:`~tapgrowth.io.curves.CurveSet`.

    Parameters
    ----------
    path : path
        The file.
    sensitivity : float, optional
        Amplitude calibration [m/V]: replaces the file's own (NanoScope ``Sens. AmplSens``,
        Igor ``AmpInvOLS``) and calibrates an amplitude recorded in V.
    invert : bool, optional
        Change the amplitude's sign (default: the reader decides; WSxM: when stored negative).
    format : str, optional
        Force a reader (a name of ``tapgrowth formats``).

    Raises
    ------
    DataError
        The file cannot be used; the message says what is wrong with which file.
    """
    from tapgrowth.io.registry import load as _load

    return _load(path, sensitivity=sensitivity, invert=invert, format=format)


def describe(
    path: str | Path,
    *,
    sensitivity: float | None = None,
    invert: bool | None = None,
    format: str | None = None,
    deflection_sensitivity: float | None = None,
    spring_constant: float | None = None,
) -> dict[str, Any]:
    """What ``tapgrowth inspect`` shows (see :func:`tapgrowth.io.registry.describe`);
    ``deflection_sensitivity`` [m/V] and ``spring_constant`` [N/m] replace the file's."""
    from tapgrowth.io.registry import describe as _describe

    return _describe(
        path,
        sensitivity=sensitivity,
        invert=invert,
        format=format,
        deflection_sensitivity=deflection_sensitivity,
        spring_constant=spring_constant,
    )


def open_map(
    path: str | Path, *, sensitivity: float | None = None, invert: bool | None = None
) -> Any | None:
    """A force-volume map read lazily, or None (see :func:`tapgrowth.io.registry.open_map`)."""
    from tapgrowth.io.registry import open_map as _open_map

    return _open_map(path, sensitivity=sensitivity, invert=invert)


def calibrate(curves: CurveSet, sensitivity: float) -> CurveSet:
    """Amplitude V → m with ``sensitivity`` [m/V] for every curve still in V."""
    return curves.calibrated(sensitivity)
