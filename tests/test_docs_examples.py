"""Every script in docs/examples runs, and the doctests of the public modules pass.

The scripts are run by ``docs/_ext/docs_exec.py``, as the documentation site's build runs
them (``python docs/build.py``)."""

from __future__ import annotations

import doctest
import importlib
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "docs" / "_ext"))
from docs_exec import example_scripts, run_example

EXAMPLES = example_scripts()


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(script, tmp_path):
    proc = run_example(script, tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]


@pytest.mark.parametrize("module", ["tapgrowth.units", "tapgrowth.growth"])
def test_doctests(module):
    result = doctest.testmod(importlib.import_module(module))
    assert result.attempted > 0 and result.failed == 0
