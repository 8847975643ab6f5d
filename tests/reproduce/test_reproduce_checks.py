"""paper_checks.csv: the columns, the paper's printed numbers, and the known findings.

The expected paper values below are typed from the paper (PRB 59, 2407), and the expected
computed values are recomputed here from first principles, independently of the package.
"""

from __future__ import annotations

import csv
import math

import pytest

from tapgrowth.reproduce import ReproduceReport
from tapgrowth.reproduce.checks import COLUMNS, general_checks, rounds_to

# id: (paper value as printed, independent computation, agrees)
NU_R, Q, NU = 293.23e3, 450.0, 292.57e3
H, R = 5e-20, 10e-9
KNOWN = {
    "secIIIA-tau": (4.9e-4, 2 * Q / (2 * math.pi * NU_R), True),
    "secIIB-beta-printed": (4.9e-4, 2 * Q / NU_R, False),
    "secIIIA-A-over-tau": (2e4, 10.0 / (2 * Q / (2 * math.pi * NU_R)), True),
    "secIIIA-A-over-T": (3e6, 10.0 * NU, True),
    "secIIIA-T": (3.4, 1e6 / NU, True),
    "fig6-caption-T": (3.4e6, 1 / NU, False),
    "secIIIB-F-1nm": (0.1, H * R / (6 * (1e-9) ** 2) * 1e9, True),
    "secIIIB-F-contact": (3.0, H * R / (6 * (0.165e-9) ** 2) * 1e9, True),
    "secIIIC-k0": (1.0, 1e8 * 10e-9, True),
    "secIV-G-5nm": (1e8, 2e-9 / (5e-9 * 20e-9), False),
    "secIV-G-10nm": (5e7, 2e-9 / (10e-9 * 20e-9), False),
    "secIV-cylinder-crossover": (20.0, 20.0, True),
    "secIV-derjaguin-half": (0.5, 0.5, True),
    "secIV-z-32nm": (8.4, 2.7 / 32 * 100, True),
    "secIV-z-44nm": (3.0, 1.3 / 44 * 100, True),
    "secIIB-vp-10Hz": (400.0, 2 * 20 * 10, True),
    "secIIB-vp-0.5Hz": (20.0, 2 * 20 * 0.5, True),
}


@pytest.fixture(scope="module")
def rows(full_report: ReproduceReport) -> dict[str, dict[str, str]]:
    with full_report.checks_csv.open(encoding="utf-8", newline="") as fh:
        reader = csv.DictReader(fh)
        assert tuple(reader.fieldnames or ()) == COLUMNS
        out = {}
        for r in reader:
            assert r["id"] not in out, f"duplicate id {r['id']}"
            out[r["id"]] = r
    return out


def test_header_exact(full_report: ReproduceReport) -> None:
    first = full_report.checks_csv.read_text(encoding="utf-8").splitlines()[0]
    assert first == "id,quantity,paper_value,computed_value,unit,source,agrees,note"


def test_every_row_complete(rows: dict[str, dict[str, str]]) -> None:
    assert len(rows) >= 60
    for r in rows.values():
        assert r["agrees"] in ("true", "false")
        assert r["quantity"] and r["source"] and r["computed_value"] != ""
        if r["agrees"] == "false":
            assert r["note"], f"{r['id']}: a disagreement needs its reason"


@pytest.mark.parametrize("cid", sorted(KNOWN))
def test_known_numbers(rows: dict[str, dict[str, str]], cid: str) -> None:
    paper, expected, agrees = KNOWN[cid]
    r = rows[cid]
    assert float(r["paper_value"]) == pytest.approx(paper, rel=1e-12)
    assert float(r["computed_value"]) == pytest.approx(expected, rel=1e-6)
    assert (r["agrees"] == "true") is agrees, r["note"]


def test_modulus_note_gives_the_reason(rows: dict[str, dict[str, str]]) -> None:
    note = rows["secIV-G-5nm"]["note"]
    assert "10 nN" in note and "4 nm" in note and "Φ = 2R = 20 nm" in note


def test_fig8_ordering(rows: dict[str, dict[str, str]]) -> None:
    for key in ("map-elapsed", "map-kelvin-voigt", "kv", "linear"):
        r = rows[f"fig8-order-{key}"]
        assert float(r["computed_value"]) < 0
        assert r["agrees"] == "true"
    assert rows["fig8-order-map-literal"]["agrees"] == "false"  # both collapse


def test_fig7_behaviour(rows: dict[str, dict[str, str]]) -> None:
    assert rows["fig7-recover-map-elapsed"]["agrees"] == "true"
    assert rows["fig7-recover-map-literal"]["computed_value"] == "0"
    assert rows["fig7-deeper-map-elapsed"]["agrees"] == "true"
    assert float(rows["fig7-return-slope-map-elapsed"]["computed_value"]) == pytest.approx(
        1.0, abs=0.02
    )


def test_eq7_printed_does_not_converge(rows: dict[str, dict[str, str]]) -> None:
    assert rows["eq7-centred-converges"]["agrees"] == "true"
    assert rows["eq7-printed-converges"]["agrees"] == "false"
    assert float(rows["eq7-printed-converges"]["computed_value"]) > 0.5


def test_growth_rate_range_present(rows: dict[str, dict[str, str]]) -> None:
    r = rows["secV-rate-range-slope_10_90-kv"]
    assert r["paper_value"] == "3000-15000"
    lo, hi = (float(x) for x in r["computed_value"].split("-"))
    assert 1000 < lo < hi < 1e5


def test_rounds_to() -> None:
    assert rounds_to(4.9e-4, 4.885e-4, 2)
    assert not rounds_to(4.9e-4, 3.07e-3, 2)
    assert rounds_to(3e6, 2.93e6, 1)
    assert not rounds_to(0.1, 0.083, 1)
    assert not rounds_to(1.0, math.nan, 1)


def test_general_checks_need_no_run() -> None:
    ids = [c.id for c in general_checks()]
    assert len(ids) == len(set(ids))
    assert "secIIIA-tau" in ids
