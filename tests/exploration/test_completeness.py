"""The truth-free completeness test's motion verification: a predicted contact counts as
verified once the tip's own path has passed just short of it (``verify_by_motion``)."""

from __future__ import annotations

import numpy as np
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from tactile_opt.exploration import InfoGainSearch


def _search(**options) -> InfoGainSearch:
    return InfoGainSearch(rng=np.random.default_rng(0), **options)


@settings(max_examples=40, deadline=None)
@given(
    gap=st.floats(0.0, 0.2),
    seed=st.integers(0, 2**31),
)
@example(gap=0.05 - 1e-9, seed=0)
@example(gap=0.05 + 1e-9, seed=0)
def test_a_contact_is_swept_exactly_when_the_path_passed_near_its_standoff(gap, seed) -> None:
    rng = np.random.default_rng(seed)
    s = _search(verify_by_motion=True, free_coverage=0.05)
    d = rng.normal(size=3)
    d /= np.linalg.norm(d)
    contact = rng.normal(size=3)
    standoff = contact - 0.5 * s.free_coverage * d
    off = rng.normal(size=3)
    off -= (off @ d) * d
    off /= np.linalg.norm(off)
    s._travelled = [np.array([standoff + gap * off])]
    got = bool(s._swept(contact[None, :], d[None, :])[0])
    # the distance is computed with rounding (~1e-16 m here): at the boundary itself
    # (gap = free_coverage, found by a default-profile run) either answer is right
    assume(abs(gap - s.free_coverage) > 1e-12)
    assert got == (gap <= s.free_coverage)


def test_no_path_no_motion_verification() -> None:
    s = _search(verify_by_motion=True)
    assert not s._swept(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))[0]
    assert "verify_by_motion" in s.describe() and _search().verify_by_motion is False
