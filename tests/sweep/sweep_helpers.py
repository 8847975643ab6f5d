"""Toy model adapters for the sweep tests: fast, exact, countable.

Imported as ``sweep_helpers`` (pytest puts this directory on sys.path); configs name them as
``model = "sweep_helpers:TOY"``.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from typing import Any

from tapgrowth.sweep import ModelAdapter, QuantitySpec

CALLS: list[dict[str, float]] = []


def toy_run(params: Mapping[str, float], options: Mapping[str, Any]) -> dict[str, Any]:
    """y = a*b + offset; fails for a < 0; records every call in CALLS."""
    CALLS.append(dict(params))
    a, b = params.get("a", 1.0), params.get("b", 1.0)
    if a < 0:
        raise ValueError(f"a = {a!r} m is negative")
    delay = float(options.get("sleep", 0.0))
    if delay:
        time.sleep(delay)
    if options.get("die_at") is not None and a == options["die_at"]:
        os._exit(3)  # a worker process dies
    return {"y": a * b + params.get("offset", 0.0), "big": a > b, "n": round(a * 1e9)}


def toy_check_options(options: Mapping[str, Any]) -> None:
    for k in options:
        if k not in ("sleep", "die_at"):
            raise ValueError(f"options.{k}: the toy model takes no option {k!r}")


TOY = ModelAdapter(
    name="toy",
    title="toy product model",
    parameters={"a": "m", "b": "m", "offset": "m**2"},
    quantities={
        "y": QuantitySpec("m**2", "float", "a times b"),
        "big": QuantitySpec("", "bool", "a > b"),
        "n": QuantitySpec("", "int", "a in nm"),
    },
    run=toy_run,
    check_options=toy_check_options,
)
