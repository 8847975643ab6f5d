"""Sweep configuration files (TOML): the model, its options, fixed parameters and the axes.

::

    title = "collapse boundary"          # optional
    model = "kv"                         # map | kv | linear | dynamics | module:attribute

    [options]                            # model options (tapgrowth.growth.simulate keywords)
    static_force = "rectangular"

    [fixed]                              # parameters held constant, with units
    piezo_velocity = "400nm/s"
    relaxation_time = "143us"

    [axes]                               # one grid axis per key, in this order
    free_amplitude = {start = "8nm", stop = "30nm", num = 12}        # linspace, both ends
    j0_fext = {start = "5nm", stop = "50nm", num = 10, log = true}   # geometric spacing
    cutoff_distance = ["2nm", "3nm", 4e-9]                          # a list (bare = SI)
    # or {start = "1nm", stop = "5nm", step = "0.5nm"}                (stop included)

Values are read by :func:`tapgrowth.units.parse_quantity` in the SI unit of the parameter
(declared by the model adapter).  Every error is a :class:`ConfigError` (a TapgrowthError and
a ValueError) whose one-line message names the file and the key.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tapgrowth.fileio import file_sha256
from tapgrowth.sweep.models import ConfigError, ModelAdapter, get_adapter
from tapgrowth.units import UnitError, parse_quantity

__all__ = ["Axis", "ConfigError", "SweepConfig", "load_config", "parse_config"]

_TOP_KEYS = {"title", "model", "options", "fixed", "axes"}
_RANGE_KEYS = {"start", "stop", "num", "step", "log"}
MAX_POINTS = 50_000_000


@dataclass(frozen=True)
class Axis:
    """One grid axis: a parameter name, its SI unit and its values (SI floats)."""

    name: str
    unit: str
    values: tuple[float, ...]

    def __len__(self) -> int:
        return len(self.values)


@dataclass(frozen=True)
class SweepConfig:
    """A parsed sweep config.  Everything in SI; ``text`` is the TOML as written.

    ``config_hash`` identifies what is computed (model, options, fixed values, axis values,
    and the content of every file an option names), not how the file is formatted:
    reordering keys of [fixed] or writing ``"10nm"`` as ``1e-8`` keeps the hash; changing any
    value, the model, an option, the axis order or a byte of a spectrum file it reads changes
    it (so a resumed sweep never mixes points computed from two versions of a file).
    """

    model: str
    options: Mapping[str, Any]
    fixed: Mapping[str, float]
    axes: tuple[Axis, ...]
    title: str = ""
    text: str = ""
    source: str = field(default="<string>", compare=False)
    files: Mapping[str, str] = field(default_factory=dict)
    """Option name -> SHA-256 (hex) of the file it names (the adapter's ``file_options``),
    read when the config was parsed; empty if it names none."""

    @property
    def adapter(self) -> ModelAdapter:
        """The model adapter named by ``model``."""
        return get_adapter(self.model)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def canonical(self) -> dict[str, Any]:
        """The content the hash is computed from (JSON-serialisable, floats exact).  The
        ``files`` entry appears only for a config that names files, so that the hash of every
        other config is what it was before file contents were hashed."""
        out: dict[str, Any] = {
            "model": self.model,
            "options": dict(sorted(self.options.items())),
            "fixed": {k: repr(float(v)) for k, v in sorted(self.fixed.items())},
            "axes": [[a.name, [repr(float(v)) for v in a.values]] for a in self.axes],
        }
        if self.files:
            out["files"] = dict(sorted(self.files.items()))
        return out

    @property
    def config_hash(self) -> str:
        text = json.dumps(self.canonical(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


def load_config(path: str | Path) -> SweepConfig:
    """Read and check a sweep config file (see the module docstring for the format)."""
    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{p}: is a directory, not a TOML config")
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{p}: no such file") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{p}: not a text file") from None
    return parse_config(text, source=str(p))


def parse_config(text: str, *, source: str = "<string>") -> SweepConfig:
    """Parse and check the TOML ``text`` of a sweep config."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML ({exc})") from None

    def err(msg: str) -> ConfigError:
        return ConfigError(f"{source}: {msg}")

    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise err(f"unknown key {unknown[0]!r} (allowed: {sorted(_TOP_KEYS)})")
    model = data.get("model")
    if not isinstance(model, str) or not model:
        raise err('model: missing or not a string (e.g. model = "kv")')
    try:
        adapter = get_adapter(model)
    except ValueError as exc:
        raise err(str(exc)) from None
    title = data.get("title", "")
    if not isinstance(title, str):
        raise err("title: must be a string")

    options = data.get("options", {})
    if not isinstance(options, dict):
        raise err("options: must be a table")
    for k, v in options.items():
        if isinstance(v, dict | list):
            raise err(f"options.{k}: must be a string, number or boolean")
    try:
        adapter.check_options(options)
    except ValueError as exc:
        msg = str(exc)
        raise err(msg if msg.startswith(("options.", "options:")) else f"options: {msg}") from None
    files = {
        k: _file_digest(options[k], f"options.{k}", err)
        for k in adapter.file_options
        if k in options
    }

    fixed_raw = data.get("fixed", {})
    if not isinstance(fixed_raw, dict):
        raise err("fixed: must be a table")
    units = adapter.parameters
    fixed: dict[str, float] = {}
    for k, v in fixed_raw.items():
        key = f"fixed.{k}"
        if k not in units:
            raise err(f"{key}: model {model!r} has no parameter {k!r}{_suggest(k, units)}")
        fixed[k] = _value(v, units[k], key, err)

    axes_raw = data.get("axes")
    if not isinstance(axes_raw, dict) or not axes_raw:
        raise err(
            'axes: missing or empty; give at least one axis, e.g. free_amplitude = ["8nm", "10nm"]'
        )
    axes: list[Axis] = []
    for k, v in axes_raw.items():
        key = f"axes.{k}"
        if k not in units:
            raise err(f"{key}: model {model!r} has no parameter {k!r}{_suggest(k, units)}")
        if k in fixed:
            raise err(f"{key}: also given in [fixed]; a parameter is either fixed or an axis")
        values = _axis_values(v, units[k], key, err)
        axes.append(Axis(k, units[k], values))

    size = math.prod(len(a) for a in axes)
    if size > MAX_POINTS:
        raise err(f"axes: {size} points, more than {MAX_POINTS}")
    try:
        adapter.check_fixed(fixed, options)
    except ValueError as exc:
        raise err(f"fixed: {exc}") from None
    return SweepConfig(
        model=model,
        options=dict(options),
        fixed=fixed,
        axes=tuple(axes),
        title=title,
        text=text,
        source=source,
        files=files,
    )


def _file_digest(path: Any, key: str, err: Any) -> str:
    """SHA-256 (hex) of the bytes of the file ``path`` (relative: to the working directory)."""
    if not isinstance(path, str):
        raise err(f"{key} = {path!r}: must be a file name")
    try:
        return file_sha256(path)
    except OSError as exc:
        raise err(f"{key}: cannot read {path!r} ({exc.strerror or exc})") from None


def _suggest(name: str, choices: Mapping[str, str]) -> str:
    import difflib

    close = difflib.get_close_matches(name, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _value(v: Any, unit: str, key: str, err: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float | str):
        raise err(f"{key} = {v!r}: must be a number or a string with a unit")
    try:
        return parse_quantity(v, unit, name=key)
    except UnitError as exc:
        raise err(str(exc)) from None


def _axis_values(v: Any, unit: str, key: str, err: Any) -> tuple[float, ...]:
    if isinstance(v, list):
        if not v:
            raise err(f"{key}: empty list")
        values = [_value(x, unit, f"{key}[{i}]", err) for i, x in enumerate(v)]
    elif isinstance(v, dict):
        values = _range_values(v, unit, key, err)
    else:
        raise err(
            f"{key} = {v!r}: an axis is a list or a range table "
            "{start, stop, num} / {start, stop, step}; a single value belongs in [fixed]"
        )
    if len(set(values)) != len(values):
        raise err(f"{key}: duplicate values")
    return tuple(values)


def _range_values(v: dict[str, Any], unit: str, key: str, err: Any) -> list[float]:
    unknown = sorted(set(v) - _RANGE_KEYS)
    if unknown:
        raise err(f"{key}.{unknown[0]}: unknown range key (allowed: start, stop, num, step, log)")
    for k in ("start", "stop"):
        if k not in v:
            raise err(f"{key}: range needs {k!r}")
    start = _value(v["start"], unit, f"{key}.start", err)
    stop = _value(v["stop"], unit, f"{key}.stop", err)
    log = v.get("log", False)
    if not isinstance(log, bool):
        raise err(f"{key}.log = {log!r}: must be true or false")
    if ("num" in v) == ("step" in v):
        raise err(f"{key}: give exactly one of num and step")
    if "num" in v:
        num = v["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise err(f"{key}.num = {num!r}: must be an integer >= 1")
        if num > 1 and start == stop:
            raise err(f"{key}: start = stop with num = {num}")
        if log:
            if start <= 0 or stop <= 0:
                raise err(f"{key}: a log range needs start > 0 and stop > 0")
            arr = np.geomspace(start, stop, num)
        else:
            arr = np.linspace(start, stop, num)
        return [float(x) for x in arr]
    if log:
        raise err(f"{key}: log = true needs num, not step")
    step = _value(v["step"], unit, f"{key}.step", err)
    if step == 0 or (stop - start) * step < 0:
        raise err(f"{key}.step = {step!r}: must be nonzero and go from start towards stop")
    n = math.floor((stop - start) / step * (1 + 1e-12) + 1e-9) + 1
    if n > MAX_POINTS:
        raise err(f"{key}: {n} values, more than {MAX_POINTS}")
    return [float(start + i * step) for i in range(n)]
