"""Every public name of tactile_opt.studies exists; importing it stays light."""

from __future__ import annotations

import subprocess
import sys

import tactile_opt.studies as studies


def test_all_names_exist() -> None:
    missing = [n for n in studies.__all__ if not hasattr(studies, n)]
    assert not missing
    assert len(set(studies.__all__)) == len(studies.__all__)


def test_import_does_not_load_heavy_dependencies() -> None:
    code = (
        "import sys, tactile_opt.studies\n"
        "heavy = [m for m in ('casadi', 'cvxpy', 'jax', 'mujoco', 'matplotlib', 'distributed')\n"
        "         if m in sys.modules]\n"
        "print(','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
