"""Field mode: the truth-free stop against the oracle stop, on the same seeds in one run (issue 16).

Usage::

    python benchmarks/bench_field_mode.py [--seeds 5] [--first-seed 1000] [--workers 2]
        [--envs junction,generic,lab_tank,elbow90,tee,oval_casing]
        [--arms oracle,confidence[,touches,openings,bores]]
        [--max-touches 400] [--max-path 100] [--report-only]

Each environment is explored by ``info-gain`` at 1 mm noise and 1 % tolerance twice per seed:
with the paper's oracle stop and with the truth-free stop (``stop="confidence"``: simultaneous
95 % intervals within tolerance, χ² adequacy of the fitted kinds, and the strategy's
completeness test, the tip sent straight to what that test flags: info-gain's
``truth_free_options``, ``coverage_mode``). On request a third arm, ``touches``, is the
truth-free stop without it (the rule before: flagged places reached only through the
objective's lines), and a fourth, ``openings``, covers each bore to half its radius
(``bore_coverage`` 0.5: a reducing tee's branch is not passed over), a fifth, ``bores``, to
its radius. A fitting family (``elbow90``, ``tee``, ``reducer``, ...) is drawn afresh from
each seed (random dimensions). Seeds start at ``--first-seed`` (default 1000):
settings were chosen on development seeds 0–3, never on the seeds reported here.

Touches, path [m] and modelled motion time [s] are reported separately; a *false stop* is a
truth-free stop the oracle does not confirm. Cases are stored one JSON line each in
``benchmarks/results/field_mode_cases.jsonl`` and skipped when already there (resumable:
rerun with a larger ``--seeds`` to add seeds). Writes ``benchmarks/results/field_mode.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT.parent))  # run from a checkout without installing

from _run_tables import failure_lines, write_report  # noqa: E402

ENVS = ("junction", "generic", "lab_tank", "elbow90", "tee", "oval_casing")
#: The runs compared, by label: (stop rule, info-gain options). ``confidence`` takes info-gain's
#: truth-free defaults (the tip sent to what the completeness test flags); ``touches`` turns
#: that off; ``openings`` covers every bore to half its radius.
ARMS = {
    "oracle": ("oracle", {}),
    "confidence": ("confidence", {}),
    "touches": ("confidence", {"coverage_mode": False}),
    "openings": ("confidence", {"bore_coverage": 0.5}),
    "bores": ("confidence", {"bore_coverage": 1.0}),
}
STOPS = tuple(ARMS)
STRATEGY = "info-gain"
CASES = ROOT / "results" / "field_mode_cases.jsonl"
#: Touch ratio goal (truth-free / oracle) and false-stop goal.
RATIO_GOAL, FALSE_GOAL = 2.0, 0.05


def case_id(env: str, stop: str, seed: int) -> str:
    return f"{env}/{STRATEGY}/{stop}/seed{seed}"


def one(args: tuple[str, str, int, int]) -> dict:
    """One run; a failure is recorded with its error and the sweep goes on."""
    from tactile_opt.runs.execution import execute
    from tactile_opt.runs.spec import RunSpec

    env, arm, seed, max_touches, max_path = args
    stop, options = ARMS[arm]
    out = {"id": case_id(env, arm, seed), "env": env, "stop": arm, "seed": seed}
    tic = time.perf_counter()
    try:
        spec = RunSpec.from_dict(
            {
                "environment": {"name": env},
                "strategy": {"name": STRATEGY, "options": options},
                "stop": stop,
                "limits": {"max_touches": max_touches, "max_path": max_path},
            }
        )
        rec = execute(spec, seed).record
        out.update(
            touches=rec.n_touches,
            path_m=float(rec.path_length),
            time_s=float(rec.motion_time),
            stopped=bool(rec.identified),
            oracle_ok=bool(rec.oracle_identified),
            stop_reason=rec.stop_reason,
        )
    except Exception as exc:  # recorded, the sweep goes on
        out["error"] = f"{type(exc).__name__}: {exc}"
    out["wall_s"] = time.perf_counter() - tic
    return out


def _load() -> dict[str, dict]:
    if not CASES.exists():
        return {}
    rows = [json.loads(line) for line in CASES.read_text().splitlines() if line.strip()]
    return {r["id"]: r for r in rows}


def _ms(vals: list[float]) -> str:
    if not vals:
        return "–"
    sd = np.std(vals, ddof=1) if len(vals) > 1 else 0.0
    return f"{np.mean(vals):.1f} ± {sd:.1f}"


def _table(rows: list[dict], envs: list[str], arms: list[str]) -> tuple[list[str], dict]:
    lines = [
        "| env | stop | runs | stopped | oracle ok | false stops | touches | path [m] | "
        "motion time [s] | touches ratio |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    falses = {a: [0, 0] for a in arms if ARMS[a][0] != "oracle"}
    for env in envs:
        by = {s: [r for r in rows if r["env"] == env and r["stop"] == s] for s in arms}
        ok_oracle = [r["touches"] for r in by.get("oracle", []) if r["stopped"]]
        for stop in arms:
            rs = by[stop]
            if not rs:
                continue  # an arm not run in this environment: see "Not run"
            stopped = [r for r in rs if r["stopped"]]
            free = stop in falses
            false = [r for r in stopped if not r["oracle_ok"]] if free else []
            if free:
                falses[stop][0] += len(false)
                falses[stop][1] += len(stopped)
            ratio = "–"
            if free and ok_oracle and stopped:
                ratio = f"{np.mean([r['touches'] for r in stopped]) / np.mean(ok_oracle):.2f}×"
            lines.append(
                f"| {env} | {stop} | {len(rs)} | {len(stopped)} | "
                f"{sum(r['oracle_ok'] for r in rs)} | {len(false) if free else '–'}"
                f" | {_ms([r['touches'] for r in stopped])} | {_ms([r['path_m'] for r in stopped])}"
                f" | {_ms([r['time_s'] for r in stopped])} | {ratio} |"
            )
    return lines, falses


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--envs", default=",".join(ENVS))
    ap.add_argument("--max-touches", type=int, default=400)
    ap.add_argument(
        "--max-path",
        type=float,
        default=100.0,
        help="path limit of a run [m] (default 100: the truth-free stop slides along every "
        "bore, about 2 pi metres of path per metre of bore at pitch one radius)",
    )
    ap.add_argument("--arms", default="oracle,confidence", help="which runs: " + ", ".join(ARMS))
    ap.add_argument(
        "--report-only", action="store_true", help="write the report from the stored cases"
    )
    args = ap.parse_args()
    envs = [e for e in args.envs.split(",") if e]
    arms = [a for a in args.arms.split(",") if a]
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    done = _load()
    todo = [
        (env, stop, seed, args.max_touches, args.max_path)
        for seed in seeds
        for env in envs
        for stop in arms
        if case_id(env, stop, seed) not in done and not args.report_only
    ]
    tic = time.perf_counter()
    CASES.parent.mkdir(exist_ok=True)
    with ProcessPoolExecutor(args.workers) as pool, CASES.open("a") as store:
        futures = [pool.submit(one, case) for case in todo]
        for i, future in enumerate(as_completed(futures), 1):  # stored as each one ends
            row = future.result()
            store.write(json.dumps(row) + "\n")
            store.flush()
            done[row["id"]] = row
            print(f"[{i}/{len(todo)}] {row['id']}: {row.get('touches', row.get('error'))}")
    wall = time.perf_counter() - tic
    ids = [case_id(e, s, k) for k in seeds for e in envs for s in arms]
    missing = [i for i in ids if i not in done]
    rows = [done[i] for i in ids if i in done]
    failed = [r for r in rows if "error" in r]
    rows = [r for r in rows if "error" not in r]
    table, falses = _table(rows, envs, arms)
    cmd = (
        f"python benchmarks/bench_field_mode.py --seeds {args.seeds} --first-seed "
        f"{args.first_seed} --workers {args.workers} --envs {','.join(envs)} "
        f"--arms {','.join(arms)} --max-path {args.max_path:g}"
    )
    lines = [
        "# Field mode: truth-free stop vs oracle stop (issue 16)",
        "",
        f"`{cmd}` — {STRATEGY}, 1 mm noise, 1 % tolerance, seeds {seeds.start}–"
        f"{seeds.stop - 1} ({args.seeds} per environment and stop rule; the goal is 20), "
        f"touch limit {args.max_touches}, path limit {args.max_path:g} m; this invocation "
        f"ran {len(todo)} new cases in "
        f"{wall:.0f} s (the others were stored by earlier invocations).",
        "No setting was tuned on these seeds: the truth-free rule's thresholds come from "
        "earlier rounds (issue 9, development seeds 100–139 and 200–239); the coverage "
        "mode that goes to what the completeness test flags adds none and was built on "
        "development seeds 0–3 (junction, generic, lab_tank, elbow90, reducer, tee); the "
        "wall sweeps (the tip slid along each bore, ``sweep_pitch`` 1) were built on "
        "development seeds 0–3 and on the false stops of the 2000–2019 round (tee 2001, "
        "2003, 2010; junction 2007, 2012; lab_tank 2002), measured first on seeds "
        "3000–3019, and the check of what a slide reads against the map was built on "
        "development seeds 4000–4019 (the oval casing's false stops there), and the rule "
        "that a slid helix point lies at least union_margin outside a joined bore on "
        "junction seed 2005 and checked on junction and tee seeds 2000–2009, so the round "
        "reported from 5000 on (from 7000 on for that rule) is fresh for every setting; the "
        "fittings are drawn afresh from each seed.",
        "",
        *table,
        "",
        "Means ± sd over the runs that stopped; touches ratio: mean truth-free touches over "
        f"mean oracle-stop touches (goal ≤ {RATIO_GOAL:g}× in every environment). False stops "
        "(a truth-free stop the oracle does not confirm): "
        + "; ".join(
            f"{a}: {n} of {m} stops ({100 * n / max(m, 1):.1f} %)" for a, (n, m) in falses.items()
        )
        + f" (goal ≤ {100 * FALSE_GOAL:g} % overall).",
    ]
    if missing:
        per: dict[str, int] = {}
        for i in missing:
            env, _, arm, _ = i.split("/")
            per[f"{env}/{arm}"] = per.get(f"{env}/{arm}", 0) + 1
        lines.append(
            "Not run (cases of this command not in the store): "
            + ", ".join(f"{k} ×{n}" for k, n in per.items())
            + "."
        )
    if failed:
        lines.append(f"Failed cases (error recorded): {', '.join(r['id'] for r in failed)}.")
    lines += failure_lines(
        [{**r, "identified": r["stopped"]} for r in rows], lambda r: f"{r['env']}/{r['stop']}"
    )
    write_report("field_mode", lines)


if __name__ == "__main__":
    main()
