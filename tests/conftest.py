"""Shared test settings: hypothesis profiles (the default run stays fast and draws random
examples)."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "default", max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "ci",
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("thorough", max_examples=500, deadline=None)
#: ``pytest`` as the README writes it uses "default" (random examples); "ci" fixes them (for
#: bisecting), "thorough" is the nightly-style search: ``HYPOTHESIS_PROFILE=thorough pytest``.
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
