"""The map as a file: it loads back as an environment, and its walls lie within their stated
intervals of the truth (the round trip of issue 16, junction and generic)."""

from __future__ import annotations

import numpy as np
import pytest
from map_runs import NOISE, environment, mapped_run

from tactile_opt.cli import main
from tactile_opt.environments import load
from tactile_opt.errors import EnvironmentFileError
from tactile_opt.maps import FittedMap, dumps_map, load_map, loads_map, save_map
from tactile_opt.maps.fitted import surface_label


@pytest.mark.parametrize("name", ["junction", "generic"])
def test_a_mapped_shape_round_trips_through_its_file(name: str, tmp_path) -> None:
    record, env = mapped_run(name), environment(name)
    assert record.identified
    fitted = FittedMap.from_record(record, env, NOISE)
    path = save_map(fitted, tmp_path / "map.toml")
    loaded = load(path)  # an environment like any other
    assert loaded.labels == tuple(s.label for s in fitted.surfaces)
    assert loaded.contains(env.start[None, :])[0]
    _, again = load_map(path)
    truth = env.ground_truth
    z_checked = 0
    for p in record.primitives:
        s = next(s for s in again.surfaces if s.label == surface_label(p.kind, p.id))
        assert np.array_equal(
            s.wall.to_params(), loaded.surface_spec(s.label).primitive.to_params()
        )
        assert np.array_equal(s.wall.to_params(), np.asarray(p.params))
        assert s.std == pytest.approx(p.std) and s.n_points == p.n_points
        if p.matched_label is None or p.kind == "plane":
            continue
        # the wall lies within the stated (simultaneous 95 %) interval of the truth
        for k, (lo, hi) in s.interval(_simultaneous_z(again)).items():
            assert lo <= truth[p.matched_label].dimensions()[k] <= hi, (name, s.label, k)
            z_checked += 1
    assert z_checked >= 2
    assert again.free_space() == fitted.free_space() == loaded.free_space
    assert again.touches.shape == record.touch_points.shape


def _simultaneous_z(fitted: FittedMap) -> float:
    from tactile_opt.segmentation import confidence_quantiles

    n = sum(1 if s.kind == "plane" else len(s.dimensions) for s in fitted.surfaces)
    return float(confidence_quantiles(0.95, n)[0])


def test_the_junction_map_is_a_union_of_bores_with_relations(tmp_path) -> None:
    fitted = FittedMap.from_record(mapped_run("junction"), environment("junction"), NOISE)
    assert fitted.kinds == ["cylinder", "cylinder"]
    a, b = (s.label for s in fitted.surfaces)
    assert fitted.free_space() == f"({a} | {b})"
    assert {r for s in fitted.surfaces for r in s.relations} >= {("intersecting-cylinders", b)}
    text = dumps_map(fitted)
    assert "[surface.fit.ci95]" in text and "[map]" in text
    path = tmp_path / "junction_map.toml"
    path.write_text(text)
    assert main(["env", "show", str(path)]) == 0


def test_the_generic_map_caps_its_bores_with_the_plane() -> None:
    fitted = FittedMap.from_record(mapped_run("generic"), environment("generic"), NOISE)
    plane = next(s for s in fitted.surfaces if s.kind == "plane")
    assert f"& {plane.label}" in fitted.free_space()


def test_a_plain_environment_file_is_not_a_map() -> None:
    from tactile_opt.environments import dumps

    with pytest.raises(EnvironmentFileError, match=r"\[map\] table"):
        loads_map(dumps(environment("junction")))
