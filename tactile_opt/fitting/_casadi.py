"""Lazy access to CasADi and the one place where solver output is silenced.

``import tactile_opt.fitting`` must not import casadi; every solver builder calls
:func:`casadi_module` the first time a fit of a kind runs.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

__all__ = ["casadi_module", "quiet_options"]


def casadi_module() -> ModuleType:
    """The ``casadi`` module, imported on first use."""
    return importlib.import_module("casadi")


def quiet_options(method: str, **extra: Any) -> dict[str, Any]:
    """``nlpsol`` options for ``method`` ("sqpmethod" or "ipopt") with all output silenced.

    Extra keyword options are merged into a new dict (never mutated in place).
    """
    if method == "sqpmethod":
        base: dict[str, Any] = {
            "qpsol": "qrqp",
            "qpsol_options": {
                "print_iter": False,
                "print_header": False,
                "print_info": False,
                "error_on_fail": False,
            },
            "print_header": False,
            "print_iteration": False,
            "print_status": False,
            "print_time": False,
            "error_on_fail": False,
            "show_eval_warnings": False,
        }
    elif method == "ipopt":
        base = {
            "ipopt": {"print_level": 0, "sb": "yes"},
            "print_time": False,
            "show_eval_warnings": False,
            "error_on_fail": False,
        }
    else:  # pragma: no cover - guarded by the caller's registry
        raise ValueError(method)
    return {**base, **extra}
