"""The app in a real browser: Playwright drives the system's headless chromium against a
``tapgrowth app`` server.  Every number read from the page is compared with what the command
line prints for the same input; every request of the page must stay on 127.0.0.1.

Screenshots for docs/app.md are written when TAPGROWTH_APP_SCREENSHOTS names a directory
(``TAPGROWTH_APP_SCREENSHOTS=docs/img pytest tests/app``)."""

from __future__ import annotations

import json
import os
import re
import shlex
from pathlib import Path
from typing import Any

import pytest
from app_support import WSXM, assert_local, browser_skip_reason, close
from click.testing import CliRunner

from tapgrowth.cli import main

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(browser_skip_reason() is not None, reason=str(browser_skip_reason())),
]

SHOTS = os.environ.get("TAPGROWTH_APP_SCREENSHOTS")


def _shot(page: Any, name: str) -> None:
    if SHOTS:
        Path(SHOTS).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(SHOTS) / f"app-{name}.png"), full_page=True)


def _cli_json(args: list[str]) -> dict[str, Any]:
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 0, res.output
    out = res.stdout if hasattr(res, "stdout") else res.output
    return json.loads(out[out.index("{") :])  # type: ignore[no-any-return]


def _min_amplitude(page: Any) -> float:
    return float(page.locator('td[data-key="min_amplitude_m"]').first.get_attribute("data-si"))


def _move_af(page: Any, presses: int) -> str:
    """Press → on the A_f slider's handle; wait until the slider has settled (the same value
    over half a second: a busy machine delivers the presses late, and a value read between
    two of them is not the last) and the summary shown was computed with that value; the
    value [nm]."""
    from tapgrowth.units import parse_quantity

    box = page.locator(".tg-slider-free_amplitude input").first
    before = box.input_value()
    for _attempt in range(3):  # a busy machine may drop the first key presses of a new page
        page.locator(".tg-slider-free_amplitude .noUi-handle").first.focus()
        for _ in range(presses):
            page.keyboard.press("ArrowRight")
        for _ in range(30):
            page.wait_for_timeout(100)
            if box.input_value() != before:
                break
        if box.input_value() != before:
            break
    shown = ""
    settled = 0
    for _ in range(200):
        page.wait_for_timeout(100)
        now = page.locator(".tg-slider-free_amplitude input").first.input_value()
        used = page.locator("#summary-table").first.get_attribute("data-free-amplitude")
        settled = settled + 1 if now == shown else 0
        shown = now
        if settled >= 5 and shown and used and float(used) == parse_quantity(f"{shown}nm", "m"):
            return str(shown)
    raise AssertionError(f"the summary was not redrawn for A_f = {shown} nm")


def _command(page: Any) -> str:
    return str(page.locator(".tg-command textarea").first.input_value())


def test_slider_shows_what_simulate_json_gives(page: Any, app_server: str) -> None:
    assert "--model kv" in _command(page)  # opens on the defaults of tapgrowth simulate
    default = _cli_json(["simulate", "--json"])["summary"]["min_amplitude_m"]
    assert close(_min_amplitude(page), default)
    shown = _move_af(page, 7)
    assert float(shown) != 10.0, "the slider did not move"
    cli = _cli_json(["simulate", "--json", "--free-amplitude", f"{shown}nm"])
    assert close(_min_amplitude(page), cli["summary"]["min_amplitude_m"])
    # "copy as command": the line shown computes the same number
    words = shlex.split(_command(page).split("  #")[0])
    assert words[:2] == ["tapgrowth", "simulate"]
    from tapgrowth.units import parse_quantity

    given = words[words.index("--free-amplitude") + 1]
    assert parse_quantity(given, "m") == parse_quantity(f"{shown}nm", "m"), (
        f"the command shown ({given}) is not the slider's state ({shown} nm)"
    )
    again = _cli_json([*words[1:], "--json"])
    assert close(_min_amplitude(page), again["summary"]["min_amplitude_m"])
    _shot(page, "explore")
    assert_local(page.requests, app_server)


def _open_tab(page: Any, name: str) -> None:
    page.get_by_text(name, exact=True).first.click()
    page.wait_for_timeout(300)


def _upload(page: Any, path: Path) -> None:
    page.locator(".tg-upload input[type=file]").first.set_input_files(str(path))


def _wait_info(page: Any, text: str, timeout: float = 30.0) -> str:
    """Wait until the data page says it opened ``text``; what it says."""
    shown = ""
    for _ in range(int(timeout * 10)):
        shown = page.locator("#data-info").first.inner_text()
        if text in shown:
            return str(shown)
        page.wait_for_timeout(100)
    raise AssertionError(f"the page did not open {text}: it says {shown!r}")


def test_upload_wsxm_and_fit_a_synthetic_curve(page: Any, app_server: str, data_dir: Path) -> None:
    _open_tab(page, "Your data")
    _upload(page, WSXM)
    _wait_info(page, WSXM.name)
    page.wait_for_selector("#segments", timeout=30_000)
    rate_text = page.locator("#rate-table").first.inner_text()
    rates = _cli_json(["rates", str(WSXM), "--json"])["rows"][0]
    assert rates["status"] in rate_text
    _upload(page, data_dir / "synthetic_a11.csv")
    _wait_info(page, "synthetic_a11.csv")
    page.locator(".tg-fit button").first.click()
    page.wait_for_selector("#fit-parameters", timeout=60_000)
    cli = _cli_json(["fit", str(data_dir / "synthetic_a11.csv"), "--model", "a11", "--json"])
    for name, p in cli["parameters"].items():
        cell = page.locator(f'#fit-parameters tr:has(td[data-value="{name}"]) td[data-col="value"]')
        shown = float(cell.first.get_attribute("data-value"))
        assert close(shown, p["value"], 1e-9), name
        se = page.locator(f'#fit-parameters tr:has(td[data-value="{name}"]) td[data-col="stderr"]')
        assert close(float(se.first.get_attribute("data-value")), p["stderr"], 1e-6), name
    chi2 = float(page.locator("#reduced-chi2").first.get_attribute("data-value"))
    assert close(chi2, cli["reduced_chi2"], 1e-9)
    _shot(page, "data")
    assert_local(page.requests, app_server)


def test_a_bad_file_is_reported_and_the_app_still_answers(
    page: Any, app_server: str, data_dir: Path
) -> None:
    _open_tab(page, "Your data")
    _upload(page, data_dir / "bad.csv")
    alert = page.locator("#data-error")
    alert.first.wait_for(state="visible", timeout=30_000)
    text = alert.first.inner_text()
    res = CliRunner().invoke(main, ["inspect", str(data_dir / "bad.csv")])
    assert res.exit_code == 2
    cli_msg = res.output.strip().removeprefix("error: ").replace(str(data_dir / "bad.csv"), "")
    assert "bad.csv" in text
    assert cli_msg.strip(": ")[:40] in text, (text, cli_msg)
    _shot(page, "error")
    _open_tab(page, "Explore")
    shown = _move_af(page, 3)
    cli = _cli_json(["simulate", "--json", "--free-amplitude", f"{shown}nm"])
    assert close(_min_amplitude(page), cli["summary"]["min_amplitude_m"])
    assert_local(page.requests, app_server)


def _select(page: Any, label: str, value: str) -> None:
    page.get_by_label(label, exact=False).first.select_option(value)


def test_force_volume_map_fit_and_pixel_click(page: Any, app_server: str) -> None:
    _open_tab(page, "Your data")
    page.locator(".tg-data-files select").first.select_option("map.nc")
    page.locator(".tg-open button").first.click()
    assert "force-volume map 4 × 5" in _wait_info(page, "map.nc")
    page.locator(".tg-map-fit button").first.click()
    canvas = page.locator(".tg-map canvas").first
    canvas.wait_for(state="visible", timeout=60_000)
    page.wait_for_timeout(500)
    box = canvas.bounding_box()
    assert box is not None
    before = page.locator(".tg-curve select").first.input_value()
    # the frame is inside the canvas: a click well inside its upper right part lands on a
    # pixel of the last row or column
    events = page.locator(".tg-map .bk-events").first
    for _attempt in range(5):  # a loaded machine may still be laying the plot out
        box = canvas.bounding_box() or box
        events.click(position={"x": box["width"] * 0.62, "y": box["height"] * 0.2})
        for _ in range(100):
            page.wait_for_timeout(100)
            if page.locator(".tg-curve select").first.input_value() != before:
                break
        else:
            continue
        break
    after = page.locator(".tg-curve select").first.input_value()
    assert after != before
    iy, ix = (int(v) for v in after.split(","))
    assert 0 <= iy < 4 and 0 <= ix < 5
    _shot(page, "map")
    assert_local(page.requests, app_server)


def test_sweep_map_and_dynamics_pages(page: Any, app_server: str) -> None:
    _open_tab(page, "Sweep")
    page.locator(".tg-sweep-files select").first.select_option("sweep.nc")
    page.locator(".tg-sweep-open button").first.click()
    page.locator(".tg-sweep-plot img").first.wait_for(state="visible", timeout=30_000)
    assert "free_amplitude (6)" in page.locator("#sweep-info").first.inner_text()
    _shot(page, "sweep")
    _open_tab(page, "Dynamics")
    page.locator(".tg-dyn-periods_per_point input").first.fill("40")
    page.locator(".tg-dyn-steps_per_period input").first.fill("128")
    page.locator(".tg-dyn-zc-step input").first.fill("2nm")
    page.locator(".tg-dyn-run button").first.click()
    # the first run in a fresh install compiles the simulator's kernels (numba caches them)
    page.locator(".tg-dyn-plot img").first.wait_for(state="visible", timeout=300_000)
    status = page.locator("#dyn-status").first.inner_text()
    assert status.endswith("points")
    _shot(page, "dynamics")
    assert_local(page.requests, app_server)


# ---------------------------------------------------------------- responsiveness


def _events(payload: Any) -> list[dict[str, Any]]:
    """The document events of a Bokeh websocket frame (its content part), else []."""
    if not isinstance(payload, str) or '"events"' not in payload:
        return []
    try:
        doc = json.loads(payload)
    except ValueError:
        return []
    return list(doc.get("events", [])) if isinstance(doc, dict) else []


def test_a_slider_move_is_one_message_and_paints_quickly(
    browser_context: Any, app_server: str
) -> None:
    """The redraw of a slider move travels as one message (data, ranges, summary, command)
    and the browser sends nothing back after it (no range updates); the time from the key
    press to the painted plot is measured and must meet the 200 ms target, scaled by the
    machine's load per core (the target is for an unloaded machine)."""
    import statistics

    from app_support import press_latency

    pg = browser_context.new_page()
    frames: list[tuple[str, list[dict[str, Any]]]] = []

    def watch(ws: Any) -> None:
        ws.on("framereceived", lambda p: frames.append(("in", _events(p))))
        ws.on("framesent", lambda p: frames.append(("out", _events(p))))

    pg.on("websocket", watch)
    pg.goto(app_server, timeout=300_000)
    pg.wait_for_selector("#summary-table", timeout=300_000)
    times = []
    for i in range(12):
        frames.clear()
        times.append(press_latency(pg, "ArrowRight" if i < 6 else "ArrowLeft"))
        pg.wait_for_timeout(300)  # anything the redraw would send back has gone by now
        with_data = [
            k
            for k, (way, evs) in enumerate(frames)
            if way == "in"
            and any(e.get("kind") == "ColumnDataChanged" or e.get("attr") == "data" for e in evs)
        ]
        assert len(with_data) == 1, f"press {i}: the plot data came in {len(with_data)} messages"
        redraw = frames[with_data[0]][1]
        attrs = {e.get("attr") for e in redraw}
        assert "text" in attrs, "the summary is not in the redraw's message"
        sent_after = [evs for way, evs in frames[with_data[0] :] if way == "out" and evs]
        assert not sent_after, f"press {i}: the browser sent {sent_after[:1]} after the redraw"
    pg.close()
    median = statistics.median(times[2:])
    load = os.getloadavg()[0] / (os.cpu_count() or 1)
    print(f"key press to painted plot: median {median:.0f} ms, load per core {load:.1f}")
    assert median < 200 * max(1.0, load), f"median {median:.0f} ms at load {load:.1f}/core"


def _wait_status(page: Any, ok: Any, timeout: float) -> str:
    """Poll the Dynamics page's status (every 50 ms) until ``ok(text)``; the text."""
    import time

    deadline = time.monotonic() + timeout
    text = ""
    while time.monotonic() < deadline:
        text = page.locator("#dyn-status").first.inner_text()
        if ok(text):
            return str(text)
        page.wait_for_timeout(50)
    raise AssertionError(f"the dynamics status stayed {text!r} for {timeout} s")


def test_a_long_dynamics_run_leaves_the_page_answering_and_cancels_at_once(page: Any) -> None:
    """The run of the issue (thousands of periods per point): progress is shown, Cancel is
    enabled, Explore's slider answers while it runs, and Cancel stops it within a second
    plus the page's round trips."""
    import time

    from app_support import press_latency

    _open_tab(page, "Dynamics")
    page.locator(".tg-dyn-periods_per_point input").first.fill("20000")
    page.locator(".tg-dyn-steps_per_period input").first.fill("256")
    page.locator(".tg-dyn-zc-step input").first.fill("0.5nm")
    page.locator(".tg-dyn-run button").first.click()

    # progress: at least one chunk of points done (the worker may still be warming up)
    def progressing(text: str) -> bool:
        m = re.match(r"running: (\d+) / (\d+)", text)
        return m is not None and 0 < int(m[1]) < int(m[2])

    _wait_status(page, progressing, 300)
    assert page.locator(".tg-dyn-cancel button").first.is_enabled()
    _open_tab(page, "Explore")
    page.wait_for_selector("#summary-table", timeout=60_000)
    waited = press_latency(page)  # answers while the run goes on (it used to wait for it)
    _open_tab(page, "Dynamics")
    status = _wait_status(page, bool, 60)  # the tab drawn again
    assert status.startswith("running"), f"the run ended before the test could cancel: {status}"
    t0 = time.monotonic()
    page.locator(".tg-dyn-cancel button").first.click()
    _wait_status(page, lambda text: text == "cancelled", 30)
    stopped = time.monotonic() - t0
    # the server ends the worker within 0.1 s of the click's arrival (test_app_tasks checks
    # < 1 s without a browser); here the page's round trips come on top: at most twice the
    # slider's answer time measured above under the same load
    bound = 1.0 + 2 * waited / 1000
    print(f"slider during the run: {waited:.0f} ms; cancel to 'cancelled' shown: {stopped:.2f} s")
    assert stopped < bound, f"the page said cancelled {stopped:.2f} s after the click"
    assert page.locator(".tg-dyn-run button").first.is_enabled()
