"""index.html in a real headless browser (Debian's chromium): the figures decode and the
checks table is in the DOM.  Skipped, with the reason, where chromium is not installed."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from tapgrowth.reproduce import ReproduceReport

CANDIDATES = ("/usr/bin/chromium", "chromium", "chromium-browser")


def _chromium() -> str | None:
    for c in CANDIDATES:
        found = shutil.which(c)
        if found:
            return found
    return None


CHROMIUM = _chromium()

# Written into a copy of the report: once the page has loaded, list every image's decoded size.
PROBE = (
    "<script>window.addEventListener('load', function () {"
    " var out = [];"
    " document.querySelectorAll('img').forEach(function (im) {"
    "  out.push(im.complete + ':' + im.naturalWidth + 'x' + im.naturalHeight); });"
    " var p = document.createElement('pre'); p.id = 'img-report';"
    " p.textContent = out.join(';'); document.body.appendChild(p); });</script>"
)


@pytest.mark.browser
@pytest.mark.skipif(
    CHROMIUM is None,
    reason="chromium is not installed (apt-get install chromium); the report "
    "is not checked in a browser",
)
def test_report_renders_in_chromium(full_report: ReproduceReport, tmp_path: Path) -> None:
    html = full_report.index.read_text(encoding="utf-8")
    probe = full_report.outdir / "_browser_probe.html"
    probe.write_text(html.replace("</body>", PROBE + "</body>"), encoding="utf-8")
    try:
        proc = subprocess.run(
            [
                str(CHROMIUM),
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                f"--user-data-dir={tmp_path / 'profile'}",
                "--virtual-time-budget=10000",
                "--dump-dom",
                probe.as_uri(),
            ],
            capture_output=True,
            text=True,
            timeout=90,
            check=False,
        )
    finally:
        probe.unlink(missing_ok=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    dom = proc.stdout
    for fig in full_report.figures:
        assert f'id="fig-{fig.id}"' in dom, fig.id
    assert 'id="checks-table"' in dom
    n_rows = len(re.findall(r'<tr class="(?:agree|disagree)"', dom))
    assert n_rows == len(full_report.checks)
    assert 'class="disagree"' in dom
    m = re.search(r'<pre id="img-report">([^<]*)</pre>', dom)
    assert m, "the probe script did not run"
    images = m.group(1).split(";")
    assert len(images) == len(full_report.figures)
    for item in images:
        complete, size = item.split(":")
        w, h = (int(x) for x in size.split("x"))
        assert complete == "true" and w > 300 and h > 200, item
