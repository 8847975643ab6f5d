"""Long work off the interface thread: a background task with progress and a cancel flag
(in a thread, or in a worker process), and the PNG of a figure from :mod:`tapgrowth.plotting`
(the app imports no matplotlib).

Why a worker process for the simulator: its compiled kernels hold the GIL for a whole chunk
of points (seconds with thousands of periods per point), so in a thread they starve the
server's event loop (no progress, no Cancel, no slider) — and a kernel cannot be interrupted
from outside.  In a process the server keeps the GIL to itself, and Cancel ends the process
at once (the work writes nothing, so nothing is left half done).  A warm worker (imports done,
the kernels loaded from numba's cache by a small run) is kept ready, so a run does not pay
the seconds of start-up.
"""

from __future__ import annotations

import asyncio
import contextlib
import html
import multiprocessing
import pickle
import signal
import threading
from collections.abc import Callable
from typing import Any

from tapgrowth.errors import TapgrowthError

__all__ = [
    "Cancelled",
    "Task",
    "WorkerPool",
    "error_html",
    "error_text",
    "figure_png",
    "html_table",
    "worker_pool",
]


class Cancelled(Exception):
    """Raised inside a background task whose cancel button was pressed."""


class Task:
    """Progress and cancellation shared between a worker thread and the page.

    The worker calls :meth:`report` (done, total) and :meth:`check` (raises
    :class:`Cancelled` after :meth:`cancel`); the page polls :attr:`done` / :attr:`total`.
    """

    def __init__(self) -> None:
        self.done = 0
        self.total = 0
        self._cancel = threading.Event()

    def cancel(self) -> None:
        """Ask the worker to stop at its next check."""
        self._cancel.set()

    @property
    def cancelled(self) -> bool:
        """Whether :meth:`cancel` was called."""
        return self._cancel.is_set()

    def check(self) -> None:
        """Raise :class:`Cancelled` if the task was cancelled."""
        if self._cancel.is_set():
            raise Cancelled("cancelled")

    def report(self, done: int, total: int | None = None) -> None:
        """Record progress and check for cancellation."""
        self.done = int(done)
        if total is not None:
            self.total = int(total)
        self.check()

    async def run(
        self,
        func: Callable[[], Any],
        on_progress: Callable[[int, int], None] | None = None,
        interval: float = 0.2,
    ) -> Any:
        """Run ``func`` in a thread; every ``interval`` s call ``on_progress(done, total)``
        on the event loop (where the page may be updated).  Returns ``func``'s result."""
        loop = asyncio.get_running_loop()
        fut = loop.run_in_executor(None, func)
        while not fut.done():
            if on_progress is not None:
                on_progress(self.done, self.total)
            await asyncio.wait([fut], timeout=interval)
        if on_progress is not None:
            on_progress(self.done, self.total)
        return fut.result()

    async def run_in_process(
        self,
        func: Callable[..., Any],
        args: tuple[Any, ...],
        on_progress: Callable[[int, int], None] | None = None,
        interval: float = 0.1,
        pool: WorkerPool | None = None,
    ) -> Any:
        """Run ``func(*args, report)`` in a worker process of ``pool`` (default
        :func:`worker_pool`); ``report(done, total)`` there updates :attr:`done` /
        :attr:`total` here.  ``func`` and ``args`` must pickle (``func`` a module-level
        function).  Every ``interval`` s ``on_progress(done, total)`` is called on the event
        loop; after :meth:`cancel` the worker process is ended within ``interval`` s and
        :class:`Cancelled` is raised.  ``func``'s exception is raised here."""
        pool = pool or worker_pool()
        worker = pool.take()
        finished = False
        try:
            worker.submit(func, args)
            while True:
                if self.cancelled:
                    raise Cancelled("cancelled")
                reply = worker.poll()
                if reply is not None:
                    kind, value = reply
                    if kind == "progress":
                        self.done, self.total = int(value[0]), int(value[1])
                        continue
                    finished = True
                    pool.give_back(worker)
                    if on_progress is not None:
                        on_progress(self.done, self.total)
                    if kind == "error":
                        raise value
                    return value
                if not worker.alive():
                    raise RuntimeError("the worker process stopped unexpectedly")
                if on_progress is not None:
                    on_progress(self.done, self.total)
                await asyncio.sleep(interval)
        finally:
            if not finished:  # cancelled, failed or abandoned: end the process now
                worker.kill()
                pool.replace()


def _portable(exc: BaseException) -> BaseException:
    """``exc`` if it survives pickling, else an exception of the same kind for
    :func:`error_text` (a bad-input error stays a one-line message)."""
    try:
        pickle.loads(pickle.dumps(exc))
    except Exception:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        if isinstance(exc, TapgrowthError | ValueError | OSError | KeyError):
            return ValueError(msg)
        return RuntimeError(f"{type(exc).__name__}: {msg}")
    return exc


def _worker_main(conn: Any, warm: tuple[Callable[..., Any], tuple[Any, ...]] | None) -> None:
    """A worker process: run each ``(func, args)`` received, send progress and the outcome."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the server's to handle

    def report(done: int, total: int) -> None:
        conn.send(("progress", (done, total)))

    if warm is not None:
        with contextlib.suppress(Exception):
            warm[0](*warm[1], lambda done, total: None)
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        if job is None:
            return
        func, args = job
        try:
            reply: tuple[str, Any] = ("done", func(*args, report))
        except Exception as exc:  # sent to the page, which says what
            reply = ("error", _portable(exc))
        try:
            conn.send(reply)
        except Exception as exc:  # the result does not pickle: say so rather than hang
            conn.send(("error", RuntimeError(f"result not sent: {exc}")))


class _Worker:
    """One worker process and its end of the pipe."""

    def __init__(self, ctx: Any, warm: tuple[Callable[..., Any], tuple[Any, ...]] | None):
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(
            target=_worker_main, args=(child, warm), daemon=True, name="tapgrowth-app-worker"
        )
        self.process.start()
        child.close()

    def submit(self, func: Callable[..., Any], args: tuple[Any, ...]) -> None:
        self.conn.send((func, args))

    def poll(self) -> tuple[str, Any] | None:
        ready = False
        with contextlib.suppress(OSError):
            ready = self.conn.poll()
        if ready:
            try:
                return self.conn.recv()  # type: ignore[no-any-return]
            except (EOFError, OSError):  # the process is gone: alive() says so
                return None
        return None

    def alive(self) -> bool:
        return bool(self.process.is_alive())

    def kill(self) -> None:
        """End the process now (it writes nothing: nothing is left half done)."""
        with contextlib.suppress(Exception):
            self.process.kill()
            self.process.join(timeout=2)
        with contextlib.suppress(Exception):
            self.conn.close()

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.conn.send(None)
        self.process.join(timeout=2)
        if self.process.is_alive():
            self.kill()


class WorkerPool:
    """Worker processes (``spawn``: a fresh interpreter, safe beside the server's threads),
    one kept idle and warm: ``warm`` ``(func, args)`` is run in each new worker before its
    first job (e.g. a tiny run that loads the compiled kernels from numba's cache)."""

    def __init__(
        self, warm: tuple[Callable[..., Any], tuple[Any, ...]] | None = None, idle: int = 1
    ) -> None:
        self.warm = warm
        self.keep = idle
        self._idle: list[_Worker] = []
        self._lock = threading.Lock()
        self._ctx = multiprocessing.get_context("spawn")

    def start(self) -> None:
        """Have a warm worker ready (a no-op when one is)."""
        with self._lock:
            self._idle = [w for w in self._idle if w.alive()]
            while len(self._idle) < self.keep:
                self._idle.append(_Worker(self._ctx, self.warm))

    def take(self) -> _Worker:
        """An idle worker (a new one when none is idle)."""
        with self._lock:
            while self._idle:
                w = self._idle.pop(0)
                if w.alive():
                    return w
        return _Worker(self._ctx, self.warm)

    def give_back(self, worker: _Worker) -> None:
        """A worker whose job ended: kept idle, or closed if enough are."""
        with self._lock:
            if worker.alive() and len(self._idle) < self.keep:
                self._idle.append(worker)
                return
        worker.close()

    def replace(self) -> None:
        """After a worker was ended: start its successor (warming in the background)."""
        self.start()

    def shutdown(self) -> None:
        """Close every idle worker."""
        with self._lock:
            idle, self._idle = self._idle, []
        for w in idle:
            w.close()


_POOL: WorkerPool | None = None


def worker_pool(warm: tuple[Callable[..., Any], tuple[Any, ...]] | None = None) -> WorkerPool:
    """The server's pool of worker processes (created at the first call; ``warm`` is taken
    from that first call)."""
    global _POOL
    if _POOL is None:
        _POOL = WorkerPool(warm)
    return _POOL


def error_text(exc: BaseException) -> str:
    """One line naming the problem, as the command line prints it (``error: ...``)."""
    msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    if isinstance(exc, TapgrowthError | ValueError | OSError | KeyError):
        return msg
    return f"{type(exc).__name__}: {msg} (a bug in tapgrowth: please report it)"


def error_html(text: str, ident: str) -> str:
    """A message box (``role="alert"``) with id ``ident``."""
    return (
        f'<div id="{html.escape(ident)}" role="alert" style="color:#842029;background:#f8d7da;'
        f'border:1px solid #f5c2c7;padding:6px 10px;border-radius:4px">{html.escape(text)}</div>'
    )


def figure_png(fig: Any) -> bytes:
    """PNG bytes of a matplotlib figure made by :mod:`tapgrowth.plotting`
    (:func:`tapgrowth.plotting.render_png`, which closes it)."""
    from tapgrowth.plotting import render_png

    return render_png(fig)


def html_table(
    rows: list[dict[str, Any]], columns: list[str], table_id: str = "", cls: str = "tg-table"
) -> str:
    """A small HTML table of ``rows`` (cells escaped); the raw value in ``data-value``."""
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = []
    for r in rows:
        cells = []
        for c in columns:
            v = r.get(c, "")
            raw = r.get(f"_{c}", v)
            cells.append(
                f'<td data-col="{html.escape(c)}" data-value="{html.escape(str(raw))}">'
                f"{html.escape(str(v))}</td>"
            )
        body.append(f"<tr>{''.join(cells)}</tr>")
    ident = f' id="{html.escape(table_id)}"' if table_id else ""
    return (
        f'<table class="{cls}"{ident}><thead><tr>{head}</tr></thead>'
        f"<tbody>{''.join(body)}</tbody></table>"
    )
