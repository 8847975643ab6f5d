"""Shared CLI pieces: a click type for quantities with units, and clean error exits."""

from __future__ import annotations

import functools
import json
import math
import sys
from collections.abc import Callable
from typing import Any, TypeVar

import click

from tapgrowth.units import UnitError, parse_quantity

__all__ = ["Quantity", "clean_errors", "dump_json", "jsonable"]

F = TypeVar("F", bound=Callable[..., Any])


class Quantity(click.ParamType):
    """A value with a unit (``10nm``, ``143us``); a bare number is SI.  Converts to float SI."""

    name = "quantity"

    def __init__(self, si_unit: str) -> None:
        self.si_unit = si_unit

    def get_metavar(self, param: click.Parameter, ctx: click.Context | None = None) -> str:
        return f"Q[{self.si_unit or '1'}]"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        if isinstance(value, float):
            return value
        name = f"--{param.name.replace('_', '-')}" if param is not None and param.name else "value"
        try:
            return parse_quantity(str(value), self.si_unit, name=name)
        except UnitError as exc:
            fail(str(exc))  # one line, exit code 2


def fail(message: str) -> None:
    """Print a one-line error and exit with code 2 (bad input)."""
    click.echo(f"error: {message.splitlines()[0] if message else 'failed'}", err=True)
    sys.exit(2)


def clean_errors(func: F) -> F:
    """Turn ValueError/OSError (bad input, bad file) into a one-line message and exit code 2."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except (ValueError, OSError, KeyError) as exc:
            msg = str(exc) if not isinstance(exc, KeyError) else f"missing key {exc}"
            fail(msg.replace("\n", " "))
        except ImportError as exc:
            fail(str(exc))

    return wrapper  # type: ignore[return-value]


def jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays and non-finite floats (→ None) for JSON output."""
    import numpy as np

    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


def dump_json(obj: Any) -> str:
    """JSON text of ``obj`` with :func:`jsonable` applied (NaN → null)."""
    return json.dumps(jsonable(obj), indent=2, allow_nan=False)
