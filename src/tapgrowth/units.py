"""Unit parsing at the edges (CLI, config files, file headers).

This is the only module that knows about nm, us, kHz.  Everything it returns is a plain
float in SI units; the Python API never sees a unit string.

>>> parse_quantity("10nm", "m")
1e-08
>>> parse_quantity("292.57kHz", "Hz")
292570.0
>>> parse_quantity("0.5", "m")   # a bare number is SI
0.5
"""

from __future__ import annotations

import functools
import math
import re
from typing import Any

from tapgrowth.errors import ParameterError

__all__ = ["UnitError", "format_si", "parse_quantity", "scale_to_si"]


class UnitError(ParameterError):
    """A value could not be read as a quantity of the expected dimension (a
    :class:`~tapgrowth.errors.ParameterError`, hence a TapgrowthError and a ValueError)."""


@functools.lru_cache(maxsize=1)
def _registry() -> Any:  # pragma: no cover - trivial
    import pint

    ureg: Any
    try:  # pint's cached registry: 0.03 s to build instead of 0.2 s
        ureg = pint.UnitRegistry(cache_folder=":auto:")
    except Exception:  # an unwritable cache folder: the plain registry
        ureg = pint.UnitRegistry()
    # AFM-specific spellings: "us" for microseconds is standard in pint; "um" too.
    ureg.define("micron = micrometer")
    return ureg


_NUMBER = re.compile(r"^\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*$")
_NUMBER_UNIT = re.compile(r"^\s*([-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S+)\s*$")

# SI prefixes of the fast path (powers of 1000; the SI definitions, as in pint)
_SI_PREFIXES = {
    "f": 1e-15,
    "p": 1e-12,
    "n": 1e-9,
    "u": 1e-6,
    "µ": 1e-6,
    "μ": 1e-6,
    "m": 1e-3,
    "k": 1e3,
    "M": 1e6,
    "G": 1e9,
    "T": 1e12,
}


def _fast_factor(unit: str, si_unit: str) -> float | None:
    """The factor of ``unit`` into ``si_unit`` when ``unit`` is ``si_unit`` itself or one SI
    prefix before it (``nm`` → m, ``kHz`` → Hz, ``nm/s`` → m/s, ``GPa`` → Pa); None
    otherwise (pint decides).  Saves building pint's registry (0.8 s) for the common
    spellings; the results equal pint's (checked in the tests)."""
    if not si_unit:
        return None
    if unit == si_unit:
        return 1.0
    if len(unit) == len(si_unit) + 1 and unit[1:] == si_unit:
        return _SI_PREFIXES.get(unit[0])
    return None


@functools.lru_cache(maxsize=256)
def parse_quantity(text: str | float | int, si_unit: str, *, name: str = "value") -> float:
    """Parse ``text`` (``"10nm"``, ``"143 us"``, ``"400nm/s"``) into a float in ``si_unit``.

    A bare number is taken as already SI.  ``si_unit`` is a pint unit expression (``"m"``,
    ``"s"``, ``"m/s"``, ``"Hz"``, ``"J"``, ``"N/m"``, ``"Pa*s"``, ``""`` for dimensionless).
    Raises :class:`UnitError` naming ``name`` when the text is not a number with a unit of
    the right dimension.
    """
    if isinstance(text, int | float):
        value = float(text)
    else:
        s = str(text).strip()
        if not s:
            raise UnitError(f"{name}: empty value")
        fast = _NUMBER_UNIT.match(s)
        factor = _fast_factor(fast.group(2), si_unit) if fast is not None else None
        if _NUMBER.match(s):
            value = float(s)
        elif fast is not None and factor is not None:
            value = _scaled(float(fast.group(1)), factor)
        else:
            value = _pint_value(s, si_unit, name)
    if not math.isfinite(value):
        raise UnitError(f"{name}: {text!r} is not finite")
    return value


def _pint_value(s: str, si_unit: str, name: str) -> float:
    """``s`` read by pint and converted to ``si_unit`` (the general path)."""
    ureg = _registry()
    try:
        q = ureg.Quantity(s)
    except Exception as exc:
        raise UnitError(f"{name}: cannot read {s!r} as a quantity ({exc})") from None
    try:
        factor = float(ureg.Quantity(1.0, q.units).to(si_unit or "dimensionless").m)
    except Exception:
        raise UnitError(
            f"{name}: {s!r} is not a quantity in {si_unit or 'dimensionless'} units"
        ) from None
    return _scaled(float(q.magnitude), factor)


def _scaled(magnitude: float, factor: float) -> float:
    """magnitude × factor, dividing by 1/factor when that is an integer (3 nm → 3e-09 exactly,
    not 3.0000000000000004e-09)."""
    if 0 < abs(factor) < 1:
        inv = 1.0 / factor
        if abs(inv - round(inv)) <= 1e-9 * abs(inv):
            return magnitude / round(inv)
    return magnitude * factor


@functools.lru_cache(maxsize=256)
def scale_to_si(unit: str, si_unit: str) -> float:
    """Factor that converts a value in ``unit`` (``"nm"``, ``"V"``) to ``si_unit``.

    Used by file readers for column headers such as ``z [nm]``.  The unit itself or one SI
    prefix before it is read without pint (as in :func:`parse_quantity`; the factors equal
    pint's, checked in the tests), so that a file with SI or nm/ms/kHz headers is read
    without building pint's registry (0.2 s).
    """
    fast = _fast_factor(unit.strip(), si_unit)
    if fast is not None:
        return fast
    return _pint_scale(unit, si_unit)


def _pint_scale(unit: str, si_unit: str) -> float:
    """The factor of :func:`scale_to_si`, from pint (the general path)."""
    ureg = _registry()
    try:
        return float(ureg.Quantity(1.0, unit).to(si_unit).magnitude)
    except Exception:
        raise UnitError(f"unit {unit!r} is not convertible to {si_unit!r}") from None


_PREFIXES = [
    (1e-15, "f"),
    (1e-12, "p"),
    (1e-9, "n"),
    (1e-6, "u"),
    (1e-3, "m"),
    (1.0, ""),
    (1e3, "k"),
    (1e6, "M"),
    (1e9, "G"),
]


def format_si(value: float, unit: str, digits: int = 4) -> str:
    """Human-readable engineering notation: ``format_si(1.5e-8, "m") == "15 nm"``."""
    if value == 0 or not math.isfinite(value):
        return f"{value:g} {unit}"
    mag = abs(value)
    scale, prefix = _PREFIXES[0]
    for s, p in _PREFIXES:
        if mag >= s:
            scale, prefix = s, p
    return f"{value / scale:.{digits}g} {prefix}{unit}"
