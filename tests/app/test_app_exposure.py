"""What the app exposes: its websocket only to pages of the served host, no server path in a
message, nothing of a previous file under the message of a failed open, a message for an
empty upload."""

from __future__ import annotations

import contextlib
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path
from typing import Any

import pytest
from app_support import needs_panel, run_async, synthetic_a11_csv

from tapgrowth.app.files import AppConfig, relative_paths
from tapgrowth.errors import ParameterError


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_the_origins_are_the_served_host_only() -> None:
    from tapgrowth.app.server import websocket_origins

    assert websocket_origins("192.0.2.7", 5006) == ["192.0.2.7:5006"]
    assert websocket_origins("lab-pc.example", 80) == ["lab-pc.example:80"]
    loop = websocket_origins("127.0.0.1", 5006)
    assert set(loop) == {"127.0.0.1:5006", "localhost:5006"}
    assert set(websocket_origins("::1", 5006)) == {"127.0.0.1:5006", "localhost:5006"}
    with pytest.raises(ParameterError, match="IPv6"):
        websocket_origins("2001:db8::7", 5006)
    every = websocket_origins("0.0.0.0", 5006)
    assert f"{socket.gethostname()}:5006" in every and "localhost:5006" in every
    assert not any(o.startswith("*") or o.startswith("0.0.0.0") for o in every)


HOST = "tapgrowth-app.invalid"  # .invalid never resolves (RFC 2606): a non-loopback name


@needs_panel
def test_the_websocket_refuses_a_foreign_origin() -> None:
    """A server configured as a non-loopback host (bound to 127.0.0.1 for the test): a
    handshake from a page of another site is refused, one from the served host accepted."""
    from tornado.httpclient import HTTPClientError, HTTPRequest
    from tornado.websocket import websocket_connect

    port = _free_port()
    code = (
        "from tapgrowth.app.files import AppConfig\n"
        "from tapgrowth.app.server import serve\n"
        f"serve(AppConfig(), port={port}, host={HOST!r}, address='127.0.0.1', "
        "open_browser=False)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    base = f"http://127.0.0.1:{port}/"
    try:
        page = ""
        deadline = time.monotonic() + 240
        while not page:
            assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
            assert time.monotonic() < deadline, "the server did not answer"
            req = urllib.request.Request(base, headers={"Host": f"{HOST}:{port}"})
            with contextlib.suppress(OSError):
                page = urllib.request.urlopen(req, timeout=60).read().decode()
            time.sleep(0.3)
        token = re.search(r'"token":\s*"([^"]+)"', page)
        assert token, "no session token in the page"

        async def handshake(origin: str) -> int:
            req = HTTPRequest(f"ws://127.0.0.1:{port}/ws", headers={"Origin": origin})
            try:
                conn = await websocket_connect(req, subprotocols=["bokeh", token.group(1)])
            except HTTPClientError as exc:
                return int(exc.code)
            conn.close()
            return 101

        assert run_async(lambda: handshake("http://evil.example")) == 403
        # another service of the same host is another origin
        assert run_async(lambda: handshake(f"http://{HOST}:{port + 1}")) == 403
        assert run_async(lambda: handshake(f"http://{HOST}:{port}")) == 101
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        if proc.stderr is not None:
            proc.stderr.close()


def test_messages_show_paths_relative_to_the_data_dir(tmp_path: Path) -> None:
    root = tmp_path / "server" / "data"
    uploads = tmp_path / "uploads"
    text = f"cannot read {root}/sub/x.jpk-force next to {root}/sub/y.jpk-force in {root}"
    assert relative_paths(text, root) == (
        "cannot read sub/x.jpk-force next to sub/y.jpk-force in --data-dir"
    )
    assert relative_paths(f"{uploads}/tmpab12/z.csv: bad", root, uploads) == "z.csv: bad"
    assert str(tmp_path) not in relative_paths(text + f" {uploads}", root, uploads)


@needs_panel
def test_a_failed_open_names_the_file_relatively_and_clears_the_last_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import tapgrowth.app.data as data

    root = tmp_path / "data"
    (root / "sub").mkdir(parents=True)
    synthetic_a11_csv(root / "good.csv")
    (root / "sub" / "broken.csv").write_text("1,2\n")
    page = data.DataPage(AppConfig(data_dir=root))
    page.data_files.value = "good.csv"
    page._open_data_file()
    assert not page.message.visible and page.curve is not None
    assert page.curve_plot.object is not None and "good.csv" in page.info.object

    real = data.open_file

    def buggy_reader(path: Path, name: str, *a: Any, **k: Any) -> Any:
        if path.name == "broken.csv":  # a reader bug whose message carries the full path
            raise IndexError(f"index 3 out of range reading {path}")
        return real(path, name, *a, **k)

    monkeypatch.setattr(data, "open_file", buggy_reader)
    page.data_files.options = [*page.data_files.options, "sub/broken.csv"]
    page.data_files.value = "sub/broken.csv"
    page._open_data_file()
    shown = page.message.object
    assert page.message.visible and "sub/broken.csv" in shown
    assert str(root) not in shown and str(tmp_path) not in shown
    # nothing of good.csv is left under the message
    assert page.curve is None and page.opened is None
    assert page.curve_plot.object is None and page.curve_select.options == []
    assert "good.csv" not in page.info.object and page.rate.object == ""
    page.close()


@needs_panel
def test_an_empty_upload_says_so(tmp_path: Path) -> None:
    from types import SimpleNamespace

    from click.testing import CliRunner

    from tapgrowth.app.data import DataPage
    from tapgrowth.cli import main

    page = DataPage(AppConfig())
    page.upload.filename = "empty.csv"
    page._uploaded(SimpleNamespace(new=b""))
    assert page.message.visible
    (tmp_path / "empty.csv").write_bytes(b"")
    res = CliRunner().invoke(main, ["inspect", str(tmp_path / "empty.csv")])
    assert res.exit_code == 2
    line = res.stderr.strip().removeprefix("error: ").replace(str(tmp_path) + "/", "")
    assert line in page.message.object  # the reader's line
    page.close()
