"""Unit parsing at the edges."""

from __future__ import annotations

import pytest

from tapgrowth.units import UnitError, format_si, parse_quantity, scale_to_si


@pytest.mark.parametrize(
    "text,unit,value",
    [
        ("10nm", "m", 10e-9),
        ("143us", "s", 143e-6),
        ("400nm/s", "m/s", 400e-9),
        ("292.57kHz", "Hz", 292570.0),
        ("5e-20J", "J", 5e-20),
        ("0.5", "m", 0.5),
        ("3 nm", "m", 3e-9),
        ("1 um", "m", 1e-6),
        ("40 N/m", "N/m", 40.0),
        ("2 nN", "N", 2e-9),
    ],
)
def test_parse(text, unit, value):
    assert parse_quantity(text, unit) == pytest.approx(value, rel=1e-15)


def test_exact_decimal_for_prefixes():
    assert parse_quantity("3nm", "m") == 3e-9  # not 3.0000000000000004e-09


@pytest.mark.parametrize("text", ["10s", "abc", "", "10 furlongs/fortnight", "nan nm"])
def test_bad(text):
    with pytest.raises(UnitError):
        parse_quantity(text, "m", name="--free-amplitude")


def test_scale_and_format():
    assert scale_to_si("nm", "m") == pytest.approx(1e-9)
    with pytest.raises(UnitError):
        scale_to_si("V", "m")
    assert format_si(1.5e-8, "m") == "15 nm"
