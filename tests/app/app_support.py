"""Helpers of the app tests: what is needed, a synthetic curve file, request checks."""

from __future__ import annotations

import importlib.util
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

DATA = Path(__file__).parents[1] / "data"
WSXM = DATA / "wsxm_dynamic" / "WSxM1DReader_spectrocurve_0001_Amplitude.f.curves"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

HAVE_PANEL = importlib.util.find_spec("panel") is not None
HAVE_PLAYWRIGHT = importlib.util.find_spec("playwright") is not None
HAVE_CHROMIUM = os.path.exists(CHROMIUM)

needs_panel = pytest.mark.skipif(
    not HAVE_PANEL, reason="the app extra is not installed (pip install -e '.[app]')"
)


def browser_skip_reason() -> str | None:
    if not HAVE_PANEL:
        return "the app extra is not installed (pip install -e '.[app]')"
    if not HAVE_PLAYWRIGHT:
        return "playwright is not installed (pip install -e '.[test]')"
    if not HAVE_CHROMIUM:
        return f"{CHROMIUM} is missing (apt-get install chromium)"
    return None


def synthetic_a11_csv(path: Path) -> Path:
    """A synthetic Eq. A11 retract (tapgrowth.analysis.synthetic) written as an instrument
    table (ms, nm) with A_f and v_p in its header."""
    from tapgrowth.analysis.fitting import model_z
    from tapgrowth.analysis.synthetic import curve_from_function

    af, vp = 30e-9, 400e-9
    truth = {"p": 15e-9 / math.pi * math.sqrt(6e-9), "beta": 1 / 143e-6, "alpha": 0.6}
    curve = curve_from_function(
        lambda t: model_z("a11", t, truth, af, vp),
        af,
        vp,
        0.02,
        n_points=400,
        noise=0.05e-9,
        seed=3,
        lead=30,
    )
    seg = curve.retract
    assert seg.time is not None
    rows = "\n".join(
        f"{t * 1e3:.12g},{z * 1e9:.12g},{a * 1e9:.12g}"
        for t, z, a in zip(seg.time, seg.piezo, seg.amplitude, strict=True)
    )
    path.write_text(
        "# free_amplitude: 30 nm\n# piezo_velocity: 400 nm/s\n# segment: retract\n"
        "time [ms],z [nm],amplitude [nm]\n" + rows + "\n"
    )
    return path


def assert_local(requests: list[str], url: str) -> None:
    """Every request of the page went to the app itself (or is a blob/data URL)."""
    base = url.rstrip("/")
    bad = [r for r in requests if not (r.startswith(base) or r.startswith(("blob:", "data:")))]
    assert not bad, f"requests leaving 127.0.0.1: {bad[:5]}"
    assert requests, "no request recorded"


def close(a: float | None, b: float | None, rel: float = 1e-12) -> bool:
    if a is None or b is None:
        return a is b
    return bool(np.isclose(a, b, rtol=rel, atol=0))


#: the key-press-to-paint probe of benchmarks/bench_app.py (the same code): every plot data
#: source with an ``amplitude`` column reports its next change after a key press;
#: ``window.__tgLatency`` gets the ms from the keydown to two animation frames after it
PROBE_JS = """
() => {
  if (window.__tgProbe) { window.__tgLatency = null; window.__tgKey = null; return true; }
  const doc = window.Bokeh.documents[0];
  const all = doc._all_models instanceof Map ? [...doc._all_models.values()]
                                              : Object.values(doc._all_models);
  const sources = all.filter((m) => m.data && m.data.amplitude !== undefined);
  window.__tgLatency = null;
  window.__tgKey = null;
  document.addEventListener("keydown", () => {
    if (window.__tgKey === null) window.__tgKey = performance.now();
  }, {capture: true});
  for (const s of sources) {
    s.change.connect(() => {
      const t0 = window.__tgKey;
      if (t0 === null || window.__tgLatency !== null) return;
      requestAnimationFrame(() => requestAnimationFrame(() => {
        if (window.__tgLatency === null) window.__tgLatency = performance.now() - t0;
      }));
    });
  }
  window.__tgProbe = sources.length;
  return sources.length > 0;
}
"""

AF_HANDLE = ".tg-slider-free_amplitude .noUi-handle"


def press_latency(page: object, key: str = "ArrowRight", timeout_s: float = 60.0) -> float:
    """One key press on the A_f slider's handle: ms from the keydown to the painted plot."""
    assert page.evaluate(PROBE_JS), "no plot data source in the page"  # type: ignore[attr-defined]
    page.locator(AF_HANDLE).first.focus()  # type: ignore[attr-defined]
    page.keyboard.press(key)  # type: ignore[attr-defined]
    page.wait_for_function(  # type: ignore[attr-defined]
        "window.__tgLatency !== null", timeout=timeout_s * 1000
    )
    return float(page.evaluate("window.__tgLatency"))  # type: ignore[attr-defined]


def run_async(make: Any, timeout: float = 900.0) -> Any:
    """``asyncio.run(make())`` in a thread of its own (Playwright's sync API may hold this
    thread's event loop when the browser tests ran first); its result or exception."""
    import asyncio
    import threading

    out: dict[str, Any] = {}

    def target() -> None:
        try:
            out["value"] = asyncio.run(make())
        except BaseException as exc:  # re-raised in the caller's thread
            out["error"] = exc

    t = threading.Thread(target=target)
    t.start()
    t.join(timeout)
    assert not t.is_alive(), f"still running after {timeout} s"
    if "error" in out:
        raise out["error"]
    return out.get("value")
