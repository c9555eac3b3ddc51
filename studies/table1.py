"""Table I: the laboratory junction, stop when both radii are within 2 %: touches, distance and time of USD, Best Cone and Semi-random.

Run python studies/table1.py [--trials N] [--workers N] [--resume] [--store PATH], the same as
``tactile-opt study table1 ...``; draw its figures with ``tactile-opt figures``. The study's
config is ``tactile_opt.studies.STUDIES["table1"]``.
"""

from tactile_opt.cli import study_script

if __name__ == "__main__":
    raise SystemExit(study_script("table1"))
