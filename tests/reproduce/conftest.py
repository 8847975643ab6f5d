"""One full ``tapgrowth reproduce`` per test session, shared by the reproduce tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from tapgrowth.reproduce import ReproduceReport, run_all


@pytest.fixture(scope="session")
def full_report(tmp_path_factory: pytest.TempPathFactory) -> ReproduceReport:
    """Every figure, paper_checks.csv and index.html, made once into a temporary folder."""
    out: Path = tmp_path_factory.mktemp("reproduce-full")
    return run_all(out, command="tapgrowth reproduce --out <tmp>")
