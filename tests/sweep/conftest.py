from __future__ import annotations

import pytest
import sweep_helpers


@pytest.fixture(autouse=True)
def _reset_calls() -> None:
    sweep_helpers.CALLS.clear()
