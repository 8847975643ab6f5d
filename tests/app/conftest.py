"""Fixtures of the app tests: a served app (a ``tapgrowth app`` subprocess on a free port) and
a headless chromium page driven by Playwright.  Skipped, with the reason, without the ``app``
extra, Playwright or the system's chromium."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from app_support import CHROMIUM, CHROMIUM_ARGS, WSXM, browser_skip_reason, synthetic_a11_csv


@pytest.fixture(scope="session")
def data_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A data directory: the WSxM file, a synthetic A11 curve, a file that is not data, and
    a symlink pointing out of it."""
    d = tmp_path_factory.mktemp("appdata") / "data"
    d.mkdir()
    shutil.copy(WSXM, d / WSXM.name)
    synthetic_a11_csv(d / "synthetic_a11.csv")
    (d / "bad.csv").write_text("this is not, a curve\n1,2\n")
    from tapgrowth.analysis.synthetic import synthetic_force_volume
    from tapgrowth.io.forcevolume import write_force_volume
    from tapgrowth.sweep import parse_config, run_sweep
    from tapgrowth.sweep.dataset import write_dataset

    write_force_volume(d / "map.nc", **synthetic_force_volume(4, 5, seed=1).arrays())
    sweep = run_sweep(
        parse_config(
            'model = "linear"\n[axes]\nfree_amplitude = {start = "8nm", stop = "30nm", num = 6}\n'
            'j0_fext = {start = "8nm", stop = "24nm", num = 5}\n'
        )
    ).dataset
    assert sweep is not None
    write_dataset(sweep, d / "sweep.nc")
    outside = d.parent / "secret.csv"
    outside.write_text("secret\n")
    (d / "escape.csv").symlink_to(outside)
    return d


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="session")
def app_server(data_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """``tapgrowth app --no-browser`` on a free loopback port; its URL.  Stopped with SIGINT
    (Ctrl-C) at the end, which must end it cleanly."""
    reason = browser_skip_reason()
    if reason:
        pytest.skip(reason)
    port = _free_port()
    log = open(tmp_path_factory.mktemp("applog") / "server.log", "w+")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "tapgrowth",
            "app",
            "--no-browser",
            "--port",
            str(port),
            "--data-dir",
            str(data_dir),
        ],
        stdout=log,
        stderr=subprocess.STDOUT,
        text=True,
    )
    url = f"http://127.0.0.1:{port}/"
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            log.seek(0)
            pytest.fail(f"the app server exited: {log.read()[-2000:]}")
        with contextlib.suppress(OSError):
            urllib.request.urlopen(url, timeout=30).read()
            break
        time.sleep(0.3)
    else:
        proc.kill()
        pytest.fail("the app server did not answer within 90 s")
    try:
        yield url
    finally:
        proc.send_signal(signal.SIGINT)
        code: int | None
        try:
            code = proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            code = None
        log.seek(0)
        text = log.read()
        log.close()
    assert code == 0, f"the app server did not stop cleanly on Ctrl-C: {code}\n{text[-2000:]}"
    assert "stopped" in text


@pytest.fixture(scope="session")
def browser_context(tmp_path_factory: pytest.TempPathFactory, app_server: str) -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(
            str(profile),
            executable_path=CHROMIUM,
            headless=True,
            args=CHROMIUM_ARGS,
            viewport={"width": 1300, "height": 1500},
        )
        yield ctx
        ctx.close()


ARTIFACTS = Path(os.environ.get("TAPGROWTH_TEST_ARTIFACTS", "test-artifacts")) / "app"


@pytest.fixture(scope="module")
def shared_page(browser_context: Any, app_server: str) -> Iterator[Any]:
    """One tab on the app for the module (a page load costs seconds); every request it makes
    is recorded in ``page.requests``."""
    pg = browser_context.new_page()
    requests: list[str] = []
    pg.on("request", lambda r: requests.append(r.url))
    pg.requests = requests
    pg.goto(app_server, timeout=300_000)  # a loaded machine serves the first page slowly
    pg.wait_for_selector("#summary-table", timeout=60_000)
    yield pg
    pg.close()


@pytest.fixture
def page(shared_page: Any, request: pytest.FixtureRequest) -> Iterator[Any]:
    """The module's tab; on a failure a screenshot is kept under ``test-artifacts/app/``
    (or ``$TAPGROWTH_TEST_ARTIFACTS/app/``)."""
    yield shared_page
    rep = getattr(request.node, "rep_call", None)
    if rep is not None and rep.failed:
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(Exception):
            shared_page.screenshot(path=str(ARTIFACTS / f"{request.node.name}.png"), full_page=True)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Iterator[None]:
    outcome = yield
    rep = outcome.get_result()  # type: ignore[attr-defined]
    setattr(item, f"rep_{rep.when}", rep)
