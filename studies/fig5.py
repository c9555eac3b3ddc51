"""Figure 5: path length (mean ± sd) and touches of the four strategies.

Both environments (junction, generic) × usd, random, semi-random, best-cone × 20 trials
at 1 mm noise, 1 % tolerance.

Run ``python studies/fig5.py [--trials N] [--workers N] [--resume] [--store PATH]``,
the same as
``tactile-opt study fig5 ...``; draw the figures with ``tactile-opt figures``. The config is
``tactile_opt.studies.STUDIES["fig5"]``.
"""

from tactile_opt.cli import study_script

if __name__ == "__main__":
    raise SystemExit(study_script("fig5"))
