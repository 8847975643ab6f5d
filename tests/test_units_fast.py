"""The fast paths of parse_quantity (a number, one SI prefix, the SI unit) and of
scale_to_si (a file header's unit) give exactly what pint gives, and everything else still
goes to pint."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tapgrowth.errors import TapgrowthError
from tapgrowth.units import (
    UnitError,
    _fast_factor,
    _pint_scale,
    _pint_value,
    parse_quantity,
    scale_to_si,
)

UNITS = ["m", "s", "Hz", "J", "N", "N/m", "m/s", "m/N", "Pa", "Pa*s"]
PREFIXES = list("fpnuµμmkMGT")


@given(
    mag=st.floats(1e-6, 1e6, allow_nan=False) | st.integers(0, 10**6),
    prefix=st.sampled_from(["", *PREFIXES]),
    unit=st.sampled_from(UNITS),
    space=st.sampled_from(["", " "]),
)
def test_fast_path_equals_pint_exactly(mag: float, prefix: str, unit: str, space: str) -> None:
    text = f"{mag!r}{space}{prefix}{unit}"
    assert _fast_factor(prefix + unit, unit) is not None
    assert parse_quantity(text, unit) == _pint_value(text, unit, "x")


@pytest.mark.parametrize(
    "text,unit,value",
    [("10parsec", "m", 3.0856775814671917e17), ("2 micron", "m", 2e-6), ("1 h", "s", 3600.0)],
)
def test_other_spellings_still_go_to_pint(text: str, unit: str, value: float) -> None:
    assert parse_quantity(text, unit) == pytest.approx(value, rel=1e-12)


def test_wrong_dimension_is_a_tapgrowth_error() -> None:
    with pytest.raises(UnitError) as info:
        parse_quantity("3s", "m", name="--free-amplitude")
    assert isinstance(info.value, TapgrowthError) and isinstance(info.value, ValueError)
    assert "--free-amplitude" in str(info.value)


HEADER_UNITS = ["m", "s", "V", "A", "Hz", "N", "N/m", "m/s", "Pa", "deg", "rad"]


@pytest.mark.parametrize("unit", HEADER_UNITS)
@pytest.mark.parametrize("prefix", ["", *PREFIXES])
def test_header_fast_path_equals_pint_exactly(prefix: str, unit: str) -> None:
    assert _fast_factor(prefix + unit, unit) is not None
    assert scale_to_si(prefix + unit, unit) == _pint_scale(prefix + unit, unit)


@pytest.mark.parametrize(
    "unit,si_unit,factor",
    [("um/s", "m/s", 1e-6), ("micron", "m", 1e-6), ("min", "s", 60.0), ("angstrom", "m", 1e-10)],
)
def test_other_header_units_still_go_to_pint(unit: str, si_unit: str, factor: float) -> None:
    assert _fast_factor(unit, si_unit) in (None, factor)
    assert scale_to_si(unit, si_unit) == pytest.approx(factor, rel=1e-12)
    with pytest.raises(UnitError, match="not convertible"):
        scale_to_si("ms", "m")  # millisecond, not millimetre-second
