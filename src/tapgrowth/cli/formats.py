"""``tapgrowth formats``: every file format tapgrowth knows; the text view of ``inspect``."""

from __future__ import annotations

import math
from typing import Any

import click

from tapgrowth.cli.common import clean_errors, dump_json

__all__ = ["describe_lines", "formats"]


@click.command("formats")
@click.option("--json", "as_json", is_flag=True, help="print JSON")
@click.option("--markdown", is_flag=True, help="print the Markdown table of docs/data.md")
@clean_errors
def formats(as_json: bool, markdown: bool) -> None:
    """List every file format: what it reads, its extra and whether that is installed."""
    from tapgrowth.io.registry import docs_table, formats_table, suffix_text

    if markdown:
        click.echo(docs_table(), nl=False)
        return
    rows = formats_table()
    if as_json:
        click.echo(dump_json({"formats": rows}))
        return
    for r in rows:
        extra = "" if r["extra"] is None else f"  [extra: {r['extra']}"
        if r["extra"] is not None:
            extra += ", installed]" if r["installed"] else ", NOT installed]"
        only = "  (recognised only: no curve read)" if r["recognised_only"] else ""
        click.echo(f"{r['name']:16s} {r['title']}{extra}{only}")
        click.echo(f"{'':16s}   {suffix_text(r['suffixes'])}: {r['reads']}")


def _fmt(v: Any, unit: str = "") -> str:
    from tapgrowth.units import format_si

    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, float | int) and unit:
        return format_si(float(v), unit)
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def describe_lines(d: dict[str, Any]) -> list[str]:
    """The text of ``tapgrowth inspect`` for a :func:`tapgrowth.io.describe` dictionary."""
    lines = []
    shape = d.get("shape")
    what = f"{shape[0]} × {shape[1]} map, " if shape and list(shape) != [1, 1] else ""
    lines.append(
        f"{d['file']}: {d['format']} ({d.get('title', '')}), {what}{d['n_curves']} curve(s)"
    )
    if d.get("holds"):
        lines.append(f"  holds: {d['holds']}")
    for key, val in (d.get("header") or {}).items():
        if key != "channels":
            lines.append(f"  {key}: {val}")
    md = d.get("metadata") or {}
    amp_unit = "m"
    if d.get("curves"):
        amp_unit = d["curves"][0]["amplitude_unit"]
    sources = md.get("sources") or {}
    for key, unit in (
        ("spring_constant", "N/m"),
        ("deflection_sensitivity", "m/V"),
        ("resonance_frequency", "Hz"),
        ("quality_factor", ""),
        ("piezo_velocity", "m/s"),
        ("free_amplitude", amp_unit),
    ):
        if md.get(key) is not None:
            src = f" (from {sources[key]})" if sources.get(key) else ""
            lines.append(f"  {key}: {_fmt(md[key], unit)}{src}")
    for w in d.get("warnings") or md.get("warnings") or []:
        lines.append(f"  WARNING: {w}")
    if md.get("set_point") is not None:
        lines.append(f"  set_point: {md['set_point']:g} {md.get('set_point_unit', '')}")
    rows = d.get("channels") or []
    if rows:
        lines.append("  calibration (channel: unit, sensitivity, from):")
        for r in rows:
            sens = r.get("sensitivity")
            s = f"{sens:.6g} {r.get('sensitivity_unit', '')}".strip() if sens else "-"
            note = f"  ({r['note']})" if r.get("note") else ""
            lines.append(f"    {r['channel']}: {r['unit']}, {s}, {r.get('source') or '-'}{note}")
    for c in d.get("curves") or []:
        cal = ", ".join(c["metadata"]["calibration"]) or "none"
        lines.append(
            f"  curve {c['label']}: amplitude in {c['amplitude_unit']} (calibration: {cal})"
        )
        for s in c["segments"]:
            ch = ", ".join(f"{k} [{u}]" for k, u in s["channels"].items())
            z0, z1 = s["piezo_range_m"]
            a0, a1 = s["amplitude_range"]
            if s["kind"] in ("pause", "modulation"):  # a dwell: its x axis is time
                what = f" ({s['type']})" if s.get("type") else ""
                x = f"duration {_fmt(s['duration_s'], 's')}{what}, "
                x += f"piezo {_fmt(z0, 'm')} → {_fmt(z1, 'm')}"
            else:
                x = f"piezo {_fmt(z0, 'm')} → {_fmt(z1, 'm')}"
            lines.append(
                f"    {s['kind']:8s} {s['n_points']:6d} pts  {x}  amplitude {a0:.4g} … {a1:.4g} "
                f"{c['amplitude_unit']}  channels: {ch}"
            )
    if not d.get("usable", True):
        lines.append(f"  not usable for rates/fit: {d['reason']}")
    return lines
