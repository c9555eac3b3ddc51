"""Every public name of ``tactile_opt.runs`` exists (some load lazily), and importing the
package loads neither the environments nor the exploration."""

from __future__ import annotations

import subprocess
import sys

import tactile_opt.runs as runs


def test_all_names_exist() -> None:
    missing = [n for n in runs.__all__ if not hasattr(runs, n)]
    assert not missing and len(set(runs.__all__)) == len(runs.__all__)
    assert callable(runs.run) and callable(runs.execute) and callable(runs.build_run)
    assert sorted(dir(runs)) == sorted(runs.__all__)


def test_importing_the_defaults_is_light() -> None:
    code = (
        "import sys, tactile_opt.runs.defaults\n"
        "print(','.join(m for m in ('numpy', 'tactile_opt.exploration', "
        "'tactile_opt.environments') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
