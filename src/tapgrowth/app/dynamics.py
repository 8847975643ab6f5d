"""The Dynamics page: an approach–retract curve of the time-domain simulator
(:func:`tapgrowth.dynamics.approach_retract`) with amplitude, phase, dissipation and height
panels.  The curve runs in a worker process (:meth:`tapgrowth.app.tasks.Task.run_in_process`:
the simulator's kernels hold the GIL, a thread would freeze the page), with progress per
chunk of points and a cancel button that ends the run at once.

The inputs are the fields of the simulator's parameter dataclasses (surface, force law,
cantilever, tip, numerics): unit, default and choices from their ``param_field`` metadata.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from tapgrowth.app.schema import ParamSpec, field_spec, param_spec
from tapgrowth.app.tasks import Cancelled, Task, error_html, error_text, figure_png
from tapgrowth.errors import ParameterError

__all__ = [
    "FIELDS",
    "DynamicsPage",
    "DynamicsRequest",
    "build_system",
    "curve_job",
    "run_curve",
    "warm_up",
]

#: (group title, flat field names of TappingSystem.from_flat) shown, in page order
FIELDS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("cantilever", ("resonance_frequency", "quality_factor", "spring_constant")),
    ("tip", ("tip_radius", "hamaker_constant", "contact_distance")),
    ("force law", ("force_law", "effective_modulus", "contact_damping")),
    ("surface", ("kind", "j0_fext", "relaxation_time", "glassy_compliance")),
    ("numerics", ("periods_per_point", "steps_per_period")),
)

#: panels drawn: (channel of the CurveResult, label)
PANELS: tuple[str, ...] = ("amplitude", "phase_deg", "dissipated_energy", "height")


def _fields() -> dict[str, dataclasses.Field[Any]]:
    from tapgrowth.dynamics import TappingSystem

    return TappingSystem.flat_fields()


@dataclass
class DynamicsRequest:
    """An approach–retract run: ``values`` ``{flat name: value}`` of
    :meth:`~tapgrowth.dynamics.TappingSystem.from_flat` (SI or choice), the free amplitude and
    the distances [m]; None: the command's default (zc from A_f + 12 nm to A_f − 4 nm, as
    ``tapgrowth dynamics approach-retract``)."""

    values: dict[str, Any] = field(default_factory=dict)
    free_amplitude: float = 10e-9
    zc_start: float | None = None
    zc_stop: float | None = None
    zc_step: float = 0.5e-9
    retrace: bool = True

    def distances(self) -> tuple[float, float]:
        """(zc_start, zc_stop) [m]."""
        a = self.free_amplitude
        return (
            a + 12e-9 if self.zc_start is None else self.zc_start,
            a - 4e-9 if self.zc_stop is None else self.zc_stop,
        )


def build_system(req: DynamicsRequest) -> Any:
    """The :class:`~tapgrowth.dynamics.TappingSystem` of a request
    (:meth:`~tapgrowth.dynamics.TappingSystem.from_flat`, the constructor of the command)."""
    from tapgrowth.dynamics import TappingSystem

    return TappingSystem.from_flat(free_amplitude=req.free_amplitude, **req.values)


def run_curve(req: DynamicsRequest, task: Task | None = None) -> Any:
    """The approach–retract :class:`~tapgrowth.dynamics.CurveResult` of ``req``;
    ``task`` gets the progress and may cancel it."""
    from tapgrowth.dynamics import approach_retract
    from tapgrowth.dynamics.spectroscopy import distance_points

    system = build_system(req)
    start, stop = req.distances()
    n = distance_points(start, stop, req.zc_step, req.retrace)[0].size
    progress = None
    if task is not None:
        task.report(0, n)
        done = [0]

        def progress(k: int) -> None:  # k: the points of the chunk just computed
            done[0] += k
            task.report(done[0], n)

    return approach_retract(system, start, stop, req.zc_step, req.retrace, progress=progress)


class _Reporter:
    """The :meth:`Task.report` of a worker process: forwards ``(done, total)`` to the page."""

    def __init__(self, report: Any) -> None:
        self._report = report
        self.total = 0

    def report(self, done: int, total: int | None = None) -> None:
        if total is not None:
            self.total = int(total)
        self._report(int(done), self.total)


def curve_job(req: DynamicsRequest, report: Any) -> Any:
    """:func:`run_curve` in a worker process (:meth:`Task.run_in_process`): ``report(done,
    total)`` after every chunk of points."""
    return run_curve(req, _Reporter(report))  # type: ignore[arg-type]


#: the worker's warm-up: a few points of the default system (loads the kernels from the cache)
WARM_UP = DynamicsRequest(
    values={"periods_per_point": 40, "steps_per_period": 64}, zc_step=8e-9, retrace=False
)


def warm_up(req: DynamicsRequest, report: Any) -> None:
    """Run ``req`` and drop the result (a new worker's first job)."""
    curve_job(req, report)


def figure_curve(result: Any) -> Any:
    """The four panels (amplitude, phase, dissipation, height against zc)."""
    from tapgrowth.plotting import pyplot
    from tapgrowth.plotting.dynamics import plot_curve

    fig, axes = pyplot().subplots(2, 2, figsize=(9, 6), sharex=True)
    for ax, ch in zip(axes.flat, PANELS, strict=True):
        plot_curve(result, ax, channel=ch)
        ax.set_title(ch.replace("_", " "), fontsize=9)
    for ax in axes[1]:
        ax.set_xlabel("rest-position distance zc [nm]")
    fig.tight_layout()
    return fig


def _spec(name: str) -> tuple[ParamSpec | None, dataclasses.Field[Any]]:
    f = _fields()[name]
    if f.metadata.get("choices"):
        return None, f
    return field_spec(f), f


def _status(text: str) -> str:
    import html

    return f'<div id="dyn-status">{html.escape(text)}</div>'


class DynamicsPage:
    """Widgets and wiring of the Dynamics page."""

    def __init__(self) -> None:
        from tapgrowth.app import require_panel

        pn: Any = require_panel()

        from tapgrowth.params import Experiment

        self.pn = pn
        self.inputs: dict[str, tuple[ParamSpec | None, Any]] = {}
        groups = []
        for title, names in FIELDS:
            ws = []
            for name in names:
                spec, f = _spec(name)
                if spec is None:
                    w = pn.widgets.Select(
                        label=name.replace("_", " "),
                        options=list(f.metadata["choices"]),
                        value=f.default,
                    )
                else:
                    default = spec.default if spec.default is not None else 0.0
                    w = pn.widgets.TextInput(
                        label=f"{spec.label} ({name.replace('_', ' ')})",
                        value=spec.text(spec.to_display(default)),
                        description=f"{spec.doc}; allowed {spec.range_text()}",
                        css_classes=[f"tg-dyn-{name}"],
                    )
                self.inputs[name] = (spec, w)
                ws.append(w)
            groups.append(pn.Card(*ws, title=title, collapsed=False))
        self.af_spec = param_spec(Experiment, "free_amplitude")
        self.free_amplitude = pn.widgets.TextInput(label="A_f", value="10nm")
        self.zc_start = pn.widgets.TextInput(label="zc start (blank: A_f + 12 nm)", value="")
        self.zc_stop = pn.widgets.TextInput(label="zc stop (blank: A_f − 4 nm)", value="")
        self.zc_step = pn.widgets.TextInput(
            label="zc step", value="0.5nm", css_classes=["tg-dyn-zc-step"]
        )
        self.retrace = pn.widgets.Checkbox(label="retrace", value=True)
        self.run_button = pn.widgets.Button(
            label="Run approach–retract", color="primary", css_classes=["tg-dyn-run"]
        )
        self.run_button.on_click(self._run)
        self.cancel = pn.widgets.Button(
            label="Cancel", color="warning", disabled=True, css_classes=["tg-dyn-cancel"]
        )
        self.cancel.on_click(lambda *_: self.task.cancel() if self.task else None)
        self.progress = pn.indicators.Progress(value=0, max=1, visible=False, width=300)
        self.message = pn.pane.HTML("", visible=False)
        self.status = pn.pane.HTML(_status(""))
        self.plot = pn.pane.PNG(None, width=800, css_classes=["tg-dyn-plot"])
        self.task: Task | None = None
        self.result: Any = None
        from tapgrowth.app.tasks import worker_pool

        self.pool = worker_pool((warm_up, (WARM_UP,)))
        self.pool.start()  # a warm worker is ready before the first run
        self.view = pn.Row(
            pn.Column(
                self.free_amplitude,
                self.zc_start,
                self.zc_stop,
                self.zc_step,
                self.retrace,
                *groups,
                width=360,
            ),
            pn.Column(
                pn.Row(self.run_button, self.cancel, self.progress),
                self.message,
                self.status,
                self.plot,
            ),
        )

    def request(self) -> DynamicsRequest:
        """The run the widgets ask for (ParameterError naming a bad value)."""
        from tapgrowth.app.data import parse_value

        values: dict[str, Any] = {}
        for name, (spec, w) in self.inputs.items():
            if spec is None:
                value: Any = w.value
            else:
                value = parse_value(w.value, spec.unit, f"--{name.replace('_', '-')}")
                if value is None:
                    raise ParameterError(f"{name}: no value")
                if _spec(name)[1].metadata.get("integer"):
                    value = round(value)
            values[name] = value
        af = parse_value(self.free_amplitude.value, "m", "--free-amplitude")
        if af is None:
            raise ParameterError("--free-amplitude: no value")
        step = parse_value(self.zc_step.value, "m", "--zc-step")
        return DynamicsRequest(
            values=values,
            free_amplitude=af,
            zc_start=parse_value(self.zc_start.value, "m", "--zc-start"),
            zc_stop=parse_value(self.zc_stop.value, "m", "--zc-stop"),
            zc_step=0.5e-9 if step is None else step,
            retrace=bool(self.retrace.value),
        )

    async def _run(self, *_: Any) -> None:
        try:
            req = self.request()
            build_system(req)  # bad values are reported before the thread starts
        except (ParameterError, ValueError) as exc:
            self._error(exc)
            return
        task = Task()
        self.task = task

        def show(done: int, total: int) -> None:
            self.progress.max = max(total, 1)
            self.progress.value = min(done, self.progress.max)
            self.status.object = _status(f"running: {done} / {total} points")

        self.run_button.disabled = True
        self.cancel.disabled = False
        self.progress.visible = True
        self.message.visible = False
        try:
            result = await task.run_in_process(curve_job, (req,), show, pool=self.pool)
        except Cancelled:
            self.status.object = _status("cancelled")
            return
        except Exception as exc:
            self._error(exc)
            return
        finally:
            self.run_button.disabled = False
            self.cancel.disabled = True
            self.task = None
        self.result = result
        self.status.object = _status(f"{result.zc.size} points")
        self.plot.object = figure_png(figure_curve(result))

    def close(self) -> None:
        """The session ended: stop its run (the worker process is ended)."""
        if self.task is not None:
            self.task.cancel()

    def _error(self, exc: BaseException) -> None:
        self.message.object = error_html(f"error: {error_text(exc)}", "dynamics-error")
        self.message.visible = True
