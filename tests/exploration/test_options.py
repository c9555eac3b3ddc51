"""Strategy options: declared once per strategy, validated with typed errors naming the option
and its range, and every one of them in ``describe()``."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tactile_opt.environments import lab_tank
from tactile_opt.errors import InvalidInputError, OptionError
from tactile_opt.exploration import STRATEGIES, explore, make_strategy
from tactile_opt.exploration.info_gain_options import InfoGainOptions
from tactile_opt.exploration.registry import strategy_options

RNG = np.random.default_rng(0)

BAD = [
    ("semi-random", {"max_usd_points": -1}, "max_usd_points",
     "semi-random option max_usd_points must be an integer >= 1, got -1"),
    ("best-cone", {"min_travel": float("nan")}, "min_travel",
     "best-cone option min_travel must be a number >= 0, got nan"),
    ("best-cone", {"allowed_half_angle": 4.0}, "allowed_half_angle",
     r"allowed_half_angle must be a number in \(0, 3.14159\], got 4.0"),
    ("gpis", {"n_directions": 0}, "n_directions",
     "gpis option n_directions must be an integer >= 1, got 0"),
    ("gpis", {"n_directions": "many"}, "n_directions",
     "gpis option n_directions must be an integer >= 1, got 'many'"),
    ("gpis", {"n_directions": 64.0}, "n_directions", "must be an integer >= 1, got 64.0"),
    ("usd", {"spacing": "0.08"}, "spacing", "usd option spacing must be a number > 0"),
    ("usd", {"spacing": True}, "spacing", "usd option spacing must be a number > 0, got True"),
    ("info-gain", {"criterion": "E"}, "criterion",
     "info-gain option criterion must be one of D, A, C, got 'E'"),
    ("info-gain", {"touch_sides": 1}, "touch_sides", "must be true or false, got 1"),
    ("info-gain", {"n_directions": 5}, "n_directions", "must be an integer >= 6, got 5"),
    ("info-gain", {"arc_lead": 1.6}, "arc_lead", r"arc_lead must be a number in \[0, 1.5708\)"),
    ("random", {"spacing": 0.1}, "spacing", "random has no option 'spacing'; valid: none"),
    ("best-cone", {"colour": 1}, "colour", "best-cone has no option 'colour'; valid: spacing"),
]  # fmt: skip


@pytest.mark.parametrize(("name", "options", "option", "message"), BAD)
def test_a_bad_option_is_a_typed_error_naming_it(
    name: str, options: dict, option: str, message: str
) -> None:
    with pytest.raises(OptionError, match=message) as info:
        make_strategy(name, rng=RNG, options=options)
    assert info.value.option == option and info.value.owner == name
    with pytest.raises(OptionError, match=message):  # the same check builds the options alone
        strategy_options(name, options)


@pytest.mark.parametrize("options", [[1, 2], "spacing", 3])
def test_options_that_are_not_a_mapping(options: object) -> None:
    with pytest.raises(InvalidInputError, match="strategy_options must be a mapping"):
        explore(lab_tank(), "best-cone", strategy_options=options)  # type: ignore[arg-type]


@pytest.mark.parametrize("name", sorted(STRATEGIES))
def test_describe_lists_every_option_of_the_options_dataclass(name: str) -> None:
    cls = STRATEGIES[name]
    described = make_strategy(name, rng=RNG).describe()
    names = [f.name for f in dataclasses.fields(cls.Options)]
    defaults = {f.name: f.default for f in dataclasses.fields(cls.Options)}
    assert described == {"name": name, **defaults}
    assert list(described)[1:] == names
    for f in dataclasses.fields(cls.Options):  # every option has help and a declared range
        assert f.metadata["doc"] and str(f.metadata["valid"])


def test_info_gain_describes_all_25_options_and_options_become_attributes() -> None:
    assert len(dataclasses.fields(InfoGainOptions)) == 25
    s = make_strategy("info-gain", rng=RNG, options={"n_directions": 12, "criterion": "A"})
    assert s.n_directions == 12 and s.criterion == "A" and s.describe()["n_directions"] == 12
    assert isinstance(s.spacing, float)


def test_an_instance_takes_no_options() -> None:
    s = make_strategy("usd", rng=RNG)
    with pytest.raises(InvalidInputError, match="apply to a strategy given by name"):
        make_strategy(s, rng=RNG, options={"spacing": 0.1})
