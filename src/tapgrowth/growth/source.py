"""The source term shared by the map and the continuous model: what the tip does to the
sample when the sample's top is at z (Eqs. 2, 5, 7, 12).

Geometry.  The sample's top is at height z above its starting position (z = h − v_p t,
Eq. 14).  While z ≥ 0 the tip still reaches the sample at the bottom of each cycle and its
amplitude is limited by it: A = A_f − z (Eq. 2).  Once the retracting sample is below its
start (z < 0):

* ``continuation="physical"`` (default): the tip oscillates freely, A = A_f, and its lowest
  point is a gap s = −z above the sample; the residence follows that gap,
  τ_res/T = (1/π) arccos(1 − (d_c − s)/A_f), zero once s ≥ d_c.
* ``continuation="printed"``: Eq. 12 applied as printed, A = A_f − z > A_f.

Static force.  ``static_force="rectangular"``: the paper's F_ext τ_res/T (leading term of
Eq. 7), source J0·F_ext·τ_res/T.  ``"exact"``: the exact cycle average of Eq. 5 at amplitude A
and gap s, source J0·<F>.  ``"linearized"``: Eq. 15, (1/π)sqrt(2d_c/A_f)(1 + z/(2A_f)), the
equation the Appendix solves (used to check the analytical solution numerically).

Collapse.  When A ≤ d_c/2 (rectangular, linearized) the arccos of Eq. 12 has no value: the
tip never leaves the d_c-layer.  For the exact force the oscillation is extinguished at A ≤ 0.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from tapgrowth.physics.forces import cycle_average_force_scalar
from tapgrowth.physics.residence import residence_fraction_scalar

__all__ = ["CONTINUATIONS", "STATIC_FORCES", "derjaguin_scalar", "evaluate_source", "pack_source"]

STATIC_FORCES = {"rectangular": 0, "exact": 1, "linearized": 2}
CONTINUATIONS = {"physical": 0, "printed": 1}


# Layout of the packed source parameters ``sp`` (float64 array, SI):
SP_FREE_AMPLITUDE, SP_CUTOFF, SP_CONTACT, SP_HAMAKER_RADIUS, SP_GAIN, SP_DERJAGUIN_RADIUS = range(6)


@numba.njit(cache=True)
def derjaguin_scalar(height: float, tip_radius: float) -> float:
    """Sphere-sphere / sphere-plane force ratio R_p/(R + R_p) for a protuberance of height h
    under a tip of radius R, the cap of base Φ = 2R having R_p = (R² + h²)/(2h) (Sec. IV; the
    compiled twin of :func:`tapgrowth.physics.derjaguin_factor`).  1 for h ≤ 0 or R = 0."""
    if tip_radius <= 0.0 or height <= 0.0:
        return 1.0
    rp = (tip_radius * tip_radius + height * height) / (2.0 * height)
    return rp / (tip_radius + rp)


@numba.njit(cache=True)
def evaluate_source(
    z: float,
    h: float,
    sp: np.ndarray,
    static_mode: int,
    continuation: int,
) -> tuple[float, float, float, bool]:
    """Return ``(amplitude, residence_fraction, source_height, collapsed)`` at sample top z
    and protuberance height h.

    ``sp`` packs (A_f, d_c, a_0, H·R, gain, R_Derjaguin): ``gain`` is J0·F_ext [m] for the
    rectangular/linearized force and J0 [m/N] for the exact one; a positive Derjaguin radius
    multiplies the force by :func:`derjaguin_scalar` (h, R).  Past the collapse the residence is
    1 (τ_res = T) and the amplitude is clamped at its collapse value, so that a caller that goes
    on (``on_collapse="saturate"``) gets finite numbers.
    """
    free_amplitude = sp[0]
    cutoff = sp[1]
    gain = sp[4]
    if sp[5] > 0.0:
        gain = gain * derjaguin_scalar(h, sp[5])
    if continuation == 0 and z < 0.0:
        amp = free_amplitude
        gap = -z
    else:
        amp = free_amplitude - z
        gap = 0.0
    collapsed = False
    if static_mode == 1:
        if amp <= 0.0:
            collapsed = True
            amp = 0.0
        phi = residence_fraction_scalar(amp, cutoff, gap) if amp > 0.0 else 1.0
        favg = cycle_average_force_scalar(amp, sp[3], 1.0, sp[2], gap)
        return amp, phi, gain * favg, collapsed
    if gap == 0.0 and cutoff >= 2.0 * amp:
        collapsed = True
        amp = 0.5 * cutoff
    if static_mode == 2:
        phi = (
            math.sqrt(2.0 * cutoff / free_amplitude) / math.pi * (1.0 + z / (2.0 * free_amplitude))
        )
        if phi < 0.0:
            phi = 0.0
    else:
        phi = residence_fraction_scalar(amp, cutoff, gap)
    return amp, phi, gain * phi, collapsed


def pack_source(
    free_amplitude: float,
    cutoff: float,
    contact: float,
    hamaker_radius: float,
    gain: float,
    derjaguin_radius: float = 0.0,
) -> np.ndarray:
    """The ``sp`` array of :func:`evaluate_source` (SI values)."""
    return np.array(
        [free_amplitude, cutoff, contact, hamaker_radius, gain, derjaguin_radius], dtype=np.float64
    )
