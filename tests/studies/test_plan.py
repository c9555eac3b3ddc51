"""The plan: product order, readable ids, spawned seeds, variants checked up front."""

from __future__ import annotations

import pytest
from studies_helpers import tiny_config

from tactile_opt.errors import ConfigError
from tactile_opt.studies import STUDIES, Case, plan


def test_ids_follow_the_product_and_are_readable() -> None:
    cases = plan(STUDIES["fig5"].replace(trials=8))
    # 2 environments × 4 strategies × 8 trials
    assert len(cases) == STUDIES["fig5"].replace(trials=8).n_cases == 64
    assert cases[0].id == "fig5/junction/usd/noise=0.001/irr=0/ecc=0/trial=00"
    paper_bc = "best-cone[avoid_explored=0,seek_unidentified=false]"  # the paper's Best Cone
    assert f"fig5/junction/{paper_bc}/noise=0.001/irr=0/ecc=0/trial=07" in {c.id for c in cases}
    assert len({c.id for c in cases}) == len(cases)
    assert all(c.tolerance == 0.01 and c.max_touches == 250 for c in cases)


def test_seeds_are_distinct_deterministic_and_stable_when_trials_grow() -> None:
    a = plan(tiny_config(trials=3))
    assert [c.seed for c in a] == [c.seed for c in plan(tiny_config(trials=3))]
    assert len({c.seed for c in a}) == len(a)
    more = {c.id: c.seed for c in plan(tiny_config(trials=5))}
    assert all(more[c.id] == c.seed for c in a)
    assert [c.seed for c in plan(tiny_config(trials=3, seed=12))] != [c.seed for c in a]


def test_case_round_trips_through_json_dict() -> None:
    case = plan(tiny_config())[1]
    assert Case.from_dict(case.to_dict()) == case


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"noises": (0.001, 0.0010000001)}, "too close to tell apart"),
        ({"eccentricities": (0.5,), "elliptic_wall": "nope"},
         r"StudyConfig\.eccentricities/elliptic_wall: cannot build 'lab_tank'"),
        ({"environments": ("generic",), "eccentricities": (0.5,), "elliptic_wall": "top"},
         r"StudyConfig\.eccentricities/elliptic_wall.*not a cylinder"),
    ],
)  # fmt: skip
def test_bad_plans_fail_up_front(changes: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        plan(tiny_config(**changes))


def test_plan_needs_a_config() -> None:
    with pytest.raises(ConfigError, match="plan needs a StudyConfig"):
        plan({"name": "x"})  # type: ignore[arg-type]


def test_strategy_options_are_swept_and_named_in_the_case_ids() -> None:
    from studies_helpers import tiny_config

    base = tiny_config(trials=1)
    swept = base.replace(strategy_options={"usd": [{"spacing": 0.06}, {"spacing": 0.1}]})
    cases = plan(swept, check=False)
    ids = [c.id for c in cases]
    assert ids == [
        "tiny/lab_tank/best-cone/noise=0.001/irr=0/ecc=0/trial=00",
        "tiny/lab_tank/usd[spacing=0.06]/noise=0.001/irr=0/ecc=0/trial=00",
        "tiny/lab_tank/usd[spacing=0.1]/noise=0.001/irr=0/ecc=0/trial=00",
    ]
    assert swept.n_cases == 3 and cases[1].strategy_options == {"spacing": 0.06}
    assert cases[1].to_dict()["strategy_options"] == {"spacing": 0.06}
    assert "strategy_options" not in cases[0].to_dict()
    assert Case.from_dict(cases[2].to_dict()) == cases[2]
    # a study without options plans exactly what it planned before options existed
    assert plan(base, check=False)[0].seed == cases[0].seed
