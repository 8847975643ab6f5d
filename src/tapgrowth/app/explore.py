"""The Explore page: a growth model, its options and parameters on sliders, the trajectory and
its summary; the equivalent ``tapgrowth simulate`` command; CSV/JSON of what is shown.

Layout and wiring only: the numbers come from :func:`tapgrowth.growth.simulate` and
:meth:`tapgrowth.growth.GrowthSummary.to_json_dict`, the choices and ranges from the
registries (:mod:`tapgrowth.app.schema`).
"""

from __future__ import annotations

import importlib
import io
import math
import shlex
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from tapgrowth.app.schema import OptionSpec, ParamSpec, model_options, param_specs
from tapgrowth.app.tasks import error_html, error_text
from tapgrowth.errors import ParameterError

__all__ = [
    "SLIDERS",
    "SUMMARY_ROWS",
    "ExplorePage",
    "ExploreState",
    "command_line",
    "export_csv",
    "export_json",
    "presets",
    "run_state",
    "summary_rows",
]

#: the parameters on sliders (flat names of GrowthParameters), in page order
SLIDERS: tuple[str, ...] = (
    "free_amplitude",
    "j0_fext",
    "relaxation_time",
    "cutoff_distance",
    "piezo_velocity",
    "duration",
)

#: summary rows: (key of GrowthSummary.to_json_dict, label, SI unit)
SUMMARY_ROWS: tuple[tuple[str, str, str], ...] = (
    ("min_amplitude_m", "minimum amplitude", "m"),
    ("time_of_min_s", "time of the minimum", "s"),
    ("initial_growth_rate_m_per_s", "initial growth rate dh/dt", "m/s"),
    ("slope_10_90_m_per_s", "10–90 % slope", "m/s"),
    ("recovery_time_s", "recovery time", "s"),
    ("collapsed", "collapsed", ""),
    ("collapse_time_s", "collapse time", "s"),
)


def presets() -> dict[str, dict[str, float]]:
    """The paper's parameter sets (:data:`tapgrowth.reproduce.PAPER_SETS`) by name."""
    from tapgrowth.reproduce import PAPER_SETS

    return {k: dict(v) for k, v in PAPER_SETS.items()}


@dataclass
class ExploreState:
    """What the Explore page asks for: a model, its options, SI parameter values (None: the
    default, e.g. the duration until recovery) and models overlaid with their default
    options."""

    model: str = "kv"
    options: dict[str, Any] = field(default_factory=dict)
    values: dict[str, float | None] = field(default_factory=dict)
    overlay: tuple[str, ...] = ()

    def models(self) -> list[str]:
        """The primary model, then the overlaid ones (each once)."""
        return [self.model, *[m for m in self.overlay if m != self.model]]


def _options_for(model: str, chosen: Mapping[str, Any]) -> dict[str, Any]:
    """The options of ``model`` among ``chosen`` (an overlaid model takes the primary
    model's value of an option both have, its own default otherwise)."""
    names = {o.name for o in model_options(model)}
    return {k: v for k, v in chosen.items() if k in names}


def run_state(state: ExploreState) -> dict[str, Any]:
    """``{model: GrowthResult}`` of the state (primary model first)."""
    from tapgrowth.growth import simulate
    from tapgrowth.params import GrowthParameters

    params = GrowthParameters.from_flat(**state.values)
    return {m: simulate(params, m, **_options_for(m, state.options)) for m in state.models()}


def _cli_flags() -> dict[str, Any]:
    """``{destination name: click Option}`` of ``tapgrowth simulate``."""
    from tapgrowth.cli.simulate import simulate

    return {p.name: p for p in simulate.params if p.name}


def _flag_for(name: str, flags: Mapping[str, Any]) -> Any:
    opt = flags.get(name) or flags.get(name.replace("_", ""))
    return opt


def command_line(state: ExploreState, specs: Mapping[str, ParamSpec] | None = None) -> str:
    """The ``tapgrowth simulate`` command that computes the primary model of ``state``.

    Parameters are written in their display unit (``--free-amplitude 12nm``), the text that
    :meth:`ParamSpec.to_si` parses; flags are the command's own (read from its click
    options).  An option the command has no flag for is noted after a ``#``."""
    specs = specs or param_specs(SLIDERS)
    flags = _cli_flags()
    words = ["tapgrowth", "simulate", "--model", state.model]
    missing = []
    defaults = {o.name: o.default for o in model_options(state.model)}
    for name, value in _options_for(state.model, state.options).items():
        opt = _flag_for(name, flags)
        if opt is None:
            if value != defaults.get(name):
                missing.append(f"{name}={value!r}")
            continue
        if isinstance(value, bool):
            if getattr(opt, "secondary_opts", None):
                words.append(opt.opts[0] if value else opt.secondary_opts[0])
            elif value:
                words.append(opt.opts[0])
            continue
        words += [opt.opts[0], str(value)]
    for name, value in state.values.items():
        if value is None:
            continue
        opt = _flag_for(name, flags)
        spec = specs.get(name)
        text = spec.text(spec.to_display(value)) if spec is not None else f"{value!r}"
        if opt is None:
            missing.append(f"{name}={text}")
            continue
        words += [opt.opts[0], text]
    line = shlex.join(words)
    if missing:
        line += "  # no flag for: " + ", ".join(missing)
    return line


def summary_rows(results: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One row per summary quantity: label, unit and ``{model: value}`` (SI, from
    :meth:`GrowthSummary.to_json_dict`; None where undefined)."""
    docs = {m: r.summary.to_json_dict() for m, r in results.items()}
    return [
        {"key": key, "label": label, "unit": unit, "values": {m: d[key] for m, d in docs.items()}}
        for key, label, unit in SUMMARY_ROWS
    ]


def _document(result: Any) -> dict[str, Any]:
    from tapgrowth.cli.simulate import parameters_json

    return {"parameters": parameters_json(result), "summary": result.summary.to_json_dict()}


def export_json(results: Mapping[str, Any]) -> str:
    """The ``tapgrowth simulate --json`` document of every model shown, as a JSON list."""
    from tapgrowth.cli.common import dump_json

    return dump_json([_document(r) for r in results.values()]) + "\n"


def export_csv(results: Mapping[str, Any]) -> str:
    """The trajectories shown, one CSV: a ``model`` column, then the columns of
    ``tapgrowth simulate --out``'s trajectory.csv (SI)."""
    import pandas as pd

    frames = []
    for m, r in results.items():
        df = r.to_dataframe()
        df.insert(0, "model", m)
        frames.append(df)
    buf = io.StringIO()
    pd.concat(frames, ignore_index=True).to_csv(buf, index=False, float_format="%.12g")
    return buf.getvalue()


def _fmt(value: Any, unit: str) -> str:
    from tapgrowth.units import format_si

    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    return format_si(float(value), unit) if unit else f"{value:.6g}"


def summary_html(results: Mapping[str, Any]) -> str:
    """The summary as an HTML table (each cell also carries the SI value in ``data-si``, the
    table the A_f it was computed with in ``data-free-amplitude``)."""
    import html

    models = list(results)
    head = "".join(f"<th>{html.escape(m)}</th>" for m in models)
    rows = []
    for row in summary_rows(results):
        cells = []
        for m in models:
            v = row["values"][m]
            si = "" if v is None else repr(v)
            cells.append(
                f'<td class="summary-value" data-model="{html.escape(m)}" '
                f'data-key="{row["key"]}" data-si="{si}">{html.escape(_fmt(v, row["unit"]))}</td>'
            )
        rows.append(f"<tr><th>{html.escape(row['label'])}</th>{''.join(cells)}</tr>")
    first = next(iter(results.values()))
    af = first.parameters.experiment.free_amplitude
    return (
        f'<table class="tg-summary" id="summary-table" data-free-amplitude="{af!r}">'
        f"<thead><tr><th></th>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"
    )


def nice_range(lo: float, hi: float, pad: float = 0.05) -> tuple[float, float]:
    """A plot range holding [lo, hi]: padded by ``pad`` of the span on each side, then
    widened outwards to multiples of a 1-2-5 step of about a fifth of the span, so that
    nearby data give the same range."""
    span = hi - lo
    if not span > 0:
        half = max(abs(lo) * pad, 1e-12)
        return lo - half, hi + half
    lo, hi = lo - pad * span, hi + pad * span
    raw = (hi - lo) / 5
    mag = 10 ** math.floor(math.log10(raw))
    step = next(k * mag for k in (1, 2, 5, 10) if k * mag >= raw)
    return math.floor(lo / step) * step, math.ceil(hi / step) * step


# ---------------------------------------------------------------- the page


def _option_widget(pn: Any, o: OptionSpec, value: Any) -> Any:
    name = o.name.replace("_", " ")
    if o.kind == "choice":
        return pn.widgets.Select(
            label=name, options=list(o.choices), value=value, description=o.doc or None
        )
    if o.kind == "bool":
        return pn.widgets.Checkbox(label=name, value=bool(value))
    return pn.widgets.IntInput(label=name, value=int(value), start=o.low, description=o.doc or None)


class ExplorePage:
    """The widgets, plots and wiring of the Explore page (``page.view`` is the layout)."""

    def __init__(self) -> None:
        from tapgrowth.app import require_panel

        pn: Any = require_panel()
        ColumnDataSource: Any = importlib.import_module("bokeh.models").ColumnDataSource
        Category10: Any = importlib.import_module("bokeh.palettes").Category10

        from tapgrowth.app.schema import growth_models

        self.pn = pn
        self.specs = param_specs(SLIDERS)
        self.models = growth_models()
        self.results: dict[str, Any] = {}
        self._quiet = False
        self._options: dict[str, Any] = {}
        self._option_widgets: dict[str, Any] = {}

        self.model = pn.widgets.RadioButtonGroup(
            label="model", options=list(self.models), value="kv", css_classes=["tg-model"]
        )
        self.model_title = pn.pane.Markdown("", css_classes=["tg-model-title"])
        self.options_box = pn.Column()
        self.sliders: dict[str, Any] = {}
        for name, spec in self.specs.items():
            start, end, step = spec.slider_bounds(
                None if spec.default is not None else self._default_duration()
            )
            value = (
                spec.to_display(spec.default)
                if spec.default is not None
                else spec.to_display(self._default_duration() / 2)
            )
            w = pn.widgets.EditableFloatSlider(
                label=spec.label,
                start=start,
                end=end,
                step=step,
                value=value,
                css_classes=[f"tg-slider-{name}"],
            )
            w.param.watch(self._changed, "value")
            self.sliders[name] = w
        self.auto_duration = pn.widgets.Checkbox(
            label="duration: until the amplitude is back at A_f (the default)", value=True
        )
        self.sliders["duration"].disabled = True
        self.auto_duration.param.watch(self._auto_duration_changed, "value")
        self.preset = pn.widgets.Select(
            label="preset", options=["(defaults)", *presets()], value="(defaults)"
        )
        self.preset.param.watch(self._apply_preset, "value")
        self.overlay = pn.widgets.CheckBoxGroup(
            label="overlay", options=list(self.models), value=[], inline=True
        )
        self.overlay.param.watch(self._changed, "value")
        self.model.param.watch(self._model_changed, "value")

        self.message = pn.pane.HTML("", visible=False)
        self.summary = pn.pane.HTML("", css_classes=["tg-summary-pane"])
        self.command = pn.widgets.TextAreaInput(
            label="equivalent command",
            value="",
            disabled=True,
            css_classes=["tg-command"],
            width=700,
            height=90,
        )
        self.copy = pn.widgets.Button(label="Copy as command")
        self.copy.js_on_click(
            args={"cmd": self.command}, code="navigator.clipboard.writeText(cmd.value)"
        )
        self.csv = pn.widgets.FileDownload(
            callback=self._csv_bytes, filename="tapgrowth-explore.csv", label="Download CSV"
        )
        self.json = pn.widgets.FileDownload(
            callback=self._json_bytes, filename="tapgrowth-explore.json", label="Download JSON"
        )

        palette = Category10[10]
        self.colors = {m: palette[i % 10] for i, m in enumerate(self.models)}
        self.sources = {
            m: ColumnDataSource({"t": [], "piezo": [], "amplitude": [], "height": [], "phi": []})
            for m in self.models
        }
        self.collapse_src = {
            m: ColumnDataSource({"t": [], "piezo": [], "amplitude": [], "height": [], "phi": []})
            for m in self.models
        }
        self.figures = self._figures()
        self._build_options("kv")
        self.view = pn.Row(
            pn.Column(
                self.preset,
                self.model,
                self.model_title,
                self.options_box,
                *[self.sliders[n] for n in SLIDERS if n != "duration"],
                self.auto_duration,
                self.sliders["duration"],
                pn.pane.Markdown("**overlay models** (default options)"),
                self.overlay,
                width=340,
            ),
            pn.Column(
                self.message,
                pn.pane.Bokeh(self.figures[0]),
                pn.Row(pn.pane.Bokeh(self.figures[1]), pn.pane.Bokeh(self.figures[2])),
                self.summary,
                self.command,
                pn.Row(self.copy, self.csv, self.json),
            ),
        )
        self.update()

    # ------------------------------------------------------------ construction helpers

    @staticmethod
    def _default_duration() -> float:
        from tapgrowth.params import GrowthParameters

        return GrowthParameters().experiment.max_duration()

    def _figures(self) -> list[Any]:
        figure: Any = importlib.import_module("bokeh.plotting").figure
        Range1d: Any = importlib.import_module("bokeh.models").Range1d

        # The ranges are set by the server with the data (_set_ranges): Bokeh's DataRange1d
        # would compute them in the browser and send each of the six back to the server,
        # a round trip per range after every redraw.
        def ranges() -> dict[str, Any]:
            return {"x_range": Range1d(0, 1), "y_range": Range1d(0, 1)}

        f_amp = figure(
            height=330,
            width=700,
            x_axis_label="piezo displacement [nm]",
            y_axis_label="amplitude [nm]",
            title="amplitude against piezo displacement",
            **ranges(),
        )
        f_h = figure(
            height=250,
            width=350,
            x_axis_label="time [ms]",
            y_axis_label="height [nm]",
            **ranges(),
        )
        f_phi = figure(
            height=250,
            width=350,
            x_axis_label="time [ms]",
            y_axis_label="residence fraction",
            **ranges(),
        )
        #: (figure, x column, y column) of each plot, for _set_ranges
        self._axes = [(f_amp, "piezo", "amplitude"), (f_h, "t", "height"), (f_phi, "t", "phi")]
        self.renderers: dict[str, list[Any]] = {}
        for m in self.models:
            src, col, c = self.sources[m], self.collapse_src[m], self.colors[m]
            self.renderers[m] = [
                f_amp.line("piezo", "amplitude", source=src, color=c, legend_label=m),
                f_h.line("t", "height", source=src, color=c),
                f_phi.line("t", "phi", source=src, color=c),
                f_amp.scatter("piezo", "amplitude", source=col, color="red", size=10, marker="x"),
                f_h.scatter("t", "height", source=col, color="red", size=10, marker="x"),
                f_phi.scatter("t", "phi", source=col, color="red", size=10, marker="x"),
            ]
        f_amp.legend.location = "bottom_right"
        self.legend_items = dict(zip(self.models, f_amp.legend.items, strict=True))
        return [f_amp, f_h, f_phi]

    def _build_options(self, model: str) -> None:
        pn = self.pn
        widgets = []
        self._option_widgets = {}
        for o in model_options(model):
            value = self._options.get(o.name, o.default)
            if o.kind == "choice" and value not in o.choices:
                value = o.default
            w = _option_widget(pn, o, value)
            w.param.watch(self._changed, "value")
            self._option_widgets[o.name] = w
            widgets.append(w)
        self.options_box.objects = widgets
        self.model_title.object = f"*{self.models[model]}*"

    # ------------------------------------------------------------ callbacks

    def _changed(self, *_: Any) -> None:
        if not self._quiet:
            self.update()

    def _model_changed(self, event: Any) -> None:
        self._quiet = True
        try:
            self._build_options(event.new)
        finally:
            self._quiet = False
        self.update()

    def _auto_duration_changed(self, event: Any) -> None:
        self.sliders["duration"].disabled = bool(event.new)
        self.update()

    def _apply_preset(self, event: Any) -> None:
        values = {n: s.default for n, s in self.specs.items() if s.default is not None}
        values.update(presets().get(event.new, {}))
        self._quiet = True
        try:
            for name, v in values.items():
                if name in self.sliders and v is not None:
                    spec = self.specs[name]
                    w = self.sliders[name]
                    shown = spec.to_display(v)
                    w.start, w.end = min(w.start, shown), max(w.end, shown)
                    w.value = shown
        finally:
            self._quiet = False
        self.update()

    def state(self) -> ExploreState:
        """The state the widgets show (SI values)."""
        values: dict[str, float | None] = {}
        for name, spec in self.specs.items():
            if name == "duration" and self.auto_duration.value:
                continue
            v = self.sliders[name].value
            if v is None or (isinstance(v, float) and not math.isfinite(v)):
                raise ParameterError(f"{name}: no value")
            values[name] = spec.to_si(v)
        options = {n: w.value for n, w in self._option_widgets.items()}
        self._options.update(options)
        return ExploreState(
            model=self.model.value,
            options=options,
            values=values,
            overlay=tuple(self.overlay.value),
        )

    def update(self) -> None:
        """Recompute and redraw (the slider callback)."""
        try:
            state = self.state()
            results = run_state(state)
        except ValueError as exc:  # bad input (TapgrowthError subclasses ValueError)
            self.message.object = error_html(f"error: {error_text(exc)}", "explore-error")
            self.message.visible = True
            return
        # one websocket message for the whole redraw (data, ranges, summary, command): the
        # browser then applies it and paints once, instead of once per changed property
        with self.pn.io.hold():
            self.message.visible = False
            self.results = results
            self._draw(results)
            self.summary.object = summary_html(results)
            self.command.value = command_line(state, self.specs)

    def _draw(self, results: Mapping[str, Any]) -> None:
        import numpy as np

        nm, ms = 1e9, 1e3
        shown: list[dict[str, Any]] = []
        for m in self.models:
            r = results.get(m)
            visible = r is not None
            for rend in self.renderers[m]:
                rend.visible = visible
            self.legend_items[m].visible = visible
            if r is None:
                continue
            data = {
                "t": r.time * ms,
                "piezo": r.piezo * nm,
                "amplitude": r.amplitude * nm,
                "height": r.height * nm,
                "phi": r.residence_fraction,
            }
            self.sources[m].data = data
            shown.append(data)
            s = r.summary
            if s.collapsed:
                i = min(int(np.searchsorted(r.time, s.collapse_time)), r.time.size - 1)
                self.collapse_src[m].data = {
                    "t": [s.collapse_time * ms],
                    "piezo": [r.piezo[i] * nm],
                    "amplitude": [r.amplitude[i] * nm],
                    "height": [r.height[i] * nm],
                    "phi": [r.residence_fraction[i]],
                }
            elif any(len(v) for v in self.collapse_src[m].data.values()):
                self.collapse_src[m].data = {k: [] for k in self.collapse_src[m].data}
        self._set_ranges(shown)

    def _set_ranges(self, shown: list[dict[str, Any]]) -> None:
        """Each plot's ranges: the extent of the curves shown, padded by 5 % (as Bokeh's
        DataRange1d would) and widened to whole ticks (:func:`nice_range`); set only when
        they change, so that a small slider move leaves the axes (and the browser's layout
        of them) as they are."""
        import numpy as np

        for fig, xcol, ycol in self._axes:
            for rng, col in ((fig.x_range, xcol), (fig.y_range, ycol)):
                lows, highs = [], []
                for d in shown:
                    a = d[col]
                    a = a[np.isfinite(a)]
                    if a.size:
                        lows.append(float(a.min()))
                        highs.append(float(a.max()))
                if not lows:
                    continue
                start, end = nice_range(min(lows), max(highs))
                if (rng.start, rng.end) != (start, end):
                    rng.update(start=start, end=end, reset_start=start, reset_end=end)

    def _csv_bytes(self) -> io.BytesIO:
        return io.BytesIO(export_csv(self.results).encode())

    def _json_bytes(self) -> io.BytesIO:
        return io.BytesIO(export_json(self.results).encode())
