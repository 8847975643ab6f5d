"""The Explore page's slider: the server callback per model, and what the user sees in a
browser, from the key press to the painted plot.

    python benchmarks/bench_app.py [--repeats 30] [--duration 20ms]
    python benchmarks/bench_app.py --browser [--repeats 30]

Callback (the default): the page is built in-process
(:class:`tapgrowth.app.explore.ExplorePage`, needs the ``app`` extra); the retraction is
``--duration`` long (20 ms: 5852 drive cycles).  The callback is what runs on the server when
a slider moves (simulation, summary table, command line, plot data sources).  Medians and
quartiles of ``--repeats`` moves, after a warm-up.

``--browser``: a ``tapgrowth app`` server in a subprocess and the system's headless chromium
(Playwright, ``/usr/bin/chromium``) on it, the page's default curves (kv, Fig. 7 set, the
duration until recovery).  Each sample is one → key press on the A_f slider's handle: from the
``keydown`` event to the second animation frame after the amplitude plot's data source
changed in the browser (the frame after the one Bokeh paints in), timed by the page's own
clock (``performance.now()``).  One press at a time, each after the last was painted; the
load average is printed with the figures.  The target is 200 ms.  Figures only: nothing is
asserted.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

CHROMIUM = "/usr/bin/chromium"

# the latency probe of the browser test (tests/app/app_support.py), one copy for both
sys.path.insert(0, str(Path(__file__).parents[1] / "tests" / "app"))
from app_support import PROBE_JS  # noqa: E402


def press_latency(
    page: Any, selector: str, key: str = "ArrowRight", timeout: float = 20.0
) -> float:
    """One key press on the slider handle ``selector``: ms from keydown to the painted plot
    (see :data:`PROBE_JS`)."""
    if not page.evaluate(PROBE_JS):
        raise RuntimeError("no plot data source found in the page")
    page.locator(selector).first.focus()
    page.keyboard.press(key)
    page.wait_for_function("window.__tgLatency !== null", timeout=timeout * 1000)
    return float(page.evaluate("window.__tgLatency"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def browser(repeats: int, url: str | None = None) -> None:
    """Serve the app (unless ``url`` names one already served) and measure it."""
    if url is not None:
        _measure(url, repeats)
        return
    port = _free_port()
    log = tempfile.TemporaryFile("w+")
    proc = subprocess.Popen(
        [sys.executable, "-m", "tapgrowth", "app", "--no-browser", "--port", str(port)],
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    url = f"http://127.0.0.1:{port}/"
    try:
        deadline = time.monotonic() + 300
        while True:
            with contextlib.suppress(OSError):
                urllib.request.urlopen(url, timeout=60).read()
                break
            if proc.poll() is not None or time.monotonic() > deadline:
                log.seek(0)
                raise SystemExit(f"the app server did not start: {log.read()[-2000:]}")
            time.sleep(0.3)
        _measure(url, repeats)
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()


def _measure(url: str, repeats: int) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw, tempfile.TemporaryDirectory() as profile:
        ctx = pw.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            headless=True,
            args=["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run"],
            viewport={"width": 1300, "height": 1500},
        )
        page = ctx.new_page()
        page.goto(url, timeout=300_000)
        page.wait_for_selector("#summary-table", timeout=300_000)
        handle = ".tg-slider-free_amplitude .noUi-handle"
        times = []
        for i in range(repeats + 3):
            key = "ArrowRight" if (i // 10) % 2 == 0 else "ArrowLeft"
            dt = press_latency(page, handle, key)
            if i >= 3:  # warm-up
                times.append(dt)
        ctx.close()
    q1, med, q3 = statistics.quantiles(times, n=4)
    load = os.getloadavg()[0]
    print(
        f"key press to painted plot, default curves, {repeats} presses: median {med:.0f} ms "
        f"(quartiles {q1:.0f}–{q3:.0f} ms, max {max(times):.0f} ms), load average {load:.1f} "
        f"on {os.cpu_count()} cores; target < 200 ms"
    )


def callback(repeats: int, duration_text: str) -> None:
    from tapgrowth.app.explore import ExplorePage
    from tapgrowth.units import parse_quantity

    duration = parse_quantity(duration_text, "s")
    page = ExplorePage()
    page.auto_duration.value = False
    dspec = page.specs["duration"]
    page.sliders["duration"].value = dspec.to_display(duration)
    slider = page.sliders["free_amplitude"]
    print(f"slider callback, {duration_text} retraction, median of {repeats} moves")
    print(f"{'model':8s} {'median':>9s} {'q1':>9s} {'q3':>9s} {'cycles':>8s}")
    for model in ("map", "kv", "linear"):
        page.model.value = model
        values = [8.0 + 0.1 * (i % 40) for i in range(repeats + 3)]
        times = []
        for i, v in enumerate(values):
            t0 = time.perf_counter()
            slider.value = v
            dt = time.perf_counter() - t0
            if page.message.visible:
                raise SystemExit(f"the page reports an error: {page.message.object}")
            if i >= 3:  # warm-up
                times.append(dt)
        q1, med, q3 = statistics.quantiles(times, n=4)
        n = page.results[model].time.size - 1
        print(f"{model:8s} {med * 1e3:7.1f} ms {q1 * 1e3:7.1f} ms {q3 * 1e3:7.1f} ms {n:8d}")
    print(f"load average {os.getloadavg()[0]:.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--duration", default="20ms")
    ap.add_argument("--browser", action="store_true", help="key press to painted plot")
    ap.add_argument("--url", default=None, help="--browser: an app already served there")
    args = ap.parse_args()
    if args.browser:
        browser(args.repeats, args.url)
    else:
        callback(args.repeats, args.duration)


if __name__ == "__main__":
    main()
