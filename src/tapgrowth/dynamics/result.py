"""Result types of the time-domain simulator: frozen dataclasses of float64 arrays (SI)."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth import __version__

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    import xarray as xr
    from matplotlib.axes import Axes

    from tapgrowth.dynamics.system import TappingSystem

__all__ = ["CurveResult", "RampResult"]

# field -> (unit, description); shared by both result types
_CHANNELS: dict[str, tuple[str, str]] = {
    "zc": ("m", "rest-position distance to the undeformed surface (mean over the block)"),
    "amplitude": ("m", "first-harmonic amplitude (lock-in)"),
    "phase_deg": ("deg", "phase lag behind the drive (90° free at resonance)"),
    "mean_deflection": ("m", "mean tip deflection"),
    "min_gap": ("m", "minimum tip-sample gap"),
    "max_force": (
        "N",
        "the signed tip-sample force of largest magnitude, on the tip (+ repulsive): the "
        "adhesion (negative) where it outweighs the repulsion; the literature's peak force is "
        "peak_repulsive_force",
    ),
    "peak_repulsive_force": (
        "N",
        "the largest signed tip-sample force on the tip (+ repulsive), max F_ts over the "
        "demodulated periods: the peak force of the literature (López-Guerra & Solares' "
        "peakF = max(F)); negative where the force never turns repulsive",
    ),
    "dissipated_energy": (
        "J",
        "energy dissipated per cycle in the tip-sample interaction, −∮F_ts dz",
    ),
    "virial": ("N*m", "virial (1/T)∫F_ts z dt"),
    "height": ("m", "mean surface height h"),
    "drive_energy": ("J", "energy input by the drive per cycle"),
    "damping_energy": ("J", "energy dissipated by the cantilever damping per cycle"),
    "sample_force": ("N", "mean force on the sample (+ upward/attractive)"),
    "attractive_force": ("N", "mean attractive part of the force on the sample"),
    "residence_fraction": ("", "fraction of time with gap ≤ d_c (τ_res/T of Eq. 6)"),
    "contact_fraction": ("", "fraction of time in contact (gap ≤ a0)"),
}
# channels present for some surfaces only (None otherwise): not in units()
_OPTIONAL_CHANNELS = {
    "indentation_onset": (
        "m",
        "generalized-Maxwell surface only: the largest depth of the tip below the surface "
        "where each contact began",
    ),
}


_ALL = {**_CHANNELS, **_OPTIONAL_CHANNELS}


def _table(obj: Any, skip: tuple[str, ...] = ()) -> dict[str, NDArray[Any]]:
    out: dict[str, NDArray[Any]] = {}
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, np.ndarray) and f.name not in skip:
            out[f.name] = v
    return out


@dataclass(frozen=True)
class _Channels:
    zc: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    phase_deg: NDArray[np.float64]
    mean_deflection: NDArray[np.float64]
    min_gap: NDArray[np.float64]
    max_force: NDArray[np.float64]
    dissipated_energy: NDArray[np.float64]
    virial: NDArray[np.float64]
    height: NDArray[np.float64]
    drive_energy: NDArray[np.float64]
    damping_energy: NDArray[np.float64]
    sample_force: NDArray[np.float64]
    attractive_force: NDArray[np.float64]
    residence_fraction: NDArray[np.float64]
    contact_fraction: NDArray[np.float64]
    peak_repulsive_force: NDArray[np.float64]
    # the generalized-Maxwell surface's indentation (None for the other surfaces, whose
    # indentation a0 − min gap derives from the channels: see ``max_indentation``)
    indentation_onset: NDArray[np.float64] | None = None

    def max_indentation(self, contact_distance: float) -> NDArray[np.float64]:
        """The largest indentation [m] below the surface under the tip, per row: for the
        generalized-Maxwell surface the depth below the surface where the contact began
        (``indentation_onset``), otherwise max(0, a0 − min gap) with a0 =
        ``contact_distance`` [m]."""
        if self.indentation_onset is not None:
            return self.indentation_onset
        return np.maximum(contact_distance - self.min_gap, 0.0)

    @staticmethod
    def units() -> dict[str, tuple[str, str]]:
        """``{channel: (unit, description)}``."""
        return dict(_CHANNELS)


@dataclass(frozen=True)
class CurveResult(_Channels):
    """A stepwise approach-retract curve: one row per distance point, SI units.

    ``direction`` is ``"approach"`` (zc decreasing) or ``"retract"``; the state is carried from
    point to point, so a bistable region shows the branch the history selects.
    """

    direction: NDArray[np.str_] = field(default_factory=lambda: np.array([], dtype=str))
    system: TappingSystem | None = None
    version: str = __version__

    def to_dataframe(self) -> pd.DataFrame:
        """A pandas DataFrame, one column per channel (SI units, named in ``attrs``)."""
        import pandas as pd

        df = pd.DataFrame(_table(self))
        df.attrs["units"] = {
            k: u for k, (u, _) in _ALL.items() if k in _CHANNELS or k in df.columns
        }
        return df

    def to_xarray(self) -> xr.Dataset:
        """An xarray Dataset on the dimension ``point`` with ``zc`` and ``direction`` as
        coordinates; units in each variable's attrs."""
        import xarray as xr

        data = {
            k: ("point", v, {"units": _ALL[k][0], "long_name": _ALL[k][1]})
            for k, v in _table(self, ("zc", "direction")).items()
        }
        return xr.Dataset(
            data,
            coords={
                "zc": ("point", self.zc, {"units": "m"}),
                "direction": ("point", self.direction),
            },
            attrs={"tapgrowth_version": self.version},
        )

    def points(self) -> list[dict[str, Any]]:
        """The rows of the CLI's ``--json`` (SI; NaN where undefined)."""
        a0 = self.system.tip.contact_distance if self.system is not None else 0.0
        depth = self.max_indentation(a0)
        rows = []
        for i in range(self.zc.size):
            rows.append(
                {
                    "zc_m": float(self.zc[i]),
                    "direction": str(self.direction[i]),
                    "amplitude_m": float(self.amplitude[i]),
                    "phase_deg": float(self.phase_deg[i]),
                    "mean_deflection_m": float(self.mean_deflection[i]),
                    "min_gap_m": float(self.min_gap[i]),
                    "max_force_N": float(self.max_force[i]),
                    "peak_repulsive_force_N": float(self.peak_repulsive_force[i]),
                    "dissipated_energy_J": float(self.dissipated_energy[i]),
                    "height_m": float(self.height[i]),
                    "max_indentation_m": float(depth[i]),
                    "virial_J": float(self.virial[i]),
                }
            )
        return rows

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Any:
        """Amplitude and phase against zc (delegates to :mod:`tapgrowth.plotting.dynamics`)."""
        from tapgrowth.plotting.dynamics import plot_curve

        return plot_curve(self, ax=ax, **kwargs)


@dataclass(frozen=True)
class RampResult(_Channels):
    """A continuous piezo ramp: one row per drive cycle, SI units; ``time`` [s] is the end of
    each cycle, ``piezo`` [m] the sample retraction at the cycle's middle, ``height_end`` [m] the
    surface height at the cycle's end."""

    time: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    piezo: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    height_end: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    system: TappingSystem | None = None
    velocity: float = 0.0
    version: str = __version__

    def to_dataframe(self) -> pd.DataFrame:
        """A pandas DataFrame, one row per cycle (SI)."""
        import pandas as pd

        df = pd.DataFrame(_table(self))
        df.attrs["units"] = {
            k: u for k, (u, _) in _ALL.items() if k in _CHANNELS or k in df.columns
        }
        return df

    def to_xarray(self) -> xr.Dataset:
        """An xarray Dataset on the dimension ``time``."""
        import xarray as xr

        data = {
            k: ("time", v, {"units": _ALL.get(k, ("m", ""))[0]})
            for k, v in _table(self, ("time",)).items()
        }
        return xr.Dataset(
            data,
            coords={"time": ("time", self.time, {"units": "s"})},
            attrs={"tapgrowth_version": self.version, "velocity_m_per_s": self.velocity},
        )

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Any:
        """Amplitude against time (delegates to :mod:`tapgrowth.plotting.dynamics`)."""
        from tapgrowth.plotting.dynamics import plot_ramp

        return plot_ramp(self, ax=ax, **kwargs)
