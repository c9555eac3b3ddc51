"""How a run decides it is done: the registry of stop rules, each with a one-line meaning.

>>> list(STOP_RULES)
['oracle', 'confidence']
"""

from __future__ import annotations

from tactile_opt.errors import ConfigError

__all__ = ["STOP_RULES", "check_stop_rule"]

#: Stop rules by name, with what each means (the CLI prints these lines).
STOP_RULES: dict[str, str] = {
    "oracle": (
        "the paper's rule: stop when every true wall is matched by a fitted primitive with "
        "all its dimensions within the tolerance (it reads the ground truth, so only a "
        "simulation can use it)"
    ),
    "confidence": (
        "truth-free: stop when every mapped primitive's simultaneous 95 % confidence "
        "intervals lie within the tolerance and the strategy finds nothing left to explore "
        "(info-gain: every wall it predicts touched within its coverage, every free "
        "direction travelled, and the tip sent straight to what is left; what a robot in a "
        "well can use)"
    ),
}


def check_stop_rule(name: object, what: str = "stop rule") -> str:
    """``name`` if it is a registered stop rule.

    Raises
    ------
    ConfigError
        Naming ``what`` and listing the valid rules.
    """
    if not isinstance(name, str) or name not in STOP_RULES:
        raise ConfigError(f"unknown {what} {name!r}; valid: {', '.join(STOP_RULES)}")
    return name
