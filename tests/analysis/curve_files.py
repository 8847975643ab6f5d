"""Test helper: a curve's retract segment written as an instrument text export (time in ms,
piezo and amplitude in nm, a ``# segment: retract`` header), what `tapgrowth fit` reads."""

from __future__ import annotations

from pathlib import Path

from tapgrowth.io.curves import Curve


def write_retract_csv(c: Curve, path: Path) -> Path:
    """``path`` holding the retract segment of ``c`` (12 significant digits)."""
    seg = c.retract
    assert seg.time is not None
    rows = "\n".join(
        f"{t * 1e3:.12g},{z * 1e9:.12g},{a * 1e9:.12g}"
        for t, z, a in zip(seg.time, seg.piezo, seg.amplitude, strict=True)
    )
    path.write_text("# segment: retract\ntime [ms],z [nm],amplitude [nm]\n" + rows + "\n")
    return path
