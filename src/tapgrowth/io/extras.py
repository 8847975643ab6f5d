"""Readers built on maintained libraries, installed as extras.

* Nanonis spectroscopy ``.dat`` (Z spectroscopy with an amplitude channel) through
  ``nanonis-xarray`` (``pip install nanonis-xarray``).  The forward sweep (the file's row
  order) and the backward sweep (reversed into acquisition order) are the two segments of a
  repetition, each repetition a curve.  Which of them is the approach is decided, not
  assumed (:func:`sweep_kinds`): from the channels whose relation to the gap is monotonic
  where the data show a clear trend (the tunnelling current's magnitude and |Δf| rise as the
  tip nears the surface, an AM amplitude falls), else from the Z channel's sign convention
  (Nanonis Z is the tip height: positive away from the sample, so the sweep along which Z
  decreases is the approach).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tapgrowth.errors import DataError, MissingExtraError
from tapgrowth.io.curves import Curve, CurveMetadata, CurveSet, Segment
from tapgrowth.units import UnitError, scale_to_si

__all__ = ["READER", "read_nanonis", "sweep_kinds"]

#: Channels whose trend along a sweep says whether the tip nears the surface, with the sign
#: of that trend as the gap closes: the tunnelling current's magnitude rises exponentially
#: (|I| ∝ exp(−2κd), Binnig & Rohrer, Helv. Phys. Acta 55, 726 (1982)), the FM frequency
#: shift's magnitude rises in the attractive regime (Giessibl, Rev. Mod. Phys. 75, 949
#: (2003), Sec. V), an AM amplitude falls as the tip engages (García & Pérez, Surf. Sci.
#: Rep. 47, 197 (2002), Sec. 4).  An amplitude held by an amplitude controller (FM) is flat
#: and says nothing, which the trend threshold below takes care of.
_GAP_CHANNELS: tuple[tuple[str, str, int], ...] = (
    ("current", "|current|", +1),
    ("frequency_shift", "|frequency shift|", +1),
    ("amplitude", "amplitude", -1),
)
#: A channel's trend counts only if |Spearman ρ| against the sample index reaches this: a
#: clear monotonic change over the sweep, not noise about a regulated value.
_TREND_MIN = 0.8


def _unit(var: Any) -> str:
    return str(var.attrs.get("units", "") or "")


def _spearman_with_index(y: np.ndarray) -> float:
    """Spearman's rank correlation of ``y`` (finite samples) with its sample index."""
    y = y[np.isfinite(y)]
    if y.size < 3 or np.ptp(y) == 0:
        return 0.0
    ranks = np.empty(y.size)
    ranks[np.argsort(y, kind="stable")] = np.arange(y.size)
    idx = np.arange(y.size, dtype=np.float64)
    return float(np.corrcoef(idx, ranks)[0, 1])


def sweep_kinds(z: np.ndarray, trends: dict[str, np.ndarray] | None = None) -> tuple[str, str, str]:
    """The kinds of the (forward, backward) sweeps of a Nanonis Z spectroscopy, and why.

    ``z`` is the Z axis in the forward sweep's order [m]; ``trends`` maps a name of
    :data:`_GAP_CHANNELS` (``current``, ``frequency_shift``, ``amplitude``) to that channel
    along the forward sweep (any unit).  Each channel with a clear monotonic trend
    (|Spearman ρ| ≥ 0.8) votes: the forward sweep nears the surface if |I| or |Δf| rises, or
    the amplitude falls, along it.  Unanimous votes decide; without any (or if they
    disagree) the Z convention decides: Nanonis Z is the tip height, positive away from the
    sample (the Z-controller's TipLift is a positive lift; ``Z rel`` is Z minus Z at the
    start), so the sweep along which Z decreases is the approach.  Returns
    ``(forward kind, backward kind, basis)``, the basis a sentence for the metadata.
    """
    dz = float(z[-1] - z[0]) if z.size > 1 else 0.0
    by_z = None if dz == 0 or not np.isfinite(dz) else dz < 0
    votes: list[tuple[str, bool]] = []
    for name, label, sign in _GAP_CHANNELS:
        y = (trends or {}).get(name)
        if y is None:
            continue
        y = np.abs(y) if label.startswith("|") else np.asarray(y)
        rho = _spearman_with_index(np.asarray(y, dtype=np.float64))
        if abs(rho) >= _TREND_MIN:
            rises = rho > 0
            votes.append((f"{label} {'rises' if rises else 'falls'}", rises == (sign > 0)))
    z_text = (
        "Z constant"
        if by_z is None
        else f"Z {'decreases' if by_z else 'increases'} (Nanonis Z: tip height, + away)"
    )
    if votes and len({v for _, v in votes}) == 1:
        nears = votes[0][1]
        why = ", ".join(t for t, _ in votes)
        if by_z is not None and by_z != nears:
            why += f"; against the Z convention ({z_text})"
        else:
            why += f"; {z_text}"
    elif by_z is not None:
        nears = by_z
        why = z_text + (
            " (the channels disagree: " + ", ".join(t for t, _ in votes) + ")" if votes else ""
        )
    else:
        nears = True
        why = "no direction in Z or the channels: forward taken as the approach"
    kinds = ("approach", "retract") if nears else ("retract", "approach")
    return kinds[0], kinds[1], f"forward sweep = {kinds[0]}: {why}"


def read_nanonis(path: str | Path) -> CurveSet:
    """Read a Nanonis Z-spectroscopy ``.dat`` file (needs nanonis-xarray)."""
    try:
        import nanonis_xarray
    except ImportError:
        raise MissingExtraError("nanonis-xarray", "nanonis") from None
    p = Path(path)
    src = str(p)
    try:
        ds = nanonis_xarray.read_dat(p, quantify_vars=False, squeeze=False)
    except Exception as exc:  # the library raises several types on malformed files
        raise DataError(f"{src}: not a readable Nanonis .dat file ({exc})") from None
    zname = next(iter(ds.indexes)) if ds.indexes else None
    names = [str(n) for n in ds.data_vars]
    amp = next((n for n in names if n.startswith("amplitude")), None)
    if amp is None or zname is None:
        found = ", ".join(f"{n} [{_unit(ds[n])}]" for n in names)
        raise DataError(f"{src}: no amplitude channel; channels found: {found}")
    try:
        zs = scale_to_si(_unit(ds[zname]) or "m", "m")
        a_unit = _unit(ds[amp]) or "m"
        a_si = "V" if a_unit == "V" else "m"
        a_scale = scale_to_si(a_unit, a_si)
    except UnitError as exc:
        raise DataError(f"{src}: {exc}") from None
    phase = next((n for n in names if n.startswith("phase")), None)
    z = np.asarray(ds[zname].values, dtype=np.float64) * zs
    directions = [str(d) for d in ds["direction"].values]
    # the direction of the forward sweep, from its trends averaged over the repetitions
    trends: dict[str, np.ndarray] = {}
    if "fw" in directions:
        for name, _, _ in _GAP_CHANNELS:
            if name in names:
                fw = np.asarray(ds[name].sel(direction="fw").transpose(zname, ...).values)
                with np.errstate(all="ignore"):
                    if np.any(np.isfinite(fw)):
                        trends[name] = np.nanmean(fw.reshape(fw.shape[0], -1), axis=1)
    fw_kind, bw_kind, basis = sweep_kinds(z, trends)
    curves = []
    for k, sweep in enumerate(ds["sweep"].values):
        segs = []
        for direction, kind in (("fw", fw_kind), ("bw", bw_kind)):
            if direction not in directions:
                continue
            sel = {"sweep": sweep, "direction": direction}
            a = np.asarray(ds[amp].sel(sel).values, dtype=np.float64) * a_scale
            if not np.any(np.isfinite(a)):
                continue
            order = slice(None) if direction == "fw" else slice(None, None, -1)
            ph = None
            if phase is not None:
                ph = np.asarray(ds[phase].sel(sel).values, dtype=np.float64)
                ph = ph * scale_to_si(_unit(ds[phase]) or "rad", "rad")
                ph = ph[order]
            segs.append(
                Segment(
                    kind=kind,
                    piezo=z[order],
                    amplitude=a[order],
                    amplitude_unit=a_si,
                    phase=ph,
                    metadata={"nanonis.sweep": direction, "nanonis.direction": basis},
                )
            )
        md = CurveMetadata(
            source=src,
            format="nanonis",
            header={k2: str(v) for k2, v in ds.attrs.get("header", {}).items()},
        )
        c = Curve(index=k, segments=tuple(segs), metadata=md, label=str(sweep))
        c.validate()
        curves.append(c)
    return CurveSet(source=src, format="nanonis", curves=tuple(curves))


# ---------------------------------------------------------------- the reader of the registry


def _sniff(path: Path) -> bool:
    """A Nanonis spectroscopy header: ``Experiment<TAB>`` near the top, a ``[DATA]`` line."""
    with open(path, "rb") as fh:
        head = fh.read(1 << 16)
    return b"Experiment\t" in head[:200] and b"[DATA]" in head


def _read(path: Path, *, sensitivity: float | None = None, invert: bool | None = None) -> CurveSet:
    cs = read_nanonis(path)
    if invert:
        cs = cs.map(lambda c: c.inverted())
    return cs.calibrated(sensitivity) if sensitivity is not None else cs


def _reader() -> Any:
    from tapgrowth.io.registry import FunctionReader

    return FunctionReader(
        name="nanonis",
        title="Nanonis spectroscopy .dat",
        suffixes=(".dat",),
        reads="Z spectroscopy: amplitude, phase against Z; forward and backward sweeps, "
        "approach and retract told by |current|, |Δf|, amplitude trends or Z (tip height), "
        "every repetition",
        extra="nanonis",
        sniff_func=_sniff,
        read_func=_read,
    )


#: the registry's reader of this format (:mod:`tapgrowth.io.registry`)
READER = _reader()
