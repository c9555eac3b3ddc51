"""Best Cone on irregular junction walls: touches and convergence rate.

Walls perturbed by 0.1, 1, 2, 3, 5 % of the radius, 20 trials per level (paper: 39 / 51 / 59
touches at 0.1 / 1 / 2 %, always converges up to 2 %).

Run ``python studies/irregular.py [--trials N] [--workers N] [--resume] [--store PATH]``,
the same as
``tactile-opt study irregular ...``; draw the figures with ``tactile-opt figures``. The config is
``tactile_opt.studies.STUDIES["irregular"]``.
"""

from tactile_opt.cli import study_script

if __name__ == "__main__":
    raise SystemExit(study_script("irregular"))
