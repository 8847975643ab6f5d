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

__all__ = ["UnitError", "format_si", "parse_quantity", "scale_to_si"]


class UnitError(ValueError):
    """A value could not be read as a quantity of the expected dimension."""


@functools.lru_cache(maxsize=1)
def _registry():  # pragma: no cover - trivial
    import pint

    ureg = pint.UnitRegistry()
    # AFM-specific spellings: "us" for microseconds is standard in pint; "um" too.
    ureg.define("micron = micrometer")
    return ureg


_NUMBER = re.compile(r"^\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*$")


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
        if _NUMBER.match(s):
            value = float(s)
        else:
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
            value = _scaled(float(q.magnitude), factor)
    if not math.isfinite(value):
        raise UnitError(f"{name}: {text!r} is not finite")
    return value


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

    Used by file readers for column headers such as ``z [nm]``.
    """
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
