"""Physics: one function per equation of the paper, SI units, the equation in each docstring.

Imports nothing of the package but :mod:`tapgrowth.params`, :mod:`tapgrowth.units` and
:mod:`tapgrowth.errors`.
"""

from tapgrowth.physics.forces import (
    cycle_average_force,
    derjaguin_factor,
    derjaguin_factor_linear,
    dmt_contact_force,
    vdw_force,
    vdw_force_time,
)
from tapgrowth.physics.oscillator import (
    adiabatic_rate_limits,
    free_amplitude,
    free_phase,
    ring_down_time,
)
from tapgrowth.physics.residence import (
    fourier_coefficients,
    fourier_coefficients_printed,
    fourier_series,
    rectangular_pulse,
    residence_fraction,
    residence_fraction_linear,
)
from tapgrowth.physics.rheology import (
    compliance_from_modulus,
    creep_compliance,
    cylinder_stiffness,
    hereditary_height,
    modulus_from_product,
    sls_creep_compliance,
    step_response_height,
)

__all__ = [
    "adiabatic_rate_limits",
    "compliance_from_modulus",
    "creep_compliance",
    "cycle_average_force",
    "cylinder_stiffness",
    "derjaguin_factor",
    "derjaguin_factor_linear",
    "dmt_contact_force",
    "fourier_coefficients",
    "fourier_coefficients_printed",
    "fourier_series",
    "free_amplitude",
    "free_phase",
    "hereditary_height",
    "modulus_from_product",
    "rectangular_pulse",
    "residence_fraction",
    "residence_fraction_linear",
    "ring_down_time",
    "sls_creep_compliance",
    "step_response_height",
    "vdw_force",
    "vdw_force_time",
]
