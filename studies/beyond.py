"""Beyond the paper (issue 9): info-gain and the GPIS baseline beside Best Cone.

Three studies, run in order: ``beyond_fig5`` (junction and generic, 1 mm noise, 1 %, 20 trials),
``beyond_irregular`` (junction walls varying by 0.1 / 1 / 2 % of the radius, 10 trials) and
``beyond_table1`` (the laboratory junction, both radii within 2 %, 10 trials).

Run ``python studies/beyond.py [--trials N] [--workers N] [--resume] [--store PATH]``, the same
as ``tactile-opt study beyond ...``; draw the figures with ``tactile-opt figures``. The configs
are ``tactile_opt.studies.STUDIES["beyond_fig5"]`` and so on.
"""

from tactile_opt.cli import study_script

if __name__ == "__main__":
    raise SystemExit(study_script("beyond"))
