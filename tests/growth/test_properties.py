"""Hypothesis properties of the growth models: bounds, signs, unit invariance, no NaN."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tapgrowth import GrowthParameters
from tapgrowth.growth import simulate
from tapgrowth.units import parse_quantity

params = st.builds(
    lambda af, s, tau, dc, vp: GrowthParameters().replace(
        free_amplitude=af,
        j0_fext=s,
        relaxation_time=tau,
        cutoff_distance=dc,
        piezo_velocity=vp,
        duration=2e-3,
    ),
    af=st.floats(2e-9, 60e-9),
    s=st.floats(0.0, 30e-9),
    tau=st.floats(20e-6, 500e-6),
    dc=st.floats(0.5e-9, 4e-9),
    vp=st.floats(0.0, 2e-6),
)

models = st.sampled_from(
    [
        ("map", {"reading": "literal"}),
        ("map", {"reading": "elapsed"}),
        ("map", {"reading": "kelvin-voigt"}),
        ("kv", {}),
        ("kv", {"static_force": "exact"}),
        ("map", {"reading": "elapsed", "continuation": "printed"}),
        ("linear", {}),
    ]
)


@settings(max_examples=60)
@given(p=params, m=models, saturate=st.booleans())
def test_bounds_and_signs(p, m, saturate):
    model, opts = m
    r = simulate(p, model, on_collapse="saturate" if saturate else "stop", **opts)
    for arr in (r.time, r.piezo, r.height, r.z, r.amplitude, r.residence_fraction):
        assert np.all(np.isfinite(arr))
    assert np.all((r.residence_fraction >= 0) & (r.residence_fraction <= 1))
    # an attractive force never pushes the surface down
    assert np.all(r.height >= -1e-20)
    assert np.all(np.diff(r.time) > 0)
    if opts.get("static_force") == "exact":  # the oscillation is extinguished at A = 0
        assert np.all(r.amplitude >= 0)
    else:  # the arccos of Eq. 12 has a value down to A = d_c/2
        assert np.all(r.amplitude >= p.tip.cutoff_distance / 2 * (1 - 1e-12))
    s = r.summary
    assert (
        s.min_amplitude <= p.experiment.free_amplitude * (1 + 1e-12)
        or opts.get("continuation") == "printed"
    )
    if s.collapsed:
        assert np.isfinite(s.collapse_time) and s.collapse_cycle >= 0


UNITS = st.sampled_from([("nm", 1e9), ("um", 1e6), ("pm", 1e12), ("angstrom", 1e10)])


@settings(max_examples=25)
@given(af_nm=st.floats(5, 40), u=UNITS, tu=st.sampled_from([("us", 1e6), ("ms", 1e3), ("s", 1)]))
def test_invariant_under_input_units(af_nm, u, tu):
    unit, per_m = u
    tunit, per_s = tu
    af_text = f"{af_nm * 1e-9 * per_m!r}{unit}"
    tau_text = f"{143e-6 * per_s!r}{tunit}"
    a = GrowthParameters().replace(
        free_amplitude=parse_quantity(af_text, "m"), relaxation_time=parse_quantity(tau_text, "s")
    )
    b = GrowthParameters().replace(free_amplitude=af_nm * 1e-9, relaxation_time=143e-6)
    ra, rb = simulate(a, "kv"), simulate(b, "kv")
    assert (
        abs(ra.summary.min_amplitude - rb.summary.min_amplitude) <= 1e-9 * rb.summary.min_amplitude
    )
