"""Best Cone on junction walls perturbed by 0.1, 1, 2, 3, 5 % of the radius: touches and convergence rate.

Run python studies/irregular.py [--trials N] [--workers N] [--resume] [--store PATH], the same as
``tactile-opt study irregular ...``; draw its figures with ``tactile-opt figures``. The study's
config is ``tactile_opt.studies.STUDIES["irregular"]``.
"""

from tactile_opt.cli import study_script

if __name__ == "__main__":
    raise SystemExit(study_script("irregular"))
