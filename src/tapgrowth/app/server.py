"""The app's server: one Panel/Bokeh server on the loopback interface by default, every
JavaScript and CSS resource served by itself (no CDN), a session per browser tab."""

from __future__ import annotations

import ipaddress
import socket
from typing import Any

from tapgrowth.app import require_panel
from tapgrowth.app.files import AppConfig
from tapgrowth.errors import ParameterError

__all__ = ["create_app", "is_loopback", "serve", "websocket_origins"]

TITLE = "tapgrowth"


def is_loopback(host: str) -> bool:
    """Whether ``host`` (a name or an address) is a loopback address only."""
    if host in ("localhost", "localhost.localdomain"):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        try:
            infos = socket.getaddrinfo(host, None)
        except OSError:
            return False
        return bool(infos) and all(ipaddress.ip_address(i[4][0]).is_loopback for i in infos)


def websocket_origins(host: str, port: int) -> list[str]:
    """The ``host:port`` origins whose pages may open the app's websocket (Bokeh's
    ``allow_websocket_origin``): the served host — with the loopback names for a loopback
    address, the machine's names and addresses for a wildcard address (``0.0.0.0``, ``::``,
    which serves every interface).  A page from anywhere else (another site open in the
    user's browser) is refused at the handshake.  IPv6 literals are left out: Bokeh's check
    takes names and IPv4 addresses only (a page opened on ``[::1]`` cannot connect; use
    ``localhost``)."""
    names = [host]
    if is_loopback(host):
        names += ["localhost", "127.0.0.1"]
    elif host in ("0.0.0.0", "::", ""):
        names = ["localhost", "127.0.0.1", socket.gethostname(), socket.getfqdn()]
        try:
            infos = socket.getaddrinfo(socket.gethostname(), None)
        except OSError:
            infos = []
        names += [str(i[4][0]) for i in infos]
    out: list[str] = []
    for n in names:
        if n and ":" not in n and f"{n}:{port}" not in out:
            out.append(f"{n}:{port}")
    if not out:
        raise ParameterError(
            f"--host {host}: an IPv6 address cannot be checked as a websocket origin by "
            "Bokeh; give the machine's name (or an IPv4 address) instead"
        )
    return out


def _configure(pn: Any) -> None:
    """Resources from the server itself, never a CDN."""
    pn.config.inline = False
    pn.config.design = None
    pn.extension(inline=False)


def create_app(config: AppConfig) -> Any:
    """The layout of one session: a tab per page."""
    pn: Any = require_panel()
    from tapgrowth.app.explore import ExplorePage

    pages = [("Explore", ExplorePage().view)]
    from tapgrowth.app.data import DataPage

    data = DataPage(config)
    pages.append(("Your data", data.view))
    from tapgrowth.app.dynamics import DynamicsPage

    dynamics = DynamicsPage()
    pages.append(("Dynamics", dynamics.view))
    from tapgrowth.app.sweep import SweepPage

    sweep = SweepPage(config)
    pages.append(("Sweep", sweep.view))
    if pn.state.curdoc is not None:

        def destroyed(_ctx: Any) -> None:
            data.close()
            dynamics.close()

        pn.state.on_session_destroyed(destroyed)
    header = pn.pane.Markdown(
        f"## {TITLE} — growth of a nanoprotuberance under an oscillating AFM tip",
        margin=(0, 10),
    )
    return pn.Column(header, pn.Tabs(*pages, dynamic=True, css_classes=["tg-tabs"]))


def serve(
    config: AppConfig,
    *,
    port: int = 5006,
    host: str = "127.0.0.1",
    open_browser: bool = True,
    ready: Any = None,
    address: str | None = None,
) -> None:
    """Serve the app on ``host:port`` until Ctrl-C (then stop cleanly).

    Only pages served from ``host`` may open the websocket (:func:`websocket_origins`).
    ``address``: the interface to listen on when it is not ``host`` itself (a name that
    resolves elsewhere, e.g. behind a proxy; the tests bind 127.0.0.1 under another name).
    ``ready(url)`` is called once the server listens (the command prints the address)."""
    pn: Any = require_panel()
    _configure(pn)
    url_host = f"[{host}]" if ":" in host else host
    origins = websocket_origins(host, port)
    max_msg = max(20 * 1024 * 1024, int(config.max_upload * 1.4) + 1024 * 1024)
    server = pn.serve(
        {"/": lambda: create_app(config)},
        port=port,
        address=host if address is None else address,
        show=False,
        start=False,
        title=TITLE,
        websocket_origin=origins,
        websocket_max_message_size=max_msg,
        http_server_kwargs={"max_buffer_size": max_msg, "max_body_size": max_msg},
    )
    url = f"http://{url_host}:{port}/"
    if ready is not None:
        ready(url)
    if open_browser:
        import webbrowser

        server.io_loop.add_callback(lambda: webbrowser.open(url))
    try:
        server.start()
        server.io_loop.start()
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
        try:
            server.io_loop.stop()
        except RuntimeError:
            pass
