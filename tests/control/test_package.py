"""``import tactile_opt.control`` loads no JAX; its public names resolve on first use."""

from __future__ import annotations

import subprocess
import sys
import types

_CODE = """
import sys
import tactile_opt.control as control
assert "jax" not in sys.modules, "import tactile_opt.control loaded jax"
assert set(control.__all__) <= set(dir(control))
from tactile_opt.control import RolloutConfig, rollout
assert "jax" in sys.modules
assert callable(rollout) and not isinstance(rollout, type(sys)), rollout
import tactile_opt.control.rollout  # the submodule import must not rebind the function
assert control.rollout is rollout
print("ok")
"""


def test_import_does_not_load_jax() -> None:
    out = subprocess.run([sys.executable, "-c", _CODE], capture_output=True, text=True,
                         timeout=300)  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_every_public_name_resolves() -> None:
    import tactile_opt.control as control

    missing = [n for n in control.__all__ if not hasattr(control, n)]
    assert not missing
    assert not any(isinstance(getattr(control, n), types.ModuleType) for n in control.__all__)
    assert len(set(control.__all__)) == len(control.__all__)
