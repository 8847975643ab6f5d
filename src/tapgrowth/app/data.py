"""The "Your data" page: open an instrument file (upload or under ``--data-dir``), list its
curves and segments, plot a curve with the growth-rate finder's window, fit it with the models
of ``tapgrowth fit`` and export the fit as ``tapgrowth fit --out`` would; a force-volume map
shows a fitted quantity per pixel, a click opens that pixel's curve.

Layout and wiring only: reading is :func:`tapgrowth.io.load`, the rate
:func:`tapgrowth.analysis.rates.growth_rate`, the fit
:func:`tapgrowth.analysis.fitting.fit_curve`, the map :func:`tapgrowth.analysis.batch.run_batch`
and :func:`~tapgrowth.analysis.batch.map_dataset`, the figures :mod:`tapgrowth.plotting.curves`.
"""

from __future__ import annotations

import importlib
import io
import math
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tapgrowth.app.files import (
    AppConfig,
    UploadStore,
    list_data_files,
    relative_paths,
    resolve_data_file,
)
from tapgrowth.app.schema import fit_models, fit_parameter_docs, fit_parameters
from tapgrowth.app.tasks import Cancelled, Task, error_html, error_text, figure_png, html_table
from tapgrowth.errors import DataError, ParameterError

__all__ = [
    "DataPage",
    "FitRequest",
    "OpenedFile",
    "fit_export_zip",
    "fit_parameter_rows",
    "format_rows",
    "open_file",
    "parse_value",
    "rate_rows",
    "segment_rows",
]


@dataclass
class OpenedFile:
    """A file opened by the page: its curves (every pixel of a map), and for a force-volume
    map its path and shape."""

    path: Path
    name: str
    curves: Any
    format: str
    shape: tuple[int, int] | None = None
    sensitivity: float | None = None
    invert: bool | None = None
    deflection_sensitivity: float | None = None
    spring_constant: float | None = None


def open_file(
    path: Path,
    name: str,
    sensitivity: float | None = None,
    invert: bool | None = None,
    deflection_sensitivity: float | None = None,
    spring_constant: float | None = None,
) -> OpenedFile:
    """Read ``path`` (shown as ``name``) with the reader :func:`tapgrowth.io.load` picks; a
    force-volume map (any format :func:`tapgrowth.io.open_map` opens) records its shape.
    ``deflection_sensitivity`` [m/V] and ``spring_constant`` [N/m] replace the file's
    (:meth:`~tapgrowth.io.curves.Curve.with_calibration`).

    Raises :class:`DataError` naming ``name`` when it cannot be read."""
    from tapgrowth.io import detect_format, load, open_map

    try:
        fmt = detect_format(path)
        cs = load(path, sensitivity=sensitivity, invert=invert).with_calibration(
            deflection_sensitivity=deflection_sensitivity, spring_constant=spring_constant
        )
        shape: tuple[int, int] | None = None
        fmap = open_map(path, sensitivity=sensitivity, invert=invert)
        if fmap is not None:
            try:
                shape = (int(fmap.shape[0]), int(fmap.shape[1]))
            finally:
                fmap.close()
    except (ValueError, OSError, KeyError, ImportError) as exc:
        msg = str(exc).replace(str(path), name) or type(exc).__name__
        raise DataError(msg if name in msg else f"{name}: {msg}") from None
    return OpenedFile(
        path, name, cs, fmt, shape, sensitivity, invert, deflection_sensitivity, spring_constant
    )


def checked_input(text: str, cls: type, field_name: str, flag: str) -> float | None:
    """A text box's value (blank: None) read and checked against the range of field
    ``field_name`` of parameter class ``cls``, as the command line checks ``flag``."""
    import dataclasses

    from tapgrowth.cli.common import check_value

    if not text or not text.strip():
        return None
    f = next(x for x in dataclasses.fields(cls) if x.name == field_name)
    return float(check_value(f, text.strip(), flag))


def parse_value(text: str, unit: str, name: str) -> float | None:
    """A text box's value with units (``30nm``; blank: None), as the command line parses
    ``--name 30nm``."""
    from tapgrowth.units import UnitError, parse_quantity

    if not text or not text.strip():
        return None
    try:
        return parse_quantity(text.strip(), unit.replace("^", "**") or "1", name=name)
    except UnitError as exc:
        raise ParameterError(str(exc)) from None


def format_rows() -> list[dict[str, Any]]:
    """The readers of the io registry (:func:`tapgrowth.io.registry.formats_table`): format,
    what it is, suffixes, extra and whether it is installed."""
    from tapgrowth.io.registry import formats_table, suffix_text

    return [
        {
            "format": r["name"],
            "what": r["title"],
            "suffixes": suffix_text(r["suffixes"]),
            "extra": r["extra"] or "",
            "installed": "yes" if r["installed"] else f"no: pip install 'tapgrowth[{r['extra']}]'",
        }
        for r in formats_table()
    ]


def segment_rows(curve: Any) -> list[dict[str, Any]]:
    """One row per segment: kind, points, piezo range (a dwell, pause or modulation: its
    duration, the piezo held), amplitude range, channels."""
    from tapgrowth.units import format_si

    rows = []
    u = curve.amplitude_unit
    for s in curve.segments:
        amin, amax = float(s.amplitude.min()), float(s.amplitude.max())
        rows.append(
            {
                "segment": s.kind,
                "points": s.n_points,
                "piezo": (
                    f"{format_si(float(s.piezo[0]), 'm')} → {format_si(float(s.piezo[-1]), 'm')}"
                    if s.is_sweep
                    else f"held {format_si(float(s.duration or 0.0), 's')}"
                    + (f" ({s.metadata['jpk.type']})" if s.metadata.get("jpk.type") else "")
                ),
                "amplitude": (
                    f"{format_si(amin, 'm')} … {format_si(amax, 'm')}"
                    if u == "m"
                    else f"{amin:.4g} … {amax:.4g} {u}"
                ),
                "channels": ", ".join(f"{k} [{v}]" for k, v in s.channels().items()),
            }
        )
    return rows


def rate_rows(rate: Any) -> list[dict[str, Any]]:
    """The growth-rate finder's result as rows (quantity, value); its reason when there is no
    growth event."""
    from tapgrowth.units import format_si

    if not rate.ok:
        return [
            {"quantity": "status", "value": rate.status},
            {"quantity": "reason", "value": rate.reason},
        ]
    u = rate.amplitude_unit
    items = [
        ("status", rate.status, ""),
        ("rate −dA/dt", rate.rate, f"{u}/s"),
        ("± (stderr)", rate.rate_stderr, f"{u}/s"),
        ("initial rate (parabola)", rate.initial_rate, f"{u}/s"),
        ("dh/dt = rate + v_p", rate.height_rate, "m/s"),
        ("window start (travel)", rate.window_start, "m"),
        ("window end (travel)", rate.window_end, "m"),
        ("points in the window", rate.n_window, ""),
        ("onset time", rate.onset_time, "s"),
        ("piezo velocity", rate.piezo_velocity, "m/s"),
    ]
    rows = []
    for label, v, unit in items:
        if isinstance(v, float) and not math.isfinite(v):
            text = "–"  # undefined (as in the summary table), never "nan"
        elif isinstance(v, float):
            text = format_si(v, unit) if unit else f"{v:.4g}"
        else:
            text = str(v)
        rows.append({"quantity": label, "value": text, "_value": v})
    if rate.note:
        rows.append({"quantity": "note", "value": rate.note})
    return rows


def fit_parameter_rows(res: Any) -> list[dict[str, Any]]:
    """Rows of the fitted parameters: value ± σ with unit, whether fixed; raw SI values in
    ``_value`` / ``_stderr``."""
    rows = []
    for name, p in res.parameters.items():
        se = p["stderr"]
        rows.append(
            {
                "parameter": name,
                "value": f"{p['value']:.6g}",
                "_value": repr(float(p["value"])),
                "stderr": "fixed" if not p["vary"] else ("–" if se is None else f"{se:.3g}"),
                "_stderr": "" if se is None else repr(float(se)),
                "unit": p.get("unit", fit_parameters(res.model).get(name, "")),
            }
        )
    return rows


def fit_export_zip(res: Any) -> bytes:
    """``fit.csv``, ``fit.json`` and ``fit.png`` — what ``tapgrowth fit --out DIR`` writes
    (:func:`tapgrowth.analysis.outputs.write_fit_outputs`) — in a zip, rendered in a temporary
    directory that is removed."""
    from tapgrowth.analysis.outputs import write_fit_outputs
    from tapgrowth.cli.common import dump_json

    buf = io.BytesIO()
    with tempfile.TemporaryDirectory(prefix="tapgrowth-fit-") as tmp:
        paths = write_fit_outputs(Path(tmp) / "fit", res, dump_json(res.to_json_dict()) + "\n")
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            for p in paths:
                zf.write(p, p.name)
    return buf.getvalue()


@dataclass
class FitRequest:
    """A fit as the page's widgets ask for it (SI; None: from the file's metadata)."""

    model: str = "a11"
    free_amplitude: float | None = None
    piezo_velocity: float | None = None
    t0: float | str = "auto"
    fix: dict[str, float] | None = None

    def options(self) -> dict[str, Any]:
        """Keyword arguments of :func:`~tapgrowth.analysis.fitting.fit_curve`."""
        return {
            "free_amplitude": self.free_amplitude,
            "piezo_velocity": self.piezo_velocity,
            "t0": self.t0,
            "fix": dict(self.fix or {}),
        }


# ---------------------------------------------------------------- the page


def _info(text: str) -> str:
    import html

    return f'<div id="data-info">{html.escape(text)}</div>'


class DataPage:
    """Widgets and wiring of the "Your data" page (``page.view`` is the layout)."""

    def __init__(self, config: AppConfig) -> None:
        from tapgrowth.app import require_panel

        pn: Any = require_panel()

        self.pn = pn
        self.config = config
        self.uploads = UploadStore(config.max_upload)
        self.opened: OpenedFile | None = None
        self.curve: Any = None
        self.fit_result: Any = None
        self.map_rows: list[dict[str, Any]] = []
        self.task: Task | None = None

        self.upload = pn.widgets.FileInput(label="upload", css_classes=["tg-upload"])
        self.upload.param.watch(self._uploaded, "value")
        files = list_data_files(config.data_dir)
        self.data_files = pn.widgets.Select(
            label="file under --data-dir" if config.data_dir else "no --data-dir given",
            options=files,
            value=None,
            disabled=not files,
            css_classes=["tg-data-files"],
        )
        self.open_button = pn.widgets.Button(
            label="Open", disabled=not files, css_classes=["tg-open"]
        )
        self.open_button.on_click(self._open_data_file)
        self.sensitivity = pn.widgets.TextInput(
            label="amplitude sensitivity (if the file lacks it), e.g. 12nm/V", value=""
        )
        self.invert = pn.widgets.Select(
            label="invert amplitude", options=["reader decides", "invert", "do not invert"]
        )
        self.deflection_sensitivity = pn.widgets.TextInput(
            label="deflection sensitivity, InvOLS (blank: the file's), e.g. 50nm/V", value=""
        )
        self.spring_constant = pn.widgets.TextInput(
            label="spring constant (blank: the file's), e.g. 0.1N/m", value=""
        )
        self.recalibrate = pn.widgets.Button(label="Apply calibration")
        self.recalibrate.on_click(self._reopen)
        self.message = pn.pane.HTML("", visible=False)
        self.info = pn.pane.HTML(_info("Upload a file or pick one under --data-dir."))
        self.curve_select = pn.widgets.Select(label="curve", options=[], css_classes=["tg-curve"])
        self.curve_select.param.watch(self._curve_changed, "value")
        self.segments = pn.pane.HTML("")
        self.curve_plot = pn.pane.PNG(None, width=620)
        self.rate = pn.pane.HTML("", css_classes=["tg-rate"])

        self.fit_model = pn.widgets.Select(
            label="fit model", options={v: k for k, v in fit_models().items()}, value="a11"
        )
        self.fit_model.param.watch(self._build_fix, "value")
        self.free_amplitude = pn.widgets.TextInput(label="A_f (blank: the file's)", value="")
        self.piezo_velocity = pn.widgets.TextInput(label="v_p (blank: the file's)", value="")
        self.t0 = pn.widgets.TextInput(label="t0 (auto or a time, e.g. 1.2ms)", value="auto")
        self.fix_box = pn.Column()
        self.fix_widgets: dict[str, tuple[Any, Any]] = {}
        self.fit_button = pn.widgets.Button(label="Fit", color="primary", css_classes=["tg-fit"])
        self.fit_button.on_click(self._fit)
        self.fit_status = pn.pane.Markdown("", css_classes=["tg-fit-status"])
        self.fit_plot = pn.pane.PNG(None, width=620)
        self.fit_table = pn.pane.HTML("", css_classes=["tg-fit-table"])
        self.fit_download = pn.widgets.FileDownload(
            callback=self._fit_zip,
            filename="fit.zip",
            label="Export fit (fit.csv, fit.json, fit.png)",
            disabled=True,
        )

        # force-volume map
        self.map_quantity = pn.widgets.Select(label="map of", options=[])
        self.map_quantity.param.watch(self._draw_map, "value")
        self.map_button = pn.widgets.Button(label="Fit every pixel", css_classes=["tg-map-fit"])
        self.map_button.on_click(self._fit_map)
        self.cancel = pn.widgets.Button(label="Cancel", color="warning", disabled=True)
        self.cancel.on_click(self._cancel)
        self.progress = pn.indicators.Progress(value=0, max=1, visible=False, width=300)
        self.map_pane = pn.pane.Bokeh(None, css_classes=["tg-map"])
        self.map_box = pn.Column(
            pn.pane.Markdown("### Force-volume map"),
            pn.Row(self.map_button, self.cancel, self.progress),
            self.map_quantity,
            self.map_pane,
            visible=False,
        )
        self._build_fix()
        self.formats = pn.Card(
            pn.pane.HTML(
                html_table(
                    format_rows(), ["format", "what", "suffixes", "extra", "installed"], "formats"
                )
            ),
            title="formats read (the format is recognised from the file's content)",
            collapsed=True,
        )
        self.view = pn.Row(
            pn.Column(
                pn.pane.Markdown("### File"),
                self.upload,
                self.data_files,
                self.open_button,
                self.sensitivity,
                self.invert,
                self.deflection_sensitivity,
                self.spring_constant,
                self.recalibrate,
                pn.pane.Markdown("### Fit"),
                self.fit_model,
                self.free_amplitude,
                self.piezo_velocity,
                self.t0,
                pn.pane.Markdown("fixed parameters (SI or with units)"),
                self.fix_box,
                self.fit_button,
                width=340,
            ),
            pn.Column(
                self.message,
                self.info,
                self.curve_select,
                self.segments,
                self.curve_plot,
                pn.pane.Markdown("### Growth rate (Fig. 4)"),
                self.rate,
                self.fit_status,
                self.fit_plot,
                self.fit_table,
                self.fit_download,
                self.map_box,
                self.formats,
            ),
        )

    # ------------------------------------------------------------ helpers

    def close(self) -> None:
        """Remove the session's uploads."""
        self.uploads.cleanup()

    def error(self, exc: BaseException | str) -> None:
        """Show a one-line message naming the problem (paths relative to --data-dir, uploads
        by their name: the server's folders are not the page's business)."""
        text = exc if isinstance(exc, str) else error_text(exc)
        text = relative_paths(text, self.config.data_dir, self.uploads.directory)
        self.message.object = error_html(f"error: {text}", "data-error")
        self.message.visible = True

    def _clear_error(self) -> None:
        self.message.visible = False

    def _calibration(self) -> tuple[float | None, bool | None]:
        sens = parse_value(self.sensitivity.value, "m/V", "--sensitivity")
        inv = {"reader decides": None, "invert": True, "do not invert": False}[self.invert.value]
        return sens, inv

    def _overrides(self) -> tuple[float | None, float | None]:
        """The deflection sensitivity [m/V] and spring constant [N/m] the user typed (None:
        the file's), checked as ``--deflection-sensitivity`` and ``--spring-constant``."""
        from tapgrowth.params import Calibration, Cantilever

        defl = checked_input(
            self.deflection_sensitivity.value,
            Calibration,
            "deflection_sensitivity",
            "--deflection-sensitivity",
        )
        k = checked_input(
            self.spring_constant.value, Cantilever, "spring_constant", "--spring-constant"
        )
        return defl, k

    def _build_fix(self, *_: Any) -> None:
        pn = self.pn
        self.fix_widgets = {}
        rows = []
        docs = fit_parameter_docs(self.fit_model.value)
        for name, unit in fit_parameters(self.fit_model.value).items():
            cb = pn.widgets.Checkbox(label=f"fix {name}", value=False, width=110)
            tx = pn.widgets.TextInput(
                placeholder=f"value [{unit or '1'}]", width=180, description=docs.get(name)
            )
            self.fix_widgets[name] = (cb, tx)
            rows.append(pn.Row(cb, tx))
        self.fix_box.objects = rows

    def fit_request(self) -> FitRequest:
        """The fit the widgets ask for (ParameterError naming a bad value)."""
        t0_text = self.t0.value.strip()
        t0: float | str = "auto"
        if t0_text.lower() != "auto":
            v = parse_value(t0_text, "s", "--t0")
            if v is None:
                raise ParameterError("--t0: give auto or a time")
            t0 = v
        fix = {}
        units = fit_parameters(self.fit_model.value)
        for name, (cb, tx) in self.fix_widgets.items():
            if cb.value:
                v = parse_value(tx.value, units[name], f"--fix {name}")
                if v is None:
                    raise ParameterError(f"--fix {name}: no value given")
                fix[name] = v
        return FitRequest(
            model=self.fit_model.value,
            free_amplitude=parse_value(self.free_amplitude.value, "m", "--free-amplitude"),
            piezo_velocity=parse_value(self.piezo_velocity.value, "m/s", "--piezo-velocity"),
            t0=t0,
            fix=fix,
        )

    # ------------------------------------------------------------ opening

    def _uploaded(self, event: Any) -> None:
        if event.new is None:  # b"" is an upload too: an empty file, said so
            return
        try:
            path = self.uploads.save(self.upload.filename or "upload", event.new)
        except DataError as exc:
            self.clear_file()
            self.error(exc)
            return
        self.open_path(path, Path(path).name)

    def _open_data_file(self, *_: Any) -> None:
        try:
            path = resolve_data_file(self.config.data_dir, self.data_files.value or "")
        except DataError as exc:
            self.error(exc)
            return
        self.open_path(path, self.data_files.value)

    def _reopen(self, *_: Any) -> None:
        if self.opened is not None:
            self.open_path(self.opened.path, self.opened.name)

    def open_path(self, path: Path, name: str) -> None:
        """Open a file (already checked to be an upload or under the data directory)."""
        try:
            sens, inv = self._calibration()
            opened = open_file(path, name, sens, inv, *self._overrides())
        except Exception as exc:  # bad file or input, or a reader bug: say so, keep serving
            self.clear_file()
            self.error(exc)
            return
        self._clear_error()
        self.clear_file()
        self.opened = opened
        cs = opened.curves
        kind = (
            f"force-volume map {opened.shape[0]} × {opened.shape[1]}"
            if opened.shape
            else opened.format
        )
        md = cs[0].metadata
        k = f"; spring constant {md.spring_constant:.4g} N/m" if md.spring_constant else ""
        k += f" ({md.sources['spring_constant']})" if k and "spring_constant" in md.sources else ""
        warn = "".join(f"; WARNING: {w}" for w in md.warnings)
        self.info.object = _info(f"{name}: {kind}, {len(cs)} curve(s){k}{warn}")
        labels = [c.label for c in cs]
        self.curve_select.options = labels
        self.map_box.visible = opened.shape is not None
        self.map_rows = []
        self.map_pane.object = None
        if labels:
            if self.curve_select.value == labels[0]:
                self._show_curve(labels[0])
            else:
                self.curve_select.value = labels[0]

    def clear_file(self) -> None:
        """Forget the open file: no curve, plot, rate, fit or map of it stays on the page
        (after a failed open the message stands alone)."""
        self.opened = None
        self.curve = None
        self.fit_result = None
        self.fit_download.disabled = True
        self.fit_plot.object = None
        self.fit_table.object = ""
        self.fit_status.object = ""
        self.info.object = _info("Upload a file or pick one under --data-dir.")
        self.curve_select.options = []
        self.segments.object = ""
        self.curve_plot.object = None
        self.rate.object = ""
        self.map_box.visible = False
        self.map_rows = []
        self.map_pane.object = None

    # ------------------------------------------------------------ one curve

    def _curve_changed(self, event: Any) -> None:
        if event.new is not None:
            self._show_curve(event.new)

    def _show_curve(self, label: str) -> None:
        from tapgrowth.analysis.rates import growth_rate
        from tapgrowth.plotting import pyplot
        from tapgrowth.plotting.curves import plot_measured_curve

        if self.opened is None:
            return
        curve = next((c for c in self.opened.curves if c.label == label), None)
        if curve is None:
            return
        self.curve = curve
        self.segments.object = html_table(
            segment_rows(curve), ["segment", "points", "piezo", "amplitude", "channels"], "segments"
        )
        try:
            rate = growth_rate(curve)
        except (ValueError, DataError) as exc:
            rate = None
            self.rate.object = f"<p>error: {error_text(exc)}</p>"
        else:
            self.rate.object = html_table(rate_rows(rate), ["quantity", "value"], "rate-table")
        fig, ax = pyplot().subplots(figsize=(6.4, 4.2))
        plot_measured_curve(curve, ax, rate=rate)
        ax.set_title(f"{self.opened.name} curve {curve.label}", fontsize=9)
        fig.tight_layout()
        self.curve_plot.object = figure_png(fig)

    async def _fit(self, *_: Any) -> None:
        from tapgrowth.analysis.fitting import fit_curve

        if self.curve is None:
            self.error("open a file first")
            return
        try:
            req = self.fit_request()
        except ParameterError as exc:
            self.error(exc)
            return
        curve = self.curve
        self.fit_button.disabled = True
        self.fit_status.object = f"fitting {req.model} …"
        try:
            res = await Task().run(lambda: fit_curve(curve, req.model, **req.options()))
        except Exception as exc:
            self.error(exc)
            self.fit_status.object = "fit failed"
            return
        finally:
            self.fit_button.disabled = False
        self._clear_error()
        self.show_fit(res)

    def show_fit(self, res: Any) -> None:
        """Show a fit: curve and residuals, parameters ± σ, correlations, reduced χ²."""
        from tapgrowth.plotting.curves import figure_fit
        from tapgrowth.units import format_si

        self.fit_result = res
        self.fit_download.disabled = False
        self.fit_status.object = (
            f"**{res.model} fit** of {res.n_points} points: reduced χ² = "
            f"<span id='reduced-chi2' data-value='{res.reduced_chi2!r}'>"
            f"{res.reduced_chi2:.4g}</span>, "
            f"t0 = {format_si(res.t0, 's')}, A_f = {format_si(res.free_amplitude, 'm')}, "
            f"v_p = {format_si(res.piezo_velocity, 'm/s')}"
            + ("" if res.success else f" — the minimiser says: {res.message}")
        )
        corr = [
            {"pair": k, "correlation": f"{v:+.3f}", "_correlation": v}
            for k, v in res.correlations.items()
        ]
        self.fit_table.object = html_table(
            fit_parameter_rows(res), ["parameter", "value", "stderr", "unit"], "fit-parameters"
        ) + (
            "<h4>correlations</h4>" + html_table(corr, ["pair", "correlation"], "fit-correlations")
            if corr
            else ""
        )
        self.fit_plot.object = figure_png(figure_fit(res))

    def _fit_zip(self) -> io.BytesIO:
        if self.fit_result is None:
            return io.BytesIO(b"")
        return io.BytesIO(fit_export_zip(self.fit_result))

    # ------------------------------------------------------------ maps

    def _cancel(self, *_: Any) -> None:
        if self.task is not None:
            self.task.cancel()

    async def _fit_map(self, *_: Any) -> None:
        from tapgrowth.analysis.batch import plan_batch, run_batch

        if self.opened is None or self.opened.shape is None:
            return
        try:
            req = self.fit_request()
        except ParameterError as exc:
            self.error(exc)
            return
        opened = self.opened
        task = Task()
        self.task = task

        class _Hook:
            def start(self, total: int, todo: int) -> None:
                task.report(total - todo, total)

            def advance(self, results: Any) -> None:
                task.report(task.done + len(results))

        def work() -> list[dict[str, Any]]:
            plan = plan_batch(
                [str(opened.path)],
                sensitivity=opened.sensitivity,
                invert=opened.invert,
                strict=True,
                deflection_sensitivity=opened.deflection_sensitivity,
                spring_constant=opened.spring_constant,
            )
            options = {"model": req.model, **req.options()}
            return run_batch(plan, "fit", options, progress=_Hook())

        def show(done: int, total: int) -> None:
            self.progress.max = max(total, 1)
            self.progress.value = min(done, self.progress.max)

        self.map_button.disabled = True
        self.cancel.disabled = False
        self.progress.visible = True
        try:
            rows = await task.run(work, show)
        except Cancelled:
            self.error("map fit cancelled")
            return
        except Exception as exc:
            self.error(exc)
            return
        finally:
            self.map_button.disabled = False
            self.cancel.disabled = True
            self.task = None
        self._clear_error()
        self.map_rows = rows
        self._map_model = req.model
        names = [*fit_parameters(req.model), "reduced_chi2"]
        self.map_quantity.options = names
        if self.map_quantity.value == names[0]:
            self._draw_map()
        else:
            self.map_quantity.value = names[0]

    def map_dataset(self) -> Any:
        """The Dataset over (y, x) of the last map fit."""
        from tapgrowth.analysis.batch import MapInfo, map_dataset

        assert self.opened is not None and self.opened.shape is not None
        return map_dataset(self.map_rows, MapInfo(self.opened.shape), "fit", self._map_model)

    def _draw_map(self, *_: Any) -> None:
        Tap: Any = importlib.import_module("bokeh.events").Tap
        ColorBar: Any = importlib.import_module("bokeh.models").ColorBar
        LinearColorMapper: Any = importlib.import_module("bokeh.models").LinearColorMapper
        figure: Any = importlib.import_module("bokeh.plotting").figure

        q = self.map_quantity.value
        if not self.map_rows or q is None or self.opened is None or self.opened.shape is None:
            return
        ds = self.map_dataset()
        ny, nx = self.opened.shape
        arr = ds[q].values
        unit = ds[q].attrs.get("units", "")
        finite = arr[arr == arr]
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        mapper = LinearColorMapper(palette="Viridis256", low=lo, high=hi if hi > lo else lo + 1)
        f = figure(
            width=420,
            height=380,
            x_range=(0, nx),
            y_range=(0, ny),
            title=f"{q} [{unit}] — click a pixel to open its curve",
            x_axis_label="ix",
            y_axis_label="iy",
            tools="tap,pan,wheel_zoom,reset",
        )
        f.image(image=[arr], x=0, y=0, dw=nx, dh=ny, color_mapper=mapper)
        f.add_layout(ColorBar(color_mapper=mapper), "right")

        def clicked(event: Any) -> None:
            iy, ix = math.floor(event.y), math.floor(event.x)
            self.open_pixel(iy, ix)

        f.on_event(Tap, clicked)
        self.map_pane.object = f

    def open_pixel(self, iy: int, ix: int) -> None:
        """Show the curve of pixel (iy, ix) of the open map."""
        from tapgrowth.io.forcevolume import pixel_label

        if self.opened is None or self.opened.shape is None:
            return
        ny, nx = self.opened.shape
        if 0 <= iy < ny and 0 <= ix < nx:
            self.curve_select.value = pixel_label(iy, ix)
