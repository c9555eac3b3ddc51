"""MapSettings: defaults, validation, and a map built from settings."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.geometry import Plane
from tactile_opt.segmentation import MapSettings, MapState

SIGMA = 0.001


def test_a_map_holds_the_settings_it_was_given() -> None:
    m = MapState(SIGMA, gate=2.5, seed_size=6, reach=0.2, seed=7)
    assert m.settings == MapSettings(SIGMA, gate=2.5, seed_size=6, reach=0.2, seed=7)
    assert (m.sigma, m.gate, m.seed_size, m.reach) == (SIGMA, 2.5, 6, 0.2)
    assert MapState(SIGMA).settings == MapSettings(SIGMA)


def test_settings_are_frozen() -> None:
    s = MapSettings(SIGMA)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.gate = 4.0  # type: ignore[misc]


def test_gates_in_metres() -> None:
    s = MapSettings(0.002, gate=3.0, prediction_cap=1.0)
    assert s.gate_width == pytest.approx(0.006)
    assert s.widest_gate == pytest.approx(0.006 * np.sqrt(2.0))


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"sigma": 0.0}, InvalidInputError, "MapState sigma must be finite and > 0"),
        ({"sigma": SIGMA, "kinds": ()}, InvalidInputError, "at least one primitive kind"),
        ({"sigma": SIGMA, "kinds": ("blob",)}, UnknownNameError, "unknown fit kind 'blob'"),
        ({"sigma": SIGMA, "gate": -1.0}, InvalidInputError, "MapState gate must be finite"),
        ({"sigma": SIGMA, "seed_size": 4.5}, InvalidInputError, "seed_size must be an integer"),
        ({"sigma": SIGMA, "reach": np.inf}, InvalidInputError, "MapState reach must be finite"),
        ({"sigma": SIGMA, "duplicate_distance": np.nan}, InvalidInputError, "duplicate_distance"),
    ],
)
def test_bad_settings_raise(kwargs: dict, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        MapSettings(**kwargs)


def test_a_map_from_settings_uses_its_constants() -> None:
    """A constant changed in the settings changes the map: with ``consolidate_every`` and
    ``seed_size`` as given, a plane of 12 touches is one primitive."""
    pts = Plane([0, 0, 0], [0, 0, 1]).sample(np.random.default_rng(0), 12)
    settings = dataclasses.replace(MapSettings(SIGMA), seed_size=6, consolidate_every=3)
    m = MapState.from_settings(settings)
    ups = m.extend(pts)
    assert m.settings is settings and [p.kind for p in m.primitives] == ["plane"]
    assert next(i for i, u in enumerate(ups) if u.new_primitive) == 5  # the 6th touch seeds


def test_from_settings_needs_settings() -> None:
    with pytest.raises(InvalidInputError, match="settings must be a MapSettings"):
        MapState.from_settings({"sigma": SIGMA})  # type: ignore[arg-type]
