"""The Sweep page: open a sweep result (``.nc`` upload, or ``.nc``/``.zarr`` under
``--data-dir``) and map any quantity over two of its axes with the collapse boundary
(:func:`tapgrowth.plotting.sweep.plot_sweep_map`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tapgrowth.app.files import (
    AppConfig,
    UploadStore,
    list_data_files,
    relative_paths,
    resolve_data_file,
)
from tapgrowth.app.tasks import error_html, error_text, figure_png
from tapgrowth.errors import DataError

__all__ = ["SweepPage", "open_sweep", "sweep_figure"]

SUFFIXES = (".nc", ".nc4", ".h5", ".zarr")


def open_sweep(path: Path, name: str) -> Any:
    """The sweep Dataset of ``path`` (:func:`tapgrowth.sweep.dataset.open_dataset`);
    :class:`DataError` naming ``name`` when it is not one."""
    from tapgrowth.sweep.dataset import open_dataset

    try:
        ds = open_dataset(path)
    except (ValueError, OSError, KeyError, ImportError) as exc:
        msg = str(exc).replace(str(path), name) or type(exc).__name__
        raise DataError(msg if name in msg else f"{name}: {msg}") from None
    if not ds.dims:
        raise DataError(f"{name}: not a sweep result (no axes)")
    return ds


def sweep_figure(ds: Any, quantity: str, x: str | None, y: str | None) -> Any:
    """The map of ``quantity`` over ``x``/``y`` (other axes at their first value) with the
    0.5 contour of ``collapsed`` when the sweep has it."""
    from tapgrowth.plotting import pyplot
    from tapgrowth.plotting.sweep import plot_sweep_map

    dims = [str(d) for d in ds[quantity].dims]
    at = {d: float(ds[d].values[0]) for d in dims if d not in (x, y) and ds.sizes[d] > 1}
    fig, ax = pyplot().subplots(figsize=(6.4, 4.8))
    boundary = "collapsed" if "collapsed" in ds and quantity != "collapsed" else None
    plot_sweep_map(ds, quantity, x, y, at=at, ax=ax, boundary=boundary)
    fig.tight_layout()
    return fig


def _sweep_entries(data_dir: Path | None) -> list[str]:
    if data_dir is None:
        return []
    files = [f for f in list_data_files(data_dir) if f.endswith(SUFFIXES)]
    root = Path(data_dir).resolve()
    stores = []
    for p in sorted(root.rglob("*.zarr")):
        if p.is_dir() and not p.is_symlink() and p.resolve().is_relative_to(root):
            stores.append(p.relative_to(root).as_posix())
    return sorted({*files, *stores})


def _resolve_entry(data_dir: Path | None, rel: str) -> Path:
    """A ``.zarr`` directory or a file under the data directory (same rules as files)."""
    if data_dir is not None and rel.endswith(".zarr"):
        root = Path(data_dir).resolve()
        target = (root / rel).resolve()
        if Path(rel).is_absolute() or not target.is_relative_to(root):
            raise DataError(f"{rel}: outside the data directory")
        if not target.is_dir():
            raise DataError(f"{rel}: no such zarr store in the data directory")
        return target
    return resolve_data_file(data_dir, rel)


def _info(text: str) -> str:
    import html

    return f'<div id="sweep-info">{html.escape(text)}</div>'


class SweepPage:
    """Widgets and wiring of the Sweep page."""

    def __init__(self, config: AppConfig) -> None:
        from tapgrowth.app import require_panel

        pn: Any = require_panel()

        self.pn = pn
        self.config = config
        self.uploads = UploadStore(config.max_upload)
        self.ds: Any = None
        self.upload = pn.widgets.FileInput(label="sweep .nc", accept=".nc,.nc4,.h5")
        self.upload.param.watch(self._uploaded, "value")
        entries = _sweep_entries(config.data_dir)
        self.entries = pn.widgets.Select(
            label="sweep under --data-dir",
            options=entries,
            value=None,
            disabled=not entries,
            css_classes=["tg-sweep-files"],
        )
        self.open_button = pn.widgets.Button(
            label="Open", disabled=not entries, css_classes=["tg-sweep-open"]
        )
        self.open_button.on_click(self._open_entry)
        self.quantity = pn.widgets.Select(label="quantity", options=[])
        self.x = pn.widgets.Select(label="x axis", options=[])
        self.y = pn.widgets.Select(label="y axis", options=[])
        for w in (self.quantity, self.x, self.y):
            w.param.watch(self._draw, "value")
        self.message = pn.pane.HTML("", visible=False)
        self.info = pn.pane.HTML(_info("Open a sweep result (tapgrowth sweep ... --out FILE)."))
        self.plot = pn.pane.PNG(None, width=640, css_classes=["tg-sweep-plot"])
        self._quiet = False
        self.view = pn.Row(
            pn.Column(
                self.upload,
                self.entries,
                self.open_button,
                self.quantity,
                self.x,
                self.y,
                width=340,
            ),
            pn.Column(self.message, self.info, self.plot),
        )

    def _uploaded(self, event: Any) -> None:
        if event.new is None:  # b"" is an (empty) upload: said so
            return
        try:
            path = self.uploads.save(self.upload.filename or "sweep.nc", event.new)
            self.show(open_sweep(path, path.name), path.name)
        except DataError as exc:
            self._error(exc)

    def _open_entry(self, *_: Any) -> None:
        try:
            rel = self.entries.value or ""
            self.show(open_sweep(_resolve_entry(self.config.data_dir, rel), rel), rel)
        except DataError as exc:
            self._error(exc)

    def show(self, ds: Any, name: str) -> None:
        """Show a sweep Dataset: its quantities and axes, the first quantity's map."""
        self.message.visible = False
        self.ds = ds
        dims = [str(d) for d in ds.dims]
        names = [str(k) for k, v in ds.data_vars.items() if v.dtype.kind in "fbiu" and v.ndim]
        self.info.object = _info(f"{name}: axes " + ", ".join(f"{d} ({ds.sizes[d]})" for d in dims))
        self._quiet = True
        try:
            self.quantity.options = names
            self.quantity.value = "min_amplitude" if "min_amplitude" in names else names[0]
            self.x.options = dims
            self.x.value = dims[0]
            self.y.options = [None, *dims[1:], *dims[:1]] if len(dims) > 1 else [None]
            self.y.value = dims[1] if len(dims) > 1 else None
        finally:
            self._quiet = False
        self._draw()

    def _draw(self, *_: Any) -> None:
        if self._quiet or self.ds is None or self.quantity.value is None:
            return
        try:
            fig = sweep_figure(self.ds, self.quantity.value, self.x.value, self.y.value)
        except (ValueError, KeyError) as exc:
            self._error(exc)
            return
        self.message.visible = False
        self.plot.object = figure_png(fig)

    def _error(self, exc: BaseException) -> None:
        text = relative_paths(error_text(exc), self.config.data_dir, self.uploads.directory)
        self.message.object = error_html(f"error: {text}", "sweep-error")
        self.message.visible = True
