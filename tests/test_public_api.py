"""Every public name exists, and importing the package stays light."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

PACKAGES = [
    "tactile_opt",
    "tactile_opt.geometry",
    "tactile_opt.environments",
    "tactile_opt.probing",
    "tactile_opt.plotting",
    "tactile_opt.exploration",
    "tactile_opt.fitting",
    "tactile_opt.segmentation",
]


@pytest.mark.parametrize("name", PACKAGES)
def test_all_names_exist(name: str) -> None:
    module = importlib.import_module(name)
    missing = [n for n in module.__all__ if not hasattr(module, n)]
    assert not missing, f"{name}.__all__ names missing attributes: {missing}"
    assert len(set(module.__all__)) == len(module.__all__)


def test_import_does_not_load_heavy_dependencies() -> None:
    code = (
        "import sys, tactile_opt, tactile_opt.geometry, tactile_opt.environments, "
        "tactile_opt.probing, tactile_opt.exploration, tactile_opt.plotting, tactile_opt.fitting, "
        "tactile_opt.segmentation, tactile_opt.cli\n"
        "heavy = [m for m in ('casadi', 'cvxpy', 'jax', 'mujoco', 'matplotlib')\n"
        "         if m in sys.modules]\n"
        "print(','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_lazy_top_level_names() -> None:
    import tactile_opt

    assert callable(tactile_opt.best_cone)
    assert callable(tactile_opt.fit) and callable(tactile_opt.fit_best)
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = tactile_opt.nope
