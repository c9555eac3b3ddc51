"""Table I: the laboratory junction, stop when both radii are within 2 %.

Touches, distance and time of USD, Best Cone and Semi-random, 10 trials each (paper: 68 /
8.1 m / 311 s; 29 / 4.5 m / 180 s; 67 / 8.9 m / 382 s).

Run ``python studies/table1.py [--trials N] [--workers N] [--resume] [--store PATH]``,
the same as
``tactile-opt study table1 ...``; draw the figures with ``tactile-opt figures``. The config is
``tactile_opt.studies.STUDIES["table1"]``.
"""

from tactile_opt.cli import study_script

if __name__ == "__main__":
    raise SystemExit(study_script("table1"))
