"""Figures of the gain-tuning study, drawn from its stored ``results.json`` only."""

from __future__ import annotations

import json
from pathlib import Path

from tactile_opt.plotting.scene import save_figure

__all__ = ["plot_gain_study"]


def plot_gain_study(results_path: Path, out_dir: Path) -> list[Path]:
    """Write ``loss.png`` (best loss against evaluations per method) and ``tradeoff.png``
    (surrogate detection time against peak force of every evaluated gain set, and the MuJoCo
    medians of the default and tuned gains); returns the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = json.loads(Path(results_path).read_text())
    out_dir = Path(out_dir)
    paths = []
    fig, ax = plt.subplots(figsize=(5, 3.4))
    labels = {"lbfgs": "L-BFGS on jax.grad", "random": "random search", "grid": "grid (K, D)"}
    for method, run in res["runs"].items():
        best = run["best_history"]
        ax.plot(range(1, len(best) + 1), best, marker=".", label=labels.get(method, method))
    ax.axhline(res["default"]["loss"], color="k", ls=":", label="default gains")
    ax.set_xlabel("loss evaluations")
    ax.set_ylabel("best batch loss")
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(save_figure(fig, out_dir / "loss.png", dpi=150, tight=False))

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    for method, run in res["runs"].items():
        pts = run["points"]
        a1.scatter([p["peak_force"] for p in pts], [1e3 * p["detect_time"] for p in pts],
                   s=10, alpha=0.6, label=labels.get(method, method))  # fmt: skip
    d = res["default"]
    t = res["runs"]["lbfgs"]["metrics"]
    a1.scatter([d["peak_force"]], [1e3 * d["detect_time"]], c="k", marker="s", label="default")
    a1.scatter([t["peak_force"]], [1e3 * t["detect_time"]], c="r", marker="*", s=120,
               label="tuned")  # fmt: skip
    a1.set_xlabel("peak contact force (JAX model, batch mean) [N]")
    a1.set_ylabel("time to declare the touch [ms]")
    a1.set_title("JAX surrogate", fontsize=9)
    a1.legend(fontsize=7)
    for name, marker, color in (("default", "s", "k"), ("tuned", "*", "r")):
        m = res["mujoco"][name]
        a2.scatter(m["peak_force"], m["time"], s=12, alpha=0.4, c=color, marker=marker)
        a2.scatter([m["peak_force_median"]], [m["time_median"]], s=150, c=color,
                   marker=marker, edgecolors="w", label=f"{name} (median)")  # fmt: skip
    a2.set_xlabel("peak contact force (MuJoCo) [N]")
    a2.set_ylabel("time per touch (MuJoCo) [s]")
    a2.set_title("MuJoCo, real prober, junction", fontsize=9)
    a2.legend(fontsize=7)
    fig.tight_layout()
    paths.append(save_figure(fig, out_dir / "tradeoff.png", dpi=150, tight=False))
    return paths
