"""Every ```python block of README.md and docs/*.md runs (from a scratch folder that sees the
repository's tests/ and docs/, so examples may read tests/data and write what they like).

The blocks are found and run by ``docs/_ext/docs_exec.py``, which the documentation site's
build uses too (``python docs/build.py`` executes the same blocks the same way)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
from docs_exec import python_blocks, run_snippet, snippet_pages  # noqa: E402

BLOCKS = [
    pytest.param(code, id=f"{page.name}-{i}")
    for page in snippet_pages()
    for i, code in enumerate(python_blocks(page.read_text()))
]


@pytest.mark.parametrize("code", BLOCKS)
def test_snippet_runs(code, tmp_path):
    proc = run_snippet(code, tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
