"""Elliptic body of the generic shape: fraction identified as a cylinder.

Eccentricity 0 to 0.8, 20 trials per level; a run counts when the body is matched by the
circular cylinder of the ellipse's mean radius within 1 % (paper: 90 % at e = 0.5).

Run ``python studies/eccentricity.py [--trials N] [--workers N] [--resume] [--store PATH]``,
the same as
``tactile-opt study eccentricity ...``; draw the figures with ``tactile-opt figures``. The config is
``tactile_opt.studies.STUDIES["eccentricity"]``.
"""

from tactile_opt.cli import study_script

if __name__ == "__main__":
    raise SystemExit(study_script("eccentricity"))
