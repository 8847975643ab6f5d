"""Write synthetic AC-mode JPK force files (amplitude and phase) from real files' layout.

No public JPK file recorded in AC mode (with ``amplitude`` and ``phase`` channels) was
found, so the tests make them here.  The generator does not invent a layout: it takes a real
contact-mode file of ``tests/data`` (``fmt-jpk-cc_pr14-polymergel-2021.06.30.jpk-force``
for a single curve, ``fmt-jpk-fd_map2x2_extracted.jpk-force-map`` for maps), copies every
member byte for byte with its compression, date and attributes, in the same order, and

* adds the channels ``amplitude`` and ``phase`` to the ``channels.list`` of every segment,
  with their ``channel.NAME.lcd-info.*=N``/``data.file.name``/``data.file.format``/
  ``data.num-points`` lines (the keys the real channels have);
* appends their descriptions ``lcd-info.N.*`` to ``shared-data/header.properties``
  (encoder ``signedinteger`` with a ``scaling.multiplier``/``offset`` to volts, as the real
  channels; amplitude: a ``distance`` slot, base ``volts``, multiplier = the amplitude
  sensitivity [m/V], unit m; phase: a ``nominal`` slot, multiplier [°/V], unit ``°``
  written ``\\u00B0`` as JPK escapes non-ASCII) and updates ``lcd-infos.count``;
* writes ``channels/amplitude.dat`` and ``channels/phase.dat`` (big-endian int32) right
  after each segment's last channel member, compressed like the real members.

The key names of the drive settings (``...feedback-mode.drive-frequency``/``drive-amplitude``)
are an assumption (no AC file to copy them from); the reader looks for any key ending in
``.drive-frequency``.  Everything here is synthetic and documented as such in
``docs/formats-jpk.md`` and ``tests/data/README.md``.

The amplitude is designed, not measured: free amplitude ``A0`` until the retract segment has
travelled ``onset`` [m], then decreasing by ``slope`` [m of amplitude per m of travel] (a
growth event, Fig. 4 of Aimé et al. 1999): the values the tests check against.  In the
template's pause (``segments/1``, ``constant-force-pause``, 3000 points in 3 s) the
amplitude falls linearly in time, ``A0 − pause_rate·t`` with ``t_i = i·duration/num-points``
(JPK's raster time), so that a test can check the pause's time axis.  ``drop_pause=True``
writes the same file without its pause, as JPK writes a force file whose extended pause is
0 s: the pause's members left out, the retract renumbered ``segments/1``,
``force-segments.count=2``, ``extended-pause-time=0.0`` and ``extended-pause-k-length=0``.
"""

from __future__ import annotations

import io
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

DATA = Path(__file__).parents[1] / "data"
SINGLE_TEMPLATE = DATA / "fmt-jpk-cc_pr14-polymergel-2021.06.30.jpk-force"
MAP_TEMPLATE = DATA / "fmt-jpk-fd_map2x2_extracted.jpk-force-map"
#: a real QI series (one pixel of a QI map, as JPK exports it): the pixel header of QI data
QI_SERIES_TEMPLATE = DATA / "fmt-jpk-fd_qi-data-2021.04.13.jpk-qi-series"

__all__ = [
    "AC",
    "AcDesign",
    "amplitude_design",
    "write_ac_force_file",
    "write_ac_force_map",
    "write_ac_qi_data",
]


@dataclass(frozen=True)
class AcDesign:
    """What the synthetic AC channels hold (SI).

    Attributes
    ----------
    a0 : float
        Free amplitude [V] (before the sensitivity).
    sensitivity : float
        Amplitude sensitivity [m/V] (the ``distance`` slot's multiplier).
    onset : float
        Retract travel [m] at which the amplitude starts to decrease.
    slope : float
        Decrease of the amplitude per m of retract travel [V/m] (> 0).
    amp_multiplier, amp_offset : float
        Encoder scaling of the amplitude raw int32 → V.
    phase0 : float
        Phase far from the surface [°].
    phase_per_volt : float
        Phase slot multiplier [°/V].
    phase_multiplier, phase_offset : float
        Encoder scaling of the phase raw int32 → V.
    drive_frequency : float
        Drive frequency written in the header [Hz].
    drive_amplitude : float
        Drive amplitude written in the header [V].
    pause_rate : float
        Decrease of the amplitude per second of a pause segment [V/s] (0: constant A0).
    """

    a0: float = 1.5
    sensitivity: float = 25e-9
    onset: float = 5e-6
    slope: float = 0.04e6
    amp_multiplier: float = 2.0e-9
    amp_offset: float = 0.0
    phase0: float = -90.0
    phase_per_volt: float = 18.0
    phase_multiplier: float = 1.0e-8
    phase_offset: float = 0.25
    drive_frequency: float = 75312.5
    drive_amplitude: float = 0.125
    pause_rate: float = 0.0


AC = AcDesign()


def amplitude_design(travel: np.ndarray, d: AcDesign = AC) -> tuple[np.ndarray, np.ndarray]:
    """(amplitude [V], phase [°]) against the retract travel [m] (module docstring)."""
    past = np.clip(np.asarray(travel, dtype=np.float64) - d.onset, 0.0, None)
    amp = d.a0 - d.slope * past
    phase = d.phase0 + 20.0 * (amp / d.a0 - 1.0)
    return amp, phase


def _lcd_entries(n_amp: int, d: AcDesign) -> str:
    a, p = f"lcd-info.{n_amp}.", f"lcd-info.{n_amp + 1}."
    lines = [
        f"{a}type=integer-data",
        f"{a}channel.type=channel",
        f"{a}channel.name=amplitude",
        f"{a}unit.type=metric-unit",
        f"{a}unit.unit=V",
        f"{a}conversion-set.conversions.list=distance",
        f"{a}conversion-set.conversions.default=distance",
        f"{a}conversion-set.conversions.base=volts",
        f"{a}conversion-set.conversion.volts.name=Volts",
        f"{a}conversion-set.conversion.volts.defined=false",
        f"{a}conversion-set.conversion.distance.name=Distance",
        f"{a}conversion-set.conversion.distance.defined=true",
        f"{a}conversion-set.conversion.distance.type=simple",
        f"{a}conversion-set.conversion.distance.comment=Amplitude",
        f"{a}conversion-set.conversion.distance.base-calibration-slot=volts",
        f"{a}conversion-set.conversion.distance.calibration-slot=distance",
        f"{a}conversion-set.conversion.distance.scaling.type=linear",
        f"{a}conversion-set.conversion.distance.scaling.style=offsetmultiplier",
        f"{a}conversion-set.conversion.distance.scaling.offset=0.0",
        f"{a}conversion-set.conversion.distance.scaling.multiplier={d.sensitivity!r}",
        f"{a}conversion-set.conversion.distance.scaling.unit.type=metric-unit",
        f"{a}conversion-set.conversion.distance.scaling.unit.unit=m",
        f"{a}encoder.type=signedinteger",
        f"{a}encoder.scaling.type=linear",
        f"{a}encoder.scaling.style=offsetmultiplier",
        f"{a}encoder.scaling.offset={d.amp_offset!r}",
        f"{a}encoder.scaling.multiplier={d.amp_multiplier!r}",
        f"{a}encoder.scaling.unit.type=metric-unit",
        f"{a}encoder.scaling.unit.unit=V",
        f"{p}type=integer-data",
        f"{p}channel.type=channel",
        f"{p}channel.name=phase",
        f"{p}unit.type=metric-unit",
        f"{p}unit.unit=V",
        f"{p}conversion-set.conversions.list=nominal",
        f"{p}conversion-set.conversions.default=nominal",
        f"{p}conversion-set.conversions.base=volts",
        f"{p}conversion-set.conversion.volts.name=Volts",
        f"{p}conversion-set.conversion.volts.defined=false",
        f"{p}conversion-set.conversion.nominal.name=Phase",
        f"{p}conversion-set.conversion.nominal.defined=true",
        f"{p}conversion-set.conversion.nominal.type=simple",
        f"{p}conversion-set.conversion.nominal.comment=",
        f"{p}conversion-set.conversion.nominal.base-calibration-slot=volts",
        f"{p}conversion-set.conversion.nominal.calibration-slot=nominal",
        f"{p}conversion-set.conversion.nominal.scaling.type=linear",
        f"{p}conversion-set.conversion.nominal.scaling.style=offsetmultiplier",
        f"{p}conversion-set.conversion.nominal.scaling.offset=0.0",
        f"{p}conversion-set.conversion.nominal.scaling.multiplier={d.phase_per_volt!r}",
        f"{p}conversion-set.conversion.nominal.scaling.unit.type=metric-unit",
        f"{p}conversion-set.conversion.nominal.scaling.unit.unit=\\u00B0",
        f"{p}encoder.type=signedinteger",
        f"{p}encoder.scaling.type=linear",
        f"{p}encoder.scaling.style=offsetmultiplier",
        f"{p}encoder.scaling.offset={d.phase_offset!r}",
        f"{p}encoder.scaling.multiplier={d.phase_multiplier!r}",
        f"{p}encoder.scaling.unit.type=metric-unit",
        f"{p}encoder.scaling.unit.unit=V",
    ]
    return "\n".join(lines) + "\n"


def _shared_with_ac(text: str, d: AcDesign) -> tuple[str, int]:
    """The shared header with the two lcd-info entries appended; (text, N of amplitude)."""
    lines = text.split("\n")
    n = None
    for i, line in enumerate(lines):
        if line.startswith("lcd-infos.count="):
            n = int(line.split("=", 1)[1])
            lines[i] = f"lcd-infos.count={n + 2}"
    if n is None:
        raise ValueError("template has no lcd-infos.count")
    out = "\n".join(lines)
    if not out.endswith("\n"):
        out += "\n"
    return out + _lcd_entries(n, d), n


def _segment_header_with_ac(
    text: str, n_amp: int, n_points: int, extra: Mapping[str, str], drop: tuple[str, ...] = ()
) -> str:
    lines = [ln for ln in text.split("\n") if not any(f"channel.{c}." in ln for c in drop)]
    for i, line in enumerate(lines):
        if line.startswith("channels.list="):
            names = [c for c in line.split("=", 1)[1].split() if c not in drop]
            lines[i] = "channels.list=" + " ".join([*names, "amplitude", "phase"])
    out = "\n".join(lines)
    if not out.endswith("\n"):
        out += "\n"
    for name, k in (("amplitude", n_amp), ("phase", n_amp + 1)):
        out += (
            f"channel.{name}.lcd-info.*={k}\n"
            f"channel.{name}.data.file.name=channels/{name}.dat\n"
            f"channel.{name}.data.file.format=raw\n"
            f"channel.{name}.data.num-points={n_points}\n"
        )
    for key, v in extra.items():
        out += f"{key}={v}\n"
    return out


def _encode(values: np.ndarray, multiplier: float, offset: float) -> bytes:
    raw = np.round((np.asarray(values, dtype=np.float64) - offset) / multiplier)
    if np.any(np.abs(raw) > 2**31 - 1):
        raise ValueError("value out of the int32 range of the encoder")
    return raw.astype(">i4").tobytes()


def _props(b: bytes) -> dict[str, str]:
    from tapgrowth.io.jpk import parse_properties

    return parse_properties(b)


def _height(shared: Mapping[str, str], seg: Mapping[str, str], raw: bytes) -> np.ndarray:
    """The calibrated height of a template segment (to design the amplitude against)."""
    from tapgrowth.io.jpk import expand_shared, resolve_conversion

    props = expand_shared(seg, shared)
    conv = resolve_conversion(props, "height")
    assert conv.dtype is not None
    return conv.apply(np.frombuffer(raw, dtype=conv.dtype))


def _drive_keys(d: AcDesign) -> dict[str, str]:
    return {
        "force-segment-header.settings.feedback-mode.drive-frequency": repr(d.drive_frequency),
        "force-segment-header.settings.feedback-mode.drive-amplitude": repr(d.drive_amplitude),
    }


def write_ac_force_file(
    path: str | Path,
    *,
    design: AcDesign = AC,
    template: Path = SINGLE_TEMPLATE,
    member_hook: Any = None,
    drop_pause: bool = False,
) -> dict[int, dict[str, np.ndarray]]:
    """Write a single AC-mode force file from ``template``; returns, per segment number,
    the designed ``amplitude`` [V], ``phase`` [°] and ``travel`` [m] written (a pause also
    its ``time`` [s]).

    ``member_hook(name, data) -> data or None`` may change (or, returning None, drop) a
    member before it is written: the bad-file tests use it.  ``drop_pause``: the same file
    without its pause segments (module docstring).
    """
    with zipfile.ZipFile(template) as src:
        return _write_ac_force_file(src, path, design, member_hook, drop_pause)


def _pause_free(src: zipfile.ZipFile) -> tuple[dict[str, str], str]:
    """(old ``segments/N/`` → new folder, header.properties) of the template without its
    pauses (the segments renumbered in order; the force settings of a 0 s extended pause)."""
    folders: dict[int, str] = {}
    for name in src.namelist():
        parts = name.split("/")
        if len(parts) > 2 and parts[0] == "segments" and parts[1].isdigit():
            folders.setdefault(int(parts[1]), f"segments/{parts[1]}/")
    renamed: dict[str, str] = {}
    for n in sorted(folders):
        seg = _props(src.read(folders[n] + "segment-header.properties"))
        if seg.get("force-segment-header.settings.style", "") != "pause":
            renamed[folders[n]] = f"segments/{len(renamed)}/"
    head = src.read("header.properties").decode("latin-1")
    pre = "force-scan-series.header.force-settings."
    for key, value in (
        ("force-scan-series.force-segments.count", str(len(renamed))),
        (pre + "extended-pause-time", "0.0"),
        (pre + "extended-pause-k-length", "0"),
    ):
        head = _replace_value(head, key, value)
    return renamed, head


def _write_ac_force_file(
    src: zipfile.ZipFile,
    path: str | Path,
    design: AcDesign,
    member_hook: Any,
    drop_pause: bool = False,
) -> dict[int, dict[str, np.ndarray]]:
    renamed, head_free = _pause_free(src) if drop_pause else ({}, "")

    def new_name(name: str) -> str | None:
        if not drop_pause or not name.startswith("segments/") or name == "segments/":
            return name
        folder = "/".join(name.split("/")[:2]) + "/"
        if folder not in renamed:
            return None
        return renamed[folder] + name[len(folder) :]

    infos = src.infolist()
    shared_text = src.read("shared-data/header.properties").decode("latin-1")
    shared_new, n_amp = _shared_with_ac(shared_text, design)
    shared = _props(shared_new.encode("latin-1"))
    written: dict[int, dict[str, np.ndarray]] = {}
    # the last channel member of each segment: the new members follow it
    last: dict[str, str] = {}
    for info in infos:
        if "/channels/" in info.filename and info.filename.endswith(".dat"):
            last[info.filename.split("channels/")[0]] = info.filename
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as out:

        def put(info: zipfile.ZipInfo, data: bytes) -> None:
            name = new_name(info.filename)
            if name is None:  # a pause left out
                return
            if member_hook is not None:
                changed = member_hook(name, data)
                if changed is None:
                    return
                data = changed
            new = zipfile.ZipInfo(name, date_time=info.date_time)
            new.compress_type = info.compress_type
            new.external_attr = info.external_attr
            new.create_system = info.create_system
            out.writestr(new, data)

        for info in infos:
            name = info.filename
            data = src.read(name)
            if name == "shared-data/header.properties":
                put(info, shared_new.encode("latin-1"))
                continue
            if name == "header.properties" and drop_pause:
                put(info, head_free.encode("latin-1"))
                continue
            if name.endswith("segment-header.properties"):
                seg = _props(data)
                n = int(seg["force-segment-header.num-points"])
                put(
                    info,
                    _segment_header_with_ac(
                        data.decode("latin-1"), n_amp, n, _drive_keys(design)
                    ).encode("latin-1"),
                )
                continue
            put(info, data)
            folder = name.split("channels/")[0] if "/channels/" in name else None
            if folder is not None and last.get(folder) == name and new_name(folder) is not None:
                new_folder = new_name(folder)
                assert new_folder is not None
                segno = int(new_folder.rstrip("/").rsplit("/", 1)[1])
                seg = _props(src.read(folder + "segment-header.properties"))
                z = _height(shared, seg, src.read(folder + "channels/height.dat"))
                style = seg.get("force-segment-header.settings.style", "")
                travel = np.abs(z - z[0])
                extra: dict[str, np.ndarray] = {}
                if style == "retract":
                    amp, phase = amplitude_design(travel, design)
                elif style == "pause":  # falling in time: A0 − pause_rate·t
                    npts = int(seg["force-segment-header.num-points"])
                    t = np.arange(npts) * (float(seg["force-segment-header.duration"]) / npts)
                    amp = design.a0 - design.pause_rate * t
                    phase = design.phase0 + 20.0 * (amp / design.a0 - 1.0)
                    extra["time"] = t
                else:  # approach: free amplitude
                    amp, phase = amplitude_design(np.zeros_like(z), design)
                pvolts = phase / design.phase_per_volt
                for ch, vals, m, o in (
                    ("amplitude", amp, design.amp_multiplier, design.amp_offset),
                    ("phase", pvolts, design.phase_multiplier, design.phase_offset),
                ):
                    put(_like(info, folder + f"channels/{ch}.dat"), _encode(vals, m, o))
                written[segno] = {
                    "amplitude": amp,
                    "phase": phase,
                    "travel": travel,
                    "z": z,
                    **extra,
                }
    Path(path).write_bytes(buf.getvalue())
    return written


def _like(info: zipfile.ZipInfo, name: str) -> zipfile.ZipInfo:
    new = zipfile.ZipInfo(name, date_time=info.date_time)
    new.compress_type = info.compress_type
    new.external_attr = info.external_attr
    new.create_system = info.create_system
    return new


def _replace_value(text: str, key: str, value: str) -> str:
    lines = text.split("\n")
    for i, line in enumerate(lines):
        if line.startswith(key + "="):
            lines[i] = f"{key}={value}"
    return "\n".join(lines)


def write_ac_force_map(
    path: str | Path,
    ny: int,
    nx: int,
    *,
    n_points: int = 200,
    z_length: float = 2e-6,
    duration: float = 0.1,
    design: AcDesign = AC,
    seed: int = 0,
    noise: float = 2e-3,
    template: Path = MAP_TEMPLATE,
    qi: bool = False,
) -> dict[str, Any]:
    """Write an ``ny`` × ``nx`` AC-mode force map in the layout of ``template``
    (``qi=True``: a QI data map, :func:`write_ac_qi_data`).

    Every pixel has an extend and a retract segment of ``n_points`` over ``z_length`` [m]
    in ``duration`` [s] (the template's segment headers with these values), channels
    ``height``, ``vDeflection`` (zero force), ``amplitude`` and ``phase``; the pixel's
    onset is ``design.onset`` scaled to ``z_length`` and varied with the pixel, plus white
    noise of ``noise`` [V].  Returns ``{"onset": (ny, nx) array [m], "slope": ..., ...}``.
    """
    rng = np.random.default_rng(seed)
    with zipfile.ZipFile(template) as src:
        infos = {i.filename: i for i in src.infolist()}
        head_b = src.read("header.properties")
        shared_b = src.read("shared-data/header.properties")
        index_t = src.read("index/0/header.properties").decode("latin-1")
        seg_t = {s: src.read(f"index/0/segments/{s}/segment-header.properties") for s in (0, 1)}
    head_t = head_b.decode("latin-1")
    for k, v in (
        ("force-scan-map.position-pattern.grid.ilength", str(nx)),
        ("force-scan-map.position-pattern.grid.jlength", str(ny)),
        ("force-scan-map.indexes.max", str(ny * nx - 1)),
    ):
        head_t = _replace_value(head_t, k, v)
    pos_key = "force-scan-series.header.position-index"
    if qi:
        head_t, index_t = _qi_headers(head_t)
        pos_key = "quantitative-imaging-series.header.position-index"
    shared_new, n_amp = _shared_with_ac(shared_b.decode("latin-1"), design)
    shared = _props(shared_new.encode("latin-1"))
    drop = ("hDeflection", "error", "capacitiveSensorHeight")
    seg_text = {}
    for s, b in seg_t.items():
        t = b.decode("latin-1")
        for key in (
            "force-segment-header.num-points",
            "force-segment-header.settings.segment-settings.num-points",
            "channel.height.data.num-points",
            "channel.vDeflection.data.num-points",
        ):
            t = _replace_value(t, key, str(n_points))
        for key in (
            "force-segment-header.duration",
            "force-segment-header.settings.segment-settings.duration",
        ):
            t = _replace_value(t, key, repr(duration))
        z0, z1 = (z_length, 0.0) if s == 0 else (0.0, z_length)
        t = _replace_value(t, "force-segment-header.settings.segment-settings.z-start", repr(z0))
        t = _replace_value(t, "force-segment-header.settings.segment-settings.z-end", repr(z1))
        seg_text[s] = _segment_header_with_ac(t, n_amp, n_points, _drive_keys(design), drop)
    # encoders of height and vDeflection from the shared header (as the template encodes)
    seg_props = {s: expand_shared(_props(seg_text[s].encode("latin-1")), shared) for s in (0, 1)}
    from tapgrowth.io.jpk import resolve_conversion

    hconv = resolve_conversion(seg_props[0], "height")
    dconv = resolve_conversion(seg_props[0], "vDeflection", "volts")
    frac = np.arange(n_points) / (n_points - 1)
    z_by_seg = {0: z_length * (1 - frac), 1: z_length * frac}  # height [m], extend: decreasing
    onset = np.empty((ny, nx))
    scale = z_length / 30e-6
    base_onset = design.onset * scale
    slope = design.slope / scale
    for iy in range(ny):
        for ix in range(nx):
            onset[iy, ix] = base_onset * (0.6 + 0.8 * ((iy * nx + ix) % 7) / 6)

    def raw_of(conv: Any, values: np.ndarray) -> bytes:
        # invert the chain: values = M*raw + O with M, O composed along it
        m, o = conv.encoder
        for _s, mm, oo in conv.chain:
            m, o = m * mm, o * mm + oo
        r = np.round((values - o) / m)
        return bytes(r.astype(conv.dtype).tobytes())

    h_raw = {s: raw_of(hconv, z_by_seg[s]) for s in (0, 1)}
    d_raw = raw_of(dconv, np.zeros(n_points))
    d0 = AcDesign(**{**design.__dict__, "slope": slope})
    tmpl_info = infos["index/0/segments/0/channels/height.dat"]
    dir_info = infos["index/0/"]
    with zipfile.ZipFile(path, "w") as out:

        def put(name: str, data: bytes, like: zipfile.ZipInfo) -> None:
            out.writestr(_like(like, name), data)

        put("header.properties", head_t.encode("latin-1"), infos["header.properties"])
        for kk in range(ny * nx):
            iy, ix = divmod(kk, nx)
            if iy % 2 and not qi:  # the force map's grid is scanned back and forth
                ix = nx - 1 - ix
            ih = _replace_value(index_t, pos_key, str(kk))
            put(f"index/{kk}/", b"", dir_info)
            put(f"index/{kk}/header.properties", ih.encode("latin-1"), infos["header.properties"])
            put(f"index/{kk}/segments/", b"", dir_info)
            for s in (0, 1):
                pre = f"index/{kk}/segments/{s}/"
                put(pre, b"", dir_info)
                put(pre + "channels/", b"", dir_info)
                put(pre + "channels/height.dat", h_raw[s], tmpl_info)
                put(pre + "channels/vDeflection.dat", d_raw, tmpl_info)
                travel = np.abs(z_by_seg[s] - z_by_seg[s][0])
                d = AcDesign(**{**d0.__dict__, "onset": onset[iy, ix]})
                if s == 1:
                    amp, phase = amplitude_design(travel, d)
                else:
                    amp, phase = amplitude_design(np.zeros(n_points), d)
                amp = amp + noise * rng.standard_normal(n_points)
                put(pre + "channels/amplitude.dat", _encode(amp, d.amp_multiplier, 0.0), tmpl_info)
                put(
                    pre + "channels/phase.dat",
                    _encode(phase / d.phase_per_volt, d.phase_multiplier, d.phase_offset),
                    tmpl_info,
                )
                put(
                    pre + "segment-header.properties",
                    seg_text[s].encode("latin-1"),
                    infos["index/0/segments/0/segment-header.properties"],
                )
        put("shared-data/", b"", infos.get("shared-data/", dir_info))
        put(
            "shared-data/header.properties",
            shared_new.encode("latin-1"),
            infos["shared-data/header.properties"],
        )
    return {"onset": onset, "slope": slope, "z_length": z_length, "duration": duration}


def _qi_headers(map_header: str) -> tuple[str, str]:
    """(file header, pixel header template) of a QI data map.

    The file header is the force map's with JPK's QI names: ``jpk-data-file=
    spm-quantitative-image-data-file``, ``type=quantitative-imaging-map``, every
    ``force-scan-map.*`` key as ``quantitative-imaging-map.*`` (the names afmformats'
    ``jpk_meta`` tables and other public QI readers look up: ``...indexes.min/max``,
    ``...position-pattern.grid.ilength/jlength/xcenter/ulength...``), the pattern numbered
    ``left-to-right`` and not scanned back and forth (a QI map records every line in the
    same direction).  The pixel header is the real QI series' own ``header.properties``
    (``quantitative-imaging-series.header.position-index``, the QI settings) without its
    file-level lines.
    """
    lines = []
    for line in map_header.split("\n"):
        if line.startswith("jpk-data-file="):
            line = "jpk-data-file=spm-quantitative-image-data-file"
        elif line.startswith("type="):
            line = "type=quantitative-imaging-map"
        elif line.startswith("force-scan-map."):
            line = "quantitative-imaging-map." + line[len("force-scan-map.") :]
        if line.startswith("quantitative-imaging-map.position-pattern.back-and-forth="):
            line = "quantitative-imaging-map.position-pattern.back-and-forth=false"
            lines.append(line)
            line = "quantitative-imaging-map.position-pattern.numbering=left-to-right"
        lines.append(line)
    with zipfile.ZipFile(QI_SERIES_TEMPLATE) as z:
        series = z.read("header.properties").decode("latin-1")
    drop = ("jpk-data-file=", "file-format-version=", "file-format-features=")
    pixel = "\n".join(ln for ln in series.split("\n") if not ln.startswith(drop))
    return "\n".join(lines), pixel


def write_ac_qi_data(path: str | Path, ny: int, nx: int, **kwargs: Any) -> dict[str, Any]:
    """Write an ``ny`` × ``nx`` AC-mode ``.jpk-qi-data`` map (:func:`write_ac_force_map`'s
    pixels and channels; the QI file and pixel headers of :func:`_qi_headers`).

    No public ``.jpk-qi-data`` file exists: this is synthetic, built on the layout of the
    real force map and the real QI series (``docs/formats-jpk.md``).
    """
    return write_ac_force_map(path, ny, nx, qi=True, **kwargs)


def expand_shared(props: Mapping[str, str], shared: Mapping[str, str]) -> dict[str, str]:
    from tapgrowth.io.jpk import expand_shared as _expand

    return _expand(props, shared)
