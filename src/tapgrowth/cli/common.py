"""Shared CLI pieces: a click type for quantities with units, clean error exits, and the
options generated from the parameter dataclasses' field metadata."""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, TypeVar

import click

from tapgrowth.params import param_field
from tapgrowth.units import UnitError, parse_quantity

__all__ = [
    "SETTINGS",
    "CheckedValue",
    "CommandSettings",
    "Quantity",
    "check_value",
    "checked_option",
    "clean_errors",
    "dump_json",
    "field_help",
    "field_option",
    "given",
    "jsonable",
    "parameter_options",
]

F = TypeVar("F", bound=Callable[..., Any])


class Quantity(click.ParamType):  # type: ignore[type-arg]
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


class CheckedValue(click.ParamType):  # type: ignore[type-arg]
    """A value of parameter field ``f`` (:func:`tapgrowth.params.param_field`), read and
    checked when the command line is parsed: a quantity of the field's unit (``10nm``; a bare
    number is SI) or an integer for an ``integer`` field, within the field's range
    (:func:`tapgrowth.params.check_field`, the check the simulator's parameters get).  A
    word of ``words`` (``auto``) is passed through as is.  A bad value is a one-line error
    naming the option, the value and the allowed range, exit code 2, before anything runs."""

    def __init__(self, f: dataclasses.Field[Any], *, words: Sequence[str] = ()) -> None:
        md = f.metadata
        self.field = f
        self.unit = str(md.get("unit", ""))
        self.integer = bool(md.get("integer"))
        self.words = tuple(w.lower() for w in words)
        self.name = "integer" if self.integer else "quantity"

    def get_metavar(self, param: click.Parameter, ctx: click.Context | None = None) -> str:
        base = "N" if self.integer else f"Q[{self.unit or '1'}]"
        return "|".join([*self.words, base]) if self.words else base

    def allowed(self) -> str:
        """The allowed range as text: ``(0, 1e-05] m`` (plus the words)."""
        from tapgrowth.params import range_text

        text = range_text(self.field)
        return " or ".join([*self.words, text]) if self.words else text

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        from tapgrowth.errors import ParameterError

        try:
            return check_value(self.field, value, _param_flag(param), words=self.words)
        except ParameterError as exc:
            fail(str(exc))


def check_value(
    f: dataclasses.Field[Any], value: Any, flag: str, *, words: Sequence[str] = ()
) -> Any:
    """``value`` (text with a unit, or a number in SI) read and checked against parameter
    field ``f`` (:func:`tapgrowth.params.check_field`): the float (int for an ``integer``
    field), or a word of ``words`` as given.  :class:`~tapgrowth.errors.ParameterError` of
    one line naming ``flag``, the value and the allowed range.  The check of
    :class:`CheckedValue` (command-line options) and of the app's inputs."""
    from tapgrowth.errors import ParameterError
    from tapgrowth.params import check_field, range_text

    low_words = tuple(w.lower() for w in words)
    if isinstance(value, str) and value.strip().lower() in low_words:
        return value.strip().lower()
    allowed = " or ".join([*low_words, range_text(f)])
    unit = str(f.metadata.get("unit", ""))
    if isinstance(value, bool):
        raise ParameterError(f"{flag} = {value!r}: not a number (allowed: {allowed})")
    if isinstance(value, int | float):
        number: float | int = value
    elif f.metadata.get("integer"):
        try:
            number = int(str(value).strip())
        except ValueError:
            raise ParameterError(
                f"{flag} = {value!r}: not an integer (allowed: {allowed})"
            ) from None
    else:
        try:
            number = parse_quantity(str(value), unit, name=f"{flag} = {value!r}")
        except UnitError as exc:
            raise ParameterError(f"{exc} (allowed: {allowed})") from None
    try:
        return check_field(f, number)
    except ParameterError:
        bare = isinstance(value, int | float) or _is_number(str(value))
        si = f" ({number:g} {unit})" if unit and not bare else ""
        raise ParameterError(f"{flag} = {value}{si} is out of range: allowed {allowed}") from None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _param_flag(param: click.Parameter | None) -> str:
    """The option's longest flag (``--free-amplitude``), for messages."""
    if isinstance(param, click.Option) and param.opts:
        return max(param.opts, key=len)
    return f"--{param.name.replace('_', '-')}" if param is not None and param.name else "value"


def checked_option(
    flag: str,
    f: dataclasses.Field[Any],
    help: str,
    *,
    name: str | None = None,
    default: Any = None,
    show_default: bool = False,
    words: Sequence[str] = (),
) -> Callable[[F], F]:
    """A click option whose value is checked against field ``f``'s unit and range at parse
    time (:class:`CheckedValue`); its help ends with the allowed range."""
    kind = CheckedValue(f, words=words)
    decls = [flag] if name is None else [flag, name]
    text = help.rstrip(".") + f".  Allowed: {kind.allowed()}."
    return click.option(*decls, type=kind, default=default, show_default=show_default, help=text)


def fail(message: str) -> None:
    """Print a one-line error and exit with code 2 (bad input)."""
    click.echo(f"error: {message.splitlines()[0] if message else 'failed'}", err=True)
    sys.exit(2)


def _debug_requested() -> bool:
    ctx = click.get_current_context(silent=True)
    return bool(ctx is not None and ctx.find_root().params.get("debug"))


def _internal_error(exc: BaseException) -> None:
    """Report a bug: one line naming the exception and a log file holding the traceback;
    exit code 1."""
    import tempfile
    import time
    import traceback

    text = "".join(traceback.format_exception(exc))
    where = "not written"
    try:
        fd, name = tempfile.mkstemp(
            prefix=f"tapgrowth-error-{time.strftime('%Y%m%dT%H%M%S')}-", suffix=".log"
        )
        with open(fd, "w", encoding="utf-8") as fh:
            fh.write(" ".join(sys.argv) + "\n\n" + text)
        where = name
    except OSError:  # pragma: no cover - no writable temporary directory
        pass
    msg = str(exc).replace("\n", " ")
    click.echo(
        f"internal error: {type(exc).__name__}: {msg} (this is a bug in tapgrowth; "
        f"traceback in {where}; run with tapgrowth --debug to see it)",
        err=True,
    )
    sys.exit(1)


def clean_errors(func: F) -> F:
    """Bad input (a :class:`~tapgrowth.errors.TapgrowthError`, or an OSError: a file that
    cannot be read or written) becomes a one-line message and exit code 2.  Any other
    exception is a bug in tapgrowth: exit code 1 with a one-line ``internal error`` naming a
    log file with the traceback (``tapgrowth --debug`` shows the traceback instead)."""
    from tapgrowth.errors import TapgrowthError

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except click.exceptions.Exit:
            raise
        except (TapgrowthError, OSError) as exc:  # before click's: a FixError is both
            if _debug_requested():
                raise
            fail(str(exc).replace("\n", " "))
        except click.ClickException:
            raise
        except Exception as exc:
            if _debug_requested():
                raise
            _internal_error(exc)

    return wrapper  # type: ignore[return-value]


# ---------------------------------------------------------------- options from fields


def _option_flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def field_help(f: dataclasses.Field[Any], default_text: str | None = None) -> str:
    """The help of the option of parameter field ``f``: symbol, doc, range, default."""
    from tapgrowth.params import range_text
    from tapgrowth.units import format_si

    md = f.metadata
    sym = f"{md['symbol']}: " if md.get("symbol") else ""
    unit = str(md.get("unit", ""))
    if default_text is None:
        d = f.default
        if d is None or d is dataclasses.MISSING:
            default_text = "none"
        elif isinstance(d, str):
            default_text = d
        elif not unit or abs(float(d)) < 1e-15:
            default_text = f"{float(d):g}" + (f" {unit}" if unit else "")
        else:
            default_text = format_si(float(d), unit).replace(" ", "")
    return f"{sym}{md.get('doc', '')}.  Allowed: {range_text(f)}.  [default: {default_text}]"


def field_option(
    name: str,
    f: dataclasses.Field[Any],
    *,
    aliases: Sequence[str] = (),
    default_text: str | None = None,
) -> Callable[[F], F]:
    """The click option of parameter field ``f`` (:func:`tapgrowth.params.param_field`): flag
    ``--field-name`` (plus ``aliases``), a :class:`Quantity` of the field's unit, a
    ``click.Choice`` of its choices or an integer; default None (not given: the parameter set's
    own default applies)."""
    md = f.metadata
    kind: click.ParamType[Any]
    if md.get("choices"):
        kind = click.Choice(list(md["choices"]))
    elif md.get("integer"):
        kind = click.INT
    else:
        kind = Quantity(str(md.get("unit", "")))
    return click.option(
        _option_flag(name),
        *aliases,
        name,
        type=kind,
        default=None,
        help=field_help(f, default_text),
    )


def parameter_options(
    fields: Mapping[str, dataclasses.Field[Any]],
    *,
    aliases: Mapping[str, Sequence[str]] | None = None,
    default_text: Mapping[str, str] | None = None,
) -> Callable[[F], F]:
    """One :func:`field_option` per entry of ``fields`` (``{flat name: field}``), in order."""
    aliases = aliases or {}
    default_text = default_text or {}

    def decorate(func: F) -> F:
        for name in reversed(list(fields)):
            func = field_option(
                name,
                fields[name],
                aliases=aliases.get(name, ()),
                default_text=default_text.get(name),
            )(func)
        return func

    return decorate


@dataclasses.dataclass(frozen=True)
class CommandSettings:
    """The settings of the data commands' options that are not parameters of a physical
    model (``fit``'s sampler, the batch executor, a spectrum's end values, ``--t0``): their
    units and ranges, for :func:`checked_option`.  The physical options take the fields of
    the parameter dataclasses themselves (:mod:`tapgrowth.params`)."""

    walkers: int = param_field(
        32,
        "",
        "",
        "mcmc: ensemble size; from 2 (the smallest ensemble; the sampler needs an even number "
        "of at least twice the free parameters, checked when they are known) to 100000 (an "
        "ensemble far larger than any posterior needs)",
        2,
        100_000,
        low_inclusive=True,
        integer=True,
    )
    steps: int = param_field(
        3000,
        "",
        "",
        "mcmc: steps per walker; from 1 to 1e8 (days of sampling for the cheapest model)",
        1,
        100_000_000,
        low_inclusive=True,
        integer=True,
    )
    burn: int = param_field(
        1000,
        "",
        "",
        "mcmc: steps discarded as burn-in; from 0 to 1e8 (as --steps, which must exceed it)",
        0,
        100_000_000,
        low_inclusive=True,
        integer=True,
    )
    max_steps: int = param_field(
        20_000,
        "",
        "",
        "mcmc: the longest run sampled until converged; from 1 to 1e8 (as --steps; the sampler "
        "itself asks for at least one check, 100 steps)",
        1,
        100_000_000,
        low_inclusive=True,
        integer=True,
    )
    seed: int = param_field(
        0,
        "",
        "",
        "mcmc: seed of the random numbers; from 0 to 1e9 (within a 32-bit seed)",
        0,
        1_000_000_000,
        low_inclusive=True,
        integer=True,
    )
    piezo_velocity: float = param_field(
        400e-9,
        "m/s",
        "v_p",
        "piezo velocity of a measured retract; positive (the piezo moves: the time is the "
        "travel over v_p) and at most 1 mm/s, the simulator's bound "
        "(tapgrowth.params.Experiment)",
        0.0,
        1e-3,
    )
    t0: float = param_field(
        0.0,
        "s",
        "t_0",
        "start of the growth on the retract; from 0 (the start of the segment) to 1e6 s "
        "(some ten days, longer than any curve)",
        0.0,
        1e6,
        low_inclusive=True,
    )
    chunk_size: int = param_field(
        1,
        "",
        "",
        "curves per task; from 1 to 1e6 (more curves than a 1024 x 1024 map)",
        1,
        1_000_000,
        low_inclusive=True,
        integer=True,
    )
    workers: int = param_field(
        1,
        "",
        "",
        "local workers; from 0 (one per core) to 4096 (more cores than any one machine)",
        0,
        4096,
        low_inclusive=True,
        integer=True,
    )
    equilibrium_modulus: float = param_field(
        0.0,
        "Pa",
        "G_e",
        "equilibrium modulus of a relaxation spectrum; from 0 (a fluid) to 1e13 Pa (ten "
        "times diamond's Young's modulus, 1.1 TPa)",
        0.0,
        1e13,
        low_inclusive=True,
    )
    glassy_compliance: float = param_field(
        0.0,
        "1/Pa",
        "J_g",
        "glassy compliance of a creep spectrum; from 0 to 1 1/Pa (a modulus of 1 Pa, softer "
        "than any gel)",
        0.0,
        1.0,
        low_inclusive=True,
    )

    def __post_init__(self) -> None:
        from tapgrowth.params import validate_fields

        validate_fields(self)


#: ``{name: field}`` of :class:`CommandSettings`
SETTINGS: dict[str, dataclasses.Field[Any]] = {
    f.name: f for f in dataclasses.fields(CommandSettings)
}


def given(values: Mapping[str, Any], names: Iterable[str]) -> dict[str, Any]:
    """The entries of ``values`` named in ``names`` that the user gave (not None)."""
    return {k: values[k] for k in names if values.get(k) is not None}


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
