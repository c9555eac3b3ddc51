"""The paper's studies, as configs: ``fig5``, ``irregular``, ``eccentricity``, ``table1``, and
ours beyond it: ``beyond_fig5``, ``beyond_irregular`` and ``beyond_table1`` (info-gain and GPIS
beside Best Cone in those three settings; ``beyond`` names the three together), and reduced
versions of the robustness sweeps on the MuJoCo arm, ``irregular_arm`` and ``eccentricity_arm``
(``arm`` names the two; not part of ``all``/``reproduce``, which stay geometric and fast).

Each is reproduced by ``tactile-opt study NAME`` (or ``python studies/NAME.py``); ``all`` runs
the four in order. Trial counts follow the paper where it gives one (Figure 5: 20); the
irregularity and eccentricity sweeps use 20 per level, Table 1 (one run per strategy in the paper)
10, so that a mean and a spread can be reported.
"""

from __future__ import annotations

from pathlib import Path
from types import MappingProxyType

from tactile_opt.errors import UnknownNameError
from tactile_opt.studies.config import StudyConfig, load_config

__all__ = [
    "ARM_STUDIES",
    "EXTENSION_STUDIES",
    "PAPER_BEST_CONE",
    "PAPER_STUDIES",
    "STUDIES",
    "get_study",
]

#: The paper's Best Cone: the cone bounded by every touched point, never re-solved away from
#: the map's predicted walls (our defaults seek the walls not yet identified and avoid the
#: explored ones: :class:`~tactile_opt.exploration.searches.BestConeOptions`). Every study
#: here runs it, so that the reproduction is the paper's algorithm.
PAPER_BEST_CONE = MappingProxyType({"seek_unidentified": False, "avoid_explored": 0})
_PAPER = {"best-cone": PAPER_BEST_CONE}

#: The paper's studies by name.
STUDIES: dict[str, StudyConfig] = {
    "fig5": StudyConfig(
        name="fig5",
        description="Figure 5: path length (mean ± sd) of the four strategies in both "
        "environments, 1 mm noise, 1 % tolerance.",
        environments=("junction", "generic"),
        strategies=("usd", "random", "semi-random", "best-cone"),
        strategy_options=_PAPER,
        noises=(0.001,),
        trials=20,
        seed=5,
    ),
    "irregular": StudyConfig(
        name="irregular",
        description="Best Cone on junction walls with random variation 0.1-5 % of the radius: "
        "touches and convergence rate (paper: 39/51/59 touches at 0.1/1/2 %).",
        environments=("junction",),
        strategies=("best-cone",),
        strategy_options=_PAPER,
        irregularities=(0.001, 0.01, 0.02, 0.03, 0.05),
        trials=20,
        seed=6,
    ),
    "eccentricity": StudyConfig(
        name="eccentricity",
        description="Best Cone in the generic shape with an elliptic body (eccentricity 0-0.8): "
        "fraction of bores identified (an elliptic cylinder with both semi-axes within 1 %, or the "
        "mean-radius cylinder; paper: 90 % as a cylinder at e = 0.5) and the ovality mapped.",
        environments=("generic",),
        strategies=("best-cone",),
        strategy_options=_PAPER,
        eccentricities=(0.0, 0.2, 0.4, 0.5, 0.6, 0.7, 0.8),
        trials=20,
        seed=7,
    ),
    "table1": StudyConfig(
        name="table1",
        description="Table I: the laboratory junction, stop when both radii are within 2 %: "
        "touches, distance and time of USD, Best Cone and Semi-random.",
        environments=("lab_tank",),
        strategies=("usd", "best-cone", "semi-random"),
        strategy_options=_PAPER,
        tolerance=0.02,
        trials=10,
        seed=1,
    ),
    "beyond_fig5": StudyConfig(
        name="beyond_fig5",
        description="Beyond the paper (issue 9): info-gain and the GPIS baseline beside Best "
        "Cone in Figure 5's two environments, 1 mm noise, 1 % tolerance.",
        environments=("junction", "generic"),
        strategies=("best-cone", "info-gain", "gpis"),
        strategy_options=_PAPER,
        noises=(0.001,),
        trials=20,
        seed=9,
    ),
    "beyond_irregular": StudyConfig(
        name="beyond_irregular",
        description="Beyond the paper (issue 9): info-gain and GPIS beside Best Cone on "
        "irregular junction walls (0.1, 1, 2 % of the radius).",
        environments=("junction",),
        strategies=("best-cone", "info-gain", "gpis"),
        strategy_options=_PAPER,
        irregularities=(0.001, 0.01, 0.02),
        trials=10,
        seed=10,
    ),
    "beyond_table1": StudyConfig(
        name="beyond_table1",
        description="Beyond the paper (issue 9): info-gain and GPIS beside Best Cone in Table "
        "I's laboratory junction, both radii within 2 %.",
        environments=("lab_tank",),
        strategies=("best-cone", "info-gain", "gpis"),
        strategy_options=_PAPER,
        tolerance=0.02,
        trials=10,
        seed=11,
    ),
    "irregular_arm": StudyConfig(
        name="irregular_arm",
        description="The irregular-walls sweep on the MuJoCo arm (reduced): Best Cone in the "
        "junction, irregularity 0.1/1/2 % of the radius, touches of the ball tip's centre "
        "from the encoders; the map, offset by the tip radius to the wall, is judged against "
        "the true walls and assumes 1 mm noise as in the geometric sweep.",
        environments=("junction",),
        strategies=("best-cone",),
        strategy_options=_PAPER,
        irregularities=(0.001, 0.01, 0.02),
        trials=3,
        seed=6,
        max_touches=150,
        prober="arm",
    ),
    "eccentricity_arm": StudyConfig(
        name="eccentricity_arm",
        description="The eccentricity sweep on the MuJoCo arm (reduced): Best Cone in the "
        "generic shape with an elliptic body, e = 0 and 0.5; the wall map is judged against "
        "the mean-radius cylinder.",
        environments=("generic",),
        strategies=("best-cone",),
        strategy_options=_PAPER,
        eccentricities=(0.0, 0.5),
        trials=3,
        seed=7,
        max_touches=150,
        prober="arm",
    ),
}

#: The studies of the paper itself, in the order ``study all`` / ``reproduce`` runs them.
PAPER_STUDIES = ("fig5", "irregular", "eccentricity", "table1")

#: Ours, beyond the paper: info-gain and GPIS in Figure 5's, the irregular and Table I's
#: settings (``study beyond`` runs the three; ``reproduce --with-extensions`` adds them).
EXTENSION_STUDIES = ("beyond_fig5", "beyond_irregular", "beyond_table1")

#: The robustness sweeps on the MuJoCo arm, reduced (``study arm`` runs the two; minutes, not
#: seconds, per case).
ARM_STUDIES = ("irregular_arm", "eccentricity_arm")


def get_study(name_or_path: str | Path) -> StudyConfig:
    """A study of :data:`STUDIES` by name, or a study config read from a ``.toml`` file.

    Raises
    ------
    UnknownNameError
        For an unknown name (the message lists the studies).
    """
    text = str(name_or_path)
    if text.endswith(".toml"):
        return load_config(text)
    if text not in STUDIES:
        raise UnknownNameError("study", text, [*STUDIES, "FILE.toml"])
    return STUDIES[text]
