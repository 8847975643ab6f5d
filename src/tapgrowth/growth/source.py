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

import numpy as np
from numpy.typing import NDArray

from tapgrowth._jit import numba
from tapgrowth.physics.forces import cycle_average_force_scalar, derjaguin_factor_scalar
from tapgrowth.physics.residence import (
    residence_fraction_linear_scalar,
    residence_fraction_scalar,
)
from tapgrowth.physics.rheology import (
    cylinder_compliance_factor,
    cylinder_compliance_factor_scalar,
)

__all__ = [
    "CONTINUATIONS",
    "STATIC_FORCES",
    "cylinder_compliance_factor",
    "evaluate_source",
    "pack_source",
]

STATIC_FORCES = {"rectangular": 0, "exact": 1, "linearized": 2}
CONTINUATIONS = {"physical": 0, "printed": 1}


# Layout of the packed source parameters ``sp`` (float64 array, SI), read by name:
(
    SP_FREE_AMPLITUDE,
    SP_CUTOFF,
    SP_CONTACT,
    SP_HAMAKER_RADIUS,
    SP_GAIN,
    SP_DERJAGUIN_RADIUS,
    SP_DERJAGUIN_DIAMETER,
    SP_CYLINDER_DIAMETER,
) = range(8)
N_SP = 8


@numba.njit(cache=True, inline="always")
def _gain(h: float, sp: np.ndarray) -> float:  # pragma: no cover - compiled
    """The source's gain at protuberance height h: ``sp[SP_GAIN]`` times the Derjaguin factor
    and the cylinder compliance factor where those are switched on (see
    :func:`evaluate_source`)."""
    gain: float = sp[SP_GAIN]
    if sp[SP_DERJAGUIN_RADIUS] > 0.0:
        gain = gain * derjaguin_factor_scalar(h, sp[SP_DERJAGUIN_RADIUS], sp[SP_DERJAGUIN_DIAMETER])
    if sp[SP_CYLINDER_DIAMETER] > 0.0:
        gain = gain * cylinder_compliance_factor_scalar(h, sp[SP_CYLINDER_DIAMETER])
    return float(gain)


@numba.njit(cache=True, inline="always")
def evaluate_source(
    z: float,
    h: float,
    sp: np.ndarray,
    static_mode: int,
    continuation: int,
) -> tuple[float, float, float, bool]:
    """Return ``(amplitude, residence_fraction, source_height, collapsed)`` at sample top z
    and protuberance height h.

    ``sp`` packs (A_f, d_c, a_0, H·R, gain, R_Derjaguin, Φ_Derjaguin, Φ_cylinder) at the
    ``SP_*`` indices:
    ``gain`` is J0·F_ext [m] for the rectangular/linearized force and J0 [m/N] for the exact
    one; a positive Derjaguin radius R multiplies the force by
    :func:`tapgrowth.physics.derjaguin_factor_scalar` (h, R, Φ); a positive cylinder diameter
    Φ multiplies the compliance by 1 + h/Φ
    (:func:`tapgrowth.physics.cylinder_compliance_factor_scalar`).  Past the
    collapse the residence is 1 (τ_res = T) and the amplitude is clamped at its collapse
    value, so that a caller that goes on (``on_collapse="saturate"``) gets finite numbers.
    """
    free_amplitude = sp[SP_FREE_AMPLITUDE]
    cutoff = sp[SP_CUTOFF]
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
        favg = cycle_average_force_scalar(amp, sp[SP_HAMAKER_RADIUS], 1.0, sp[SP_CONTACT], gap)
        return amp, phi, _gain(h, sp) * favg, collapsed
    if gap == 0.0 and cutoff >= 2.0 * amp:
        collapsed = True
        amp = 0.5 * cutoff
    if static_mode == 2:
        phi = residence_fraction_linear_scalar(z, free_amplitude, cutoff)
        if phi < 0.0:
            phi = 0.0
    else:
        phi = residence_fraction_scalar(amp, cutoff, gap)
    if phi == 0.0:  # out of reach: no force, whatever the geometry (the common case once retracted)
        return amp, phi, sp[SP_GAIN] * phi, collapsed
    return amp, phi, _gain(h, sp) * phi, collapsed


def pack_source(
    free_amplitude: float,
    cutoff: float,
    contact: float,
    hamaker_radius: float,
    gain: float,
    derjaguin_radius: float = 0.0,
    derjaguin_diameter: float | None = None,
    cylinder_diameter: float = 0.0,
) -> NDArray[np.float64]:
    """The ``sp`` array of :func:`evaluate_source` (SI values); the Derjaguin cap's base
    diameter Φ defaults to 2R (Sec. IV)."""
    sp = np.empty(N_SP)
    sp[SP_FREE_AMPLITUDE] = free_amplitude
    sp[SP_CUTOFF] = cutoff
    sp[SP_CONTACT] = contact
    sp[SP_HAMAKER_RADIUS] = hamaker_radius
    sp[SP_GAIN] = gain
    sp[SP_DERJAGUIN_RADIUS] = derjaguin_radius
    sp[SP_DERJAGUIN_DIAMETER] = (
        2.0 * derjaguin_radius if derjaguin_diameter is None else derjaguin_diameter
    )
    sp[SP_CYLINDER_DIAMETER] = cylinder_diameter
    return sp
