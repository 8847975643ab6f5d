"""Plotting: the only subpackage that imports matplotlib (lazily: importing it does not).

One convention for every plot (:mod:`~tapgrowth.plotting.growth`, ``curves``, ``dynamics``,
``sweep``, ``inference``, ``panels``, ``reproduce``)::

    plot_<thing>(result, ax=None, **kwargs) -> Axes

draws one result into ``ax`` (a new figure when None) and returns the Axes; ``kwargs`` go to
the matplotlib call that draws the data.  Multi-panel figures are ``figure_<thing>(...) ->
Figure``, composed of ``plot_*`` panels (the reproduce figures' panels are in
:mod:`~tapgrowth.plotting.panels`).  Results' ``.plot(ax=None)`` methods delegate here.

Every figure becomes bytes through one renderer, :func:`render_png` (one resolution,
:data:`DPI`; no metadata that changes between runs, so a figure renders to the same bytes
every time), and reaches disk through :func:`save_figure` (atomic, :mod:`tapgrowth.fileio`).
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

__all__ = ["DPI", "pyplot", "render", "render_png", "save_figure"]

#: resolution of every rendered figure [dots per inch]
DPI = 100

#: metadata keys matplotlib would fill with its version or the date, per format
_NO_METADATA: dict[str, dict[str, None]] = {
    "png": {"Software": None},
    "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
    "svg": {"Creator": None, "Date": None},
}


def pyplot() -> Any:
    """matplotlib.pyplot with a non-interactive backend when no display is set."""
    import os

    import matplotlib

    if not os.environ.get("DISPLAY") and matplotlib.get_backend().lower() != "agg":
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def render(fig: Any, fmt: str = "png", *, dpi: float = DPI, close: bool = True) -> bytes:
    """``fig`` as bytes of format ``fmt`` (png, pdf, svg...), deterministic; closes ``fig``."""
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format=fmt, dpi=dpi, metadata=_NO_METADATA.get(fmt))
    finally:
        if close:
            pyplot().close(fig)
    return buf.getvalue()


def render_png(fig: Any, *, dpi: float = DPI, close: bool = True) -> bytes:
    """``fig`` as PNG bytes at :data:`DPI`, without a software tag or date; closes ``fig``."""
    return render(fig, "png", dpi=dpi, close=close)


def save_figure(fig: Any, path: str | Path, *, dpi: float = DPI) -> Path:
    """Render ``fig`` (format from the suffix of ``path``, default PNG) and write it atomically."""
    from tapgrowth.fileio import atomic_write_bytes

    p = Path(path)
    return atomic_write_bytes(p, render(fig, p.suffix.lstrip(".").lower() or "png", dpi=dpi))
