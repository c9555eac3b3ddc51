"""Validation of gains in the full simulator: the real :class:`MujocoProber` on a set of touches.

Every gain set makes the same touches (same starts and directions, as in
``benchmarks/bench_mujoco.py``: random free points within 6 cm of the junction's main axis,
random directions mostly across the bore). Per touch: simulated time of the motion (approach,
detection and back-off), the encoder-only error against MuJoCo's true tip centre, the distance
of the estimate from the exact wall, the detection delay and the peak normal contact force.
The prober does not expose forces; for evaluation only, its MuJoCo module is wrapped so that
each physics step is followed by :func:`mujoco.mj_contactForce` on the tip's contacts.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from tactile_opt.errors import InvalidInputError
from tactile_opt.sim.controller import ImpedanceGains

__all__ = ["validate_gains"]


class _ForceRecorder:
    """Delegates to the ``mujoco`` module; ``mj_step`` also records the peak contact force."""

    def __init__(self, mujoco: Any) -> None:
        self._mujoco = mujoco
        self._f6 = np.zeros(6)
        self.peak = 0.0

    def __getattr__(self, name: str) -> Any:
        return getattr(self._mujoco, name)

    def mj_step(self, m: Any, d: Any, nstep: int = 1) -> None:
        for _ in range(nstep):
            self._mujoco.mj_step(m, d)
            for i in range(d.ncon):
                self._mujoco.mj_contactForce(m, d, i, self._f6)
                self.peak = max(self.peak, float(self._f6[0]))


def _plan(env: Any, n: int, rng: np.random.Generator, tip_radius: float) -> list[tuple]:
    free = env.eroded(tip_radius + 0.01)
    plan = []
    while len(plan) < n:
        rho, phi = 0.06 * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        start = np.array([rho * math.cos(phi), rho * math.sin(phi), rng.uniform(-1.2, -0.2)])
        if not free.contains(start[None])[0]:
            continue
        d = rng.normal(size=3)
        d[2] *= 0.3
        plan.append((start, d / np.linalg.norm(d)))
    return plan


def validate_gains(
    gains: Mapping[str, ImpedanceGains],
    *,
    n_touches: int = 30,
    seed: int = 0,
    env: Any = None,
) -> dict[str, dict[str, Any]]:
    """Run the same touches with each gain set in MuJoCo.

    Parameters
    ----------
    gains : mapping of str to ImpedanceGains
        Named gain sets (e.g. ``{"default": ImpedanceGains(), "tuned": ...}``).
    n_touches : int
        Motions per gain set.
    seed : int
        Seed of the plan (starts, directions) and of the encoder noise.
    env : Environment, optional
        Default the junction (4-DOF arm).

    Returns
    -------
    dict
        Per gain set: per-touch arrays (``time`` [s], ``error`` [m], ``wall_distance`` [m],
        ``delay`` [s], ``peak_force`` [N]), their medians and 90th percentiles, medians over
        the real touches only (``*_true_median``: declared and touched in MuJoCo) and counts
        (``false_touches``: declared without a MuJoCo contact).
    """
    from tactile_opt.environments import junction
    from tactile_opt.sim.prober import MujocoProber

    if not isinstance(n_touches, int) or n_touches < 1:
        raise InvalidInputError(f"n_touches must be a positive int, got {n_touches!r}")
    env = env if env is not None else junction()
    out: dict[str, dict[str, Any]] = {}
    for name, g in gains.items():
        if not isinstance(g, ImpedanceGains):
            raise InvalidInputError(f"gains[{name!r}] must be ImpedanceGains, got {type(g)}")
        pr = MujocoProber(env, rng=np.random.default_rng(seed + 1), gains=g)
        recorder = _ForceRecorder(pr._mj)
        pr._mj = recorder  # evaluation only: the controller never sees the forces
        plan = _plan(env, n_touches, np.random.default_rng(seed), pr.tip_radius)
        rows = []
        for start, d in plan:
            pr.reset(start)
            recorder.peak = 0.0
            e0 = pr.elapsed
            r = pr.move_line(d)
            ev = pr.evaluations[-1]
            contact, true = r.status == "contact", ev.first_center is not None
            times = (pr.elapsed - e0, ev.error, ev.wall_distance, ev.detection_delay)
            rows.append((*times, recorder.peak, contact, true))
        arr = np.array(rows, dtype=float)
        names = ("stiffness", "damping", "posture_stiffness", "posture_damping")
        stats: dict[str, Any] = {"gains": {k: float(getattr(g, k)) for k in names}}
        for j, key in enumerate(("time", "error", "wall_distance", "delay", "peak_force")):
            col = arr[:, j]
            stats[key] = col.tolist()
            ok = col[np.isfinite(col)]
            stats[f"{key}_median"] = float(np.median(ok)) if ok.size else math.nan
            stats[f"{key}_p90"] = float(np.percentile(ok, 90)) if ok.size else math.nan
        detected, true = arr[:, 5] > 0, arr[:, 6] > 0
        real = detected & true
        for j, key in enumerate(("time", "error", "wall_distance", "delay", "peak_force")):
            col = arr[real, j]
            stats[f"{key}_true_median"] = float(np.median(col)) if col.size else math.nan
        stats["time_total"] = float(np.sum(arr[:, 0]))
        stats["touches"] = int(np.sum(detected))
        stats["false_touches"] = int(np.sum(detected & ~true))
        stats["missed"] = int(np.sum(true & ~detected))
        out[name] = stats
    return out
