"""Shared test configuration: hypothesis profiles.

``ci`` (the default) runs 40 examples per property, derandomized: every run draws the same
examples (seeded from each test), so a CI verdict is reproducible and a red run is never a new
random draw. ``nightly`` (``HYPOTHESIS_PROFILE=nightly``) draws 1000 fresh examples each run:
the exploration, run before a release; what it finds is kept as an ``@example``."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("nightly", max_examples=1000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
