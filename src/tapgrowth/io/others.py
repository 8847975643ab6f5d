"""AFM formats that tapgrowth recognises but does not read curves from, each refused in one line.

No maintained Python library reads an oscillation amplitude against Z from these files, and
the public example files of each are contact mode or images; so each reader here sniffs its
format from the content, lists what the file holds (channels, segments, images) and raises
:class:`~tapgrowth.errors.DataError` naming the format, the channels present and what would
be needed (an export, another format).  ``inspect`` shows the same description and exits 0.

===================  ==========================================================  ===========
name                 signature                                                   suffixes
===================  ==========================================================  ===========
``ardf``             ``ARDF`` at byte 8 (Asylum Research Data File)              .ardf
``nanoscope-image``  a NanoScope header without ``\\*Ciao force image list``      .000, .spm
``jpk-zip``          a zip with ``header.properties`` (JPK force/QI files)       .jpk-force…
``jpk-image``        TIFF with JPK private tags (32768–32999)                    .jpk
``park-tiff``        TIFF with Park Systems tag 50432                            .tiff
``ntmdt-mdt``        NT-MDT magic bytes ``01 b0 04 06``                          .mdt
``nanosurf-nid``     text header starting ``[DataSet]``                          .nid
``nanosurf-nhf``     HDF5 magic bytes and the ``.nhf`` suffix                    .nhf
``gwyddion``         ``GWYP`` magic                                              .gwy
``uff``              ``HE UFF_code`` (Universal Force File, text)                .uff
``ntmdt-text``       tab-separated decimal-comma numbers without a header        .txt
``afmworkshop-csv``  first line ``Force-Distance Curve``                          .csv
===================  ==========================================================  ===========

The ``jpk-zip`` entry comes after the JPK reader in the registry: it is reached only by a zip
with JPK headers that the JPK reader's sniffer declines (a variant it does not read), so that
a JPK file never gets "unknown format".
"""

from __future__ import annotations

import re
import struct
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tapgrowth.errors import DataError
from tapgrowth.io.ardf import ADVICE as ARDF_ADVICE
from tapgrowth.io.ardf import is_ardf
from tapgrowth.io.curves import CurveSet

__all__ = ["READERS", "describe_other"]

_HEAD = 1 << 16


def _head(p: Path, n: int = _HEAD) -> bytes:
    with open(p, "rb") as fh:
        return fh.read(n)


# ---------------------------------------------------------------- sniffers


def _ardf(p: Path) -> tuple[str, str]:
    if not is_ardf(p):
        raise DataError(f"{p}: not an ARDF file")
    return (
        "an Asylum Research ARDF force map; tapgrowth does not read ARDF (no maintained reader "
        "with a compatible licence)",
        ARDF_ADVICE,
    )


def _is_nanoscope_image(p: Path) -> bool:
    h = _head(p, 1 << 18)
    return h.startswith((b"\\*File list", b"?*File list", b"\\*EC File list")) and (
        b"\\*Ciao force image list" not in h
    )


def _is_jpk_zip(p: Path) -> bool:
    if _head(p, 4) != b"PK\x03\x04":
        return False
    with zipfile.ZipFile(p) as z:
        names = z.namelist()
    return "header.properties" in names or any(n.endswith("header.properties") for n in names)


def _tiff_tags(p: Path) -> set[int]:
    """Tag numbers of the first IFD of a TIFF file (empty if not a TIFF)."""
    h = _head(p, 1 << 20)
    if h[:4] == b"II*\x00":
        e = "<"
    elif h[:4] == b"MM\x00*":
        e = ">"
    else:
        return set()
    (ifd,) = struct.unpack(e + "I", h[4:8])
    if ifd + 2 > len(h):
        return set()
    (n,) = struct.unpack(e + "H", h[ifd : ifd + 2])
    tags = set()
    for i in range(min(n, 4096)):
        o = ifd + 2 + 12 * i
        if o + 2 > len(h):
            break
        tags.add(struct.unpack(e + "H", h[o : o + 2])[0])
    return tags


def _is_jpk_image(p: Path) -> bool:
    tags = _tiff_tags(p)
    return bool(tags) and (
        any(32768 <= t <= 32999 for t in tags) or p.suffix.lower() in (".jpk", ".jpk-qi-image")
    )


def _is_park(p: Path) -> bool:
    return 50432 in _tiff_tags(p)


def _is_mdt(p: Path) -> bool:
    return _head(p, 4) == b"\x01\xb0\x04\x06"


def _is_nid(p: Path) -> bool:
    return _head(p, 16).lstrip(b"\xef\xbb\xbf").startswith(b"[DataSet]")


def _is_nhf(p: Path) -> bool:
    return p.suffix.lower() == ".nhf" and _head(p, 8) == b"\x89HDF\r\n\x1a\n"


def _is_gwy(p: Path) -> bool:
    return _head(p, 4) in (b"GWYP", b"GWYO", b"GWYQ")


def _is_uff(p: Path) -> bool:
    return _head(p, 64).startswith(b"HE UFF_code")


_NTMDT_LINE = re.compile(rb"^-?\d+,\d+(?:\t-?\d+,\d+)+\s*$")


def _is_ntmdt_text(p: Path) -> bool:
    lines = _head(p, 4096).splitlines()[:-1][:20]  # the last line may be cut
    return len(lines) >= 3 and all(_NTMDT_LINE.match(x) for x in lines)


def _is_afmworkshop(p: Path) -> bool:
    return _head(p, 64).lstrip(b"\xef\xbb\xbf").startswith(b"Force-Distance Curve")


# ---------------------------------------------------------------- what each file holds


def _nanoscope_image(p: Path) -> tuple[str, str]:
    from tapgrowth.io.nanoscope import parse_header

    secs = parse_header(_head(p, 4 << 20), str(p))
    names = []
    for s in secs:
        if s.name.lower() == "ciao image list":
            v = s.value("Image Data")
            q = re.search(r'"([^"]*)"', v.text) if v else None
            names.append(q.group(1) if q else (v.text if v else "image"))
    scan = next((s for s in secs if s.name.lower() == "ciao scan list"), None)
    mode = (scan.get("Operating mode") if scan else None) or "unknown"
    return (
        f"images: {', '.join(names) or 'none'} (operating mode {mode})",
        "an image, not a force curve: record the curve in Force mode (a NanoScope force file "
        "with an Amplitude channel)",
    )


def _jpk_zip(p: Path) -> tuple[str, str]:
    with zipfile.ZipFile(p) as z:
        names = z.namelist()
    chans = sorted(
        {
            n.rsplit("/", 1)[-1].removesuffix(".dat")
            for n in names
            if "/channels/" in n and n.endswith(".dat")
        }
    )
    segs = {m.group(1) for n in names if (m := re.search(r"segments/(\d+)/", n))}
    curves = {m.group(1) for n in names if (m := re.match(r"index/(\d+)/", n))}
    kind = f"force map/QI series of {len(curves)} curves" if curves else "force file"
    need = (
        "an amplitude channel (AC mode)"
        if "amplitude" not in chans
        else "the JPK reader (tapgrowth.io.jpk)"
    )
    return (
        f"JPK {kind}: {len(segs)} segment(s); channels: {', '.join(chans) or 'none'}",
        f"no JPK reader is installed here, and growth curves need {need}",
    )


def _tiff(p: Path, what: str) -> tuple[str, str]:
    return (
        f"{what} (TIFF, {len(_tiff_tags(p))} tags)",
        "an image, not a force curve: export the amplitude-distance curve as a text table",
    )


def _mdt(p: Path) -> tuple[str, str]:
    h = _head(p, 64)
    size = struct.unpack("<I", h[4:8])[0] if len(h) >= 8 else 0
    frames = struct.unpack("<H", h[28:30])[0] + 1 if len(h) >= 30 else 0
    return (
        f"NT-MDT project: {frames} frame(s), {size} bytes of frames",
        "reading NT-MDT spectroscopy frames is not implemented: export the amplitude "
        "against Z from Nova as a text table with a header naming columns and units",
    )


def _nid(p: Path) -> tuple[str, str]:
    text = _head(p, 1 << 21).split(b"#!", 1)[0].decode("latin-1", "replace")
    frames: dict[str, list[str]] = {}
    frame = None
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("Frame="):
            frame = line.split("=", 1)[1]
        elif line.startswith("Dim2Name=") and frame is not None:
            frames.setdefault(frame, []).append(line.split("=", 1)[1])
    spec = {k: v for k, v in frames.items() if k.lower().startswith("spec")}
    shown = spec or frames
    desc = "; ".join(f"{k}: {', '.join(v)}" for k, v in shown.items())
    amp = any("amplitude" in c.lower() for v in spec.values() for c in v)
    need = (
        "reading Nanosurf spectroscopy amplitude is not implemented: export it as a text table"
        if amp
        else "no amplitude channel in the spectroscopy (contact mode): a dynamic-mode "
        "spectroscopy with an Amplitude channel against Z-Axis is needed"
    )
    return f"Nanosurf .nid: {desc or 'no frames'}", need


def _nhf(p: Path) -> tuple[str, str]:
    groups: list[str] = []
    try:
        import h5py

        with h5py.File(p, "r") as f:
            groups = [str(k) for k in f]
    except Exception:  # no h5py, or a damaged file: say what we know
        groups = []
    return (
        f"Nanosurf .nhf (HDF5): groups {', '.join(groups) or 'not listed'}",
        "reading Nanosurf .nhf spectroscopy is not implemented: export the amplitude against "
        "Z as a text table",
    )


def _gwy(p: Path) -> tuple[str, str]:
    h = _head(p, 1 << 22)
    titles = [
        m.group(1).decode("utf-8", "replace")
        for m in re.finditer(rb"/\d+/data/title\x00s([^\x00]*)\x00", h)
    ]
    graphs = {m.group(1) for m in re.finditer(rb"/0/graph/graph/(\d+)\x00", h)}
    return (
        f"Gwyddion container: images {', '.join(titles) or 'none'}; {len(graphs)} graph(s)",
        "a Gwyddion file holds images and graphs, not approach-retract segments: export the "
        "amplitude-distance graph from Gwyddion as a text table",
    )


def _uff(p: Path) -> tuple[str, str]:
    text = p.read_bytes()[: 1 << 20].decode("latin-1", "replace")
    seg: dict[str, dict[str, str]] = {}
    for m in re.finditer(r"^HE Recording_segment_(\d+)_(\w+?):\s*(.*?)\s*$", text, re.M):
        seg.setdefault(m.group(1), {})[m.group(2)] = m.group(3)
    parts = []
    cols: list[str] = []
    for _k, d in sorted(seg.items()):
        parts.append(f"{d.get('type', '?')} ({d.get('nb_point', '?')} pts)")
        for i in range(int(d.get("nb_col", "0") or 0)):
            t = d.get(f"col_{i}_title", "?")
            u = d.get(f"col_{i}_unit", "?")
            if f"{t} [{u}]" not in cols:
                cols.append(f"{t} [{u}]")
    amp = any("amplitude" in c.lower() for c in cols)
    return (
        f"Universal Force File: segments {', '.join(parts) or 'none'}; channels "
        f"{', '.join(cols) or 'none'}",
        "reading .uff amplitude columns is not implemented"
        if amp
        else "no amplitude channel (a contact-mode curve)",
    )


def _ntmdt_text(p: Path) -> tuple[str, str]:
    first = _head(p, 4096).splitlines()[0]
    n = len(first.split(b"\t"))
    return (
        f"NT-MDT text export: {n} unnamed columns (decimal comma, no header)",
        "the columns are not named: add a header line naming each column and its unit "
        "(e.g. 'z [nm]<TAB>amplitude [nm]') and a decimal point",
    )


def _afmworkshop(p: Path) -> tuple[str, str]:
    text = _head(p, 8192).decode("latin-1", "replace")
    cols = next((line for line in text.splitlines() if "," in line and "(" in line), "")
    names = [c.strip() for c in cols.split(",") if c.strip()]
    amp = any("ampl" in c.lower() for c in names)
    return (
        f"AFM Workshop force-distance csv: channels {', '.join(names) or 'none'}",
        "reading AFM Workshop amplitude columns is not implemented"
        if amp
        else "no amplitude channel (a contact-mode curve)",
    )


# ---------------------------------------------------------------- readers


_Spec = tuple[
    str, str, str, tuple[str, ...], Callable[[Path], bool], Callable[[Path], tuple[str, str]]
]
#: (name, reads, title, suffixes, sniffer, description)
_SPECS: tuple[_Spec, ...] = (
    (
        "ardf",
        "recognised, refused: export the curves as Igor .ibw",
        "Asylum Research ARDF force map",
        (".ardf",),
        is_ardf,
        _ardf,
    ),
    (
        "nanoscope-image",
        "recognised, refused: lists the image channels (an image, not a force curve)",
        "Bruker NanoScope image",
        (".000", ".spm"),
        _is_nanoscope_image,
        _nanoscope_image,
    ),
    (
        "jpk-zip",
        "recognised, refused when the JPK reader is absent: lists segments and channels",
        "JPK force file or QI series (zip), without the JPK reader",
        (".jpk-force", ".jpk-force-map", ".jpk-qi-series"),
        _is_jpk_zip,
        _jpk_zip,
    ),
    (
        "jpk-image",
        "recognised, refused: an image, not a force curve",
        "JPK image (TIFF)",
        (".jpk", ".jpk-qi-image"),
        _is_jpk_image,
        lambda p: _tiff(p, "JPK image"),
    ),
    (
        "park-tiff",
        "recognised, refused: an image, not a force curve",
        "Park Systems image (TIFF)",
        (".tiff", ".tif"),
        _is_park,
        lambda p: _tiff(p, "Park Systems image"),
    ),
    (
        "ntmdt-mdt",
        "recognised, refused: lists the frames; export the curve as a text table",
        "NT-MDT .mdt project",
        (".mdt",),
        _is_mdt,
        _mdt,
    ),
    (
        "nanosurf-nid",
        "recognised, refused: lists the spectroscopy channels (Deflection, Z-Axis Sensor, ...)",
        "Nanosurf .nid",
        (".nid",),
        _is_nid,
        _nid,
    ),
    (
        "nanosurf-nhf",
        "recognised, refused: lists the HDF5 groups; export the curve as a text table",
        "Nanosurf .nhf (HDF5)",
        (".nhf",),
        _is_nhf,
        _nhf,
    ),
    (
        "gwyddion",
        "recognised, refused: lists images and graphs; export the graph as a text table",
        "Gwyddion .gwy container",
        (".gwy",),
        _is_gwy,
        _gwy,
    ),
    (
        "uff",
        "recognised, refused: lists segments and channels (contact-mode curves)",
        "Universal Force File (text)",
        (".uff",),
        _is_uff,
        _uff,
    ),
    (
        "ntmdt-text",
        "recognised, refused: unnamed columns; add a header naming columns and units",
        "NT-MDT text export (no header)",
        (".txt",),
        _is_ntmdt_text,
        _ntmdt_text,
    ),
    (
        "afmworkshop-csv",
        "recognised, refused: lists the channels (Z-Sense, Force)",
        "AFM Workshop force-distance csv",
        (".csv",),
        _is_afmworkshop,
        _afmworkshop,
    ),
)


def describe_other(name: str, path: str | Path) -> dict[str, Any]:
    """What a recognised-only file holds and why it is refused (``inspect``)."""
    p = Path(path)
    spec = next((s for s in _SPECS if s[0] == name), None)
    if spec is None:
        raise DataError(f"{p}: no recogniser {name!r}")
    title = spec[2]
    try:
        holds, need = spec[5](p)
    except DataError:
        raise
    except Exception as exc:  # a damaged file of a recognised format
        raise DataError(f"{p}: {title}, but damaged ({type(exc).__name__}: {exc})") from None
    return {
        "file": str(p),
        "format": name,
        "title": title,
        "n_curves": 0,
        "channels": [],
        "holds": holds,
        "metadata": {},
        "curves": [],
        "usable": False,
        "reason": f"{p}: {holds}; not readable as a growth curve: {need}",
    }


def _make(spec: Any) -> Any:
    from tapgrowth.io.registry import NUMBERED_SUFFIXES, FunctionReader

    name, reads, title, suffixes, sniff, _what = spec
    if ".000" in suffixes:  # NanoScope images: every numbered suffix, as the force files
        suffixes = (*NUMBERED_SUFFIXES, *(s for s in suffixes if s not in NUMBERED_SUFFIXES))

    def read(p: Path, *, sensitivity: float | None = None, invert: bool | None = None) -> CurveSet:
        raise DataError(describe_other(name, p)["reason"])

    def describe(
        p: Path, *, sensitivity: float | None = None, invert: bool | None = None
    ) -> dict[str, Any]:
        return describe_other(name, p)

    return FunctionReader(
        name=name,
        title=title,
        suffixes=suffixes,
        reads=reads,
        extra=None,
        sniff_func=sniff,
        read_func=read,
        describe_func=describe,
        recognised_only=True,
    )


#: name -> reader, for the registry (one module holds several readers)
READERS: dict[str, Any] = {s[0]: _make(s) for s in _SPECS}
