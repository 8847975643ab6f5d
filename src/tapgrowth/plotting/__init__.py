"""Plotting: the only subpackage that imports matplotlib.  Every function takes a result and an
optional Axes and returns the Axes it drew on."""

from __future__ import annotations

from typing import Any


def pyplot() -> Any:
    """matplotlib.pyplot with a non-interactive backend when no display is set."""
    import os

    import matplotlib

    if not os.environ.get("DISPLAY") and matplotlib.get_backend().lower() != "agg":
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
