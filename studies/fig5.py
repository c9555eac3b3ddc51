"""Figure 5: path length (mean ± sd) and touches of the four strategies in the junction and the generic shape, 20 trials at 1 mm noise.

Run python studies/fig5.py [--trials N] [--workers N] [--resume] [--store PATH], the same as
``tactile-opt study fig5 ...``; draw its figures with ``tactile-opt figures``. The study's
config is ``tactile_opt.studies.STUDIES["fig5"]``.
"""

from tactile_opt.cli import study_script

if __name__ == "__main__":
    raise SystemExit(study_script("fig5"))
