"""Best Cone in the generic shape with an elliptic body (eccentricity 0 to 0.8): fraction identified as the mean-radius cylinder.

Run python studies/eccentricity.py [--trials N] [--workers N] [--resume] [--store PATH], the same as
``tactile-opt study eccentricity ...``; draw its figures with ``tactile-opt figures``. The study's
config is ``tactile_opt.studies.STUDIES["eccentricity"]``.
"""

from tactile_opt.cli import study_script

if __name__ == "__main__":
    raise SystemExit(study_script("eccentricity"))
