"""Every public name exists, and importing the subpackage does not import casadi."""

from __future__ import annotations

import subprocess
import sys

import tactile_opt.fitting as fitting


def test_all_names_exist() -> None:
    for name in fitting.__all__:
        assert hasattr(fitting, name), name


def test_import_is_lazy() -> None:
    code = "import sys, tactile_opt.fitting; assert 'casadi' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
