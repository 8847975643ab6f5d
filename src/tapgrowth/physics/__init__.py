"""Physics: one function per equation of the paper, SI units, the equation in each docstring.

A formula the compiled models need is written once, as a compiled scalar ``NAME_scalar``
(numba, ``cache=True``) that the growth and dynamics kernels call; its array form ``NAME`` is
derived from it (a ``numba.vectorize`` ufunc calling the scalar, plus the array function's
checks).  tests/physics/test_scalar_forms.py checks every ``*_scalar`` of ``__all__`` against
its array form.

Where a kernel needs a formula in its own units, it calls a ``*_prescaled_scalar`` of the
module (:func:`~tapgrowth.physics.forces.vdw_force_prescaled_scalar`, its derivative,
:func:`~tapgrowth.physics.forces.hertz_force_prescaled_scalar` and the JKR load, its adhesive
part and indentation, ``jkr_*_prescaled_scalar``), written in the operation order the kernel
uses so that its results keep their bits.  Eq. 4 has one such form, which the SI
scalar calls; the Hertz term and the Appendix's P
(:func:`~tapgrowth.physics.residence.linear_static_height_scalar` against J_0 F_ext times
Eq. 15) round differently in their two uses, so both spellings are kept, each docstring says
why, and the test checks that they agree to 1e-15.

Imports nothing of the package but :mod:`tapgrowth.params`, :mod:`tapgrowth.units` and
:mod:`tapgrowth.errors`.
"""

from tapgrowth.physics.forces import (
    cycle_average_force,
    cycle_average_force_scalar,
    derjaguin_factor,
    derjaguin_factor_linear,
    derjaguin_factor_linear_scalar,
    derjaguin_factor_scalar,
    dmt_contact_force,
    dmt_contact_force_scalar,
    jkr_indentation,
    jkr_indentation_scalar,
    jkr_load,
    jkr_load_scalar,
    vdw_force,
    vdw_force_scalar,
    vdw_force_time,
    vdw_force_time_scalar,
)
from tapgrowth.physics.oscillator import (
    adiabatic_rate_limits,
    free_amplitude,
    free_amplitude_scalar,
    free_phase,
    free_phase_scalar,
    ring_down_time,
)
from tapgrowth.physics.residence import (
    fourier_coefficients,
    fourier_coefficients_printed,
    fourier_series,
    linear_static_height,
    linear_static_height_scalar,
    rectangular_pulse,
    residence_fraction,
    residence_fraction_linear,
    residence_fraction_linear_scalar,
    residence_fraction_scalar,
)
from tapgrowth.physics.rheology import (
    compliance_from_modulus,
    creep_compliance,
    creep_compliance_scalar,
    cylinder_compliance_factor,
    cylinder_compliance_factor_scalar,
    cylinder_stiffness,
    hereditary_height,
    modulus_from_product,
    sls_creep_compliance,
    sls_creep_compliance_scalar,
    step_response_height,
    step_response_height_scalar,
)

__all__ = [
    "adiabatic_rate_limits",
    "compliance_from_modulus",
    "creep_compliance",
    "creep_compliance_scalar",
    "cycle_average_force",
    "cycle_average_force_scalar",
    "cylinder_compliance_factor",
    "cylinder_compliance_factor_scalar",
    "cylinder_stiffness",
    "derjaguin_factor",
    "derjaguin_factor_linear",
    "derjaguin_factor_linear_scalar",
    "derjaguin_factor_scalar",
    "dmt_contact_force",
    "dmt_contact_force_scalar",
    "fourier_coefficients",
    "fourier_coefficients_printed",
    "fourier_series",
    "free_amplitude",
    "free_amplitude_scalar",
    "free_phase",
    "free_phase_scalar",
    "hereditary_height",
    "jkr_indentation",
    "jkr_indentation_scalar",
    "jkr_load",
    "jkr_load_scalar",
    "linear_static_height",
    "linear_static_height_scalar",
    "modulus_from_product",
    "rectangular_pulse",
    "residence_fraction",
    "residence_fraction_linear",
    "residence_fraction_linear_scalar",
    "residence_fraction_scalar",
    "ring_down_time",
    "sls_creep_compliance",
    "sls_creep_compliance_scalar",
    "step_response_height",
    "step_response_height_scalar",
    "vdw_force",
    "vdw_force_scalar",
    "vdw_force_time",
    "vdw_force_time_scalar",
]
