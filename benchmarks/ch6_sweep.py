"""Thesis chapter 6 parameter analysis of BIOiB: Tables 6.6-6.11 and 6.14-6.16, over seeds.

Runs ``configs/experiments/ch6_sweep.yaml``: the top-level grid (penaltyFactor x W_target x
W_flock x order, Tables 6.6-6.9) and its ``variants`` (target_threshold, the wait move,
euclidean vs. geodesic). For every grid point it prints the outcome over seeds (success rate,
median iterations and IQR over the successful seeds, median computation time) and the
section 6.3.1 KPIs computed from those medians:

* Avg. Time/Iter = time / iterations (lower is better),
* Penalty effectiveness = W_flock / (penaltyFactor x iterations) (higher is better),
* Optimality = |W_flock - W_target| / W_target (lower is better),
* Time/Unit val. = time / W_target (lower is better; the thesis' compromise indicator).

As in section 6.3.2 the best value of each KPI is marked (bold) among successful grid points
only: here, points that reach every goal on at least half of the seeds. Time is the policy's
own computation time (``policy_seconds``), the counterpart of the thesis' MATLAB time.

    python benchmarks/ch6_sweep.py [--config PATH] [--seeds N] [--max-steps T] [--only TEXT]
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from ch5_bioib import REPO, fmt, load_yaml, make_policy, run_cell  # noqa: E402

KPIS = (  # name, better ("min" or "max")
    ("time_per_iter", "min"),
    ("penalty_effectiveness", "max"),
    ("optimality", "min"),
    ("time_per_unit", "min"),
)
SUCCESS_FLOOR = 0.5


def sweeps(config: dict[str, Any]) -> list[dict[str, Any]]:
    """The top-level sweep and every variant, with the top level's fields filled in."""
    top = {k: v for k, v in config.items() if k != "variants"}
    top.setdefault("name", "main")
    out = [top]
    for i, variant in enumerate(config.get("variants") or []):
        if not isinstance(variant, dict) or "grid" not in variant:
            raise SystemExit(f"ch6 config: variants[{i}] must be a mapping with a 'grid'")
        out.append({**top, **variant})
    return out


def outcome(records: list[dict], options: dict[str, Any]) -> dict[str, float]:
    ok = [r for r in records if r["success"]]
    its = np.array([r["makespan"] for r in ok], dtype=float)
    secs = np.array([r["policy_seconds"] for r in ok], dtype=float)
    out = {"success": len(ok) / len(records), "isr": float(np.mean([r["isr"] for r in records])),
           "iterations": np.nan, "iqr": np.nan, "time": np.nan,
           "impulses": float(np.median([r.get("random_impulses", 0) for r in records])),
           "waits": float(np.median([r.get("waits", 0) for r in records]))}
    for name, _ in KPIS:
        out[name] = np.nan
    if its.size:
        q1, q3 = np.percentile(its, [25, 75])
        it, t = float(np.median(its)), float(np.median(secs))
        wt, wf, pf = options["w_target"], options["w_flock"], options["penalty_factor"]
        out.update(iterations=it, iqr=float(q3 - q1), time=t, time_per_iter=t / it,
                   penalty_effectiveness=wf / (pf * it) if pf > 0 else np.inf,
                   optimality=abs(wf - wt) / wt if wt > 0 else np.inf,
                   time_per_unit=t / wt if wt > 0 else np.inf)
    return out


def best_marks(rows: list[dict[str, float]]) -> dict[str, int | None]:
    """Index of the best row per KPI among rows that succeed often enough."""
    marks: dict[str, int | None] = {}
    good = [i for i, r in enumerate(rows) if r["success"] >= SUCCESS_FLOOR and np.isfinite(r["time"])]
    for name, better in KPIS + (("iterations", "min"),):
        vals = [(rows[i][name], i) for i in good if np.isfinite(rows[i][name])]
        if not vals:
            marks[name] = None
            continue
        marks[name] = (min(vals) if better == "min" else max(vals, key=lambda v: (v[0], -v[1])))[1]
    return marks


def run_sweep(sweep: dict[str, Any], seeds_override: int | None, max_steps_override: int | None) -> None:
    from baselines.scripted.bioib import BIOiBParams

    if sweep.get("policy", "bioib") != "bioib":
        raise SystemExit(f"ch6 sweep {sweep['name']!r}: policy must be bioib")
    seeds_cfg = sweep["seeds"]
    start = int(seeds_cfg.get("start", 0))
    count = seeds_override if seeds_override is not None else int(seeds_cfg.get("count", 5))
    seeds = range(start, start + count)
    max_steps = max_steps_override or int(sweep.get("max_steps", 1000))
    base = dict((sweep.get("base") or {}).get("options") or {})
    grid = sweep["grid"]
    keys = list(grid)
    env_kw = dict(sweep.get("env") or {})
    for entry in sweep["worlds"]:
        label, world = entry["name"], entry["world"]
        rows, points = [], []
        t0 = time.perf_counter()
        for values in itertools.product(*(grid[k] for k in keys)):
            options = {**base, **dict(zip(keys, values, strict=True))}
            full = BIOiBParams.from_dict(options).to_dict()
            recs = run_cell(world, lambda o=options: make_policy("bioib", o), seeds, max_steps, env_kw)
            rows.append(outcome(recs, full))
            points.append(values)
        print(f"  {sweep['name']} / {label}: {len(points)} points in {time.perf_counter() - t0:.0f} s",
              file=sys.stderr)
        print_table(sweep["name"], label, world, keys, points, rows, len(seeds), max_steps)
        print_contrasts(keys, points, rows)
        sys.stdout.flush()


def print_table(name, label, world, keys, points, rows, n_seeds, max_steps) -> None:
    marks = best_marks(rows)
    print(f"\n### {name}: {label} (`{world}`), {n_seeds} seeds, max_steps {max_steps}\n")
    cols = keys + ["success", "ISR", "iterations", "IQR", "time [s]", "impulses", "Avg. Time/Iter",
                   "Penalty eff.", "Optimality", "Time/Unit val."]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for i, (values, r) in enumerate(zip(points, rows, strict=True)):
        def cell(key, digits=3, r=r, i=i):
            text = fmt(r[key], digits)
            return f"**{text}**" if marks.get(key) == i else text
        compromise = " (compromise)" if marks.get("time_per_unit") == i else ""
        print("| " + " | ".join(str(v) for v in values) + f" | {r['success']:.2f} | {r['isr']:.2f} | "
              f"{cell('iterations')} | {fmt(r['iqr'])} | {fmt(r['time'])} | {fmt(r['impulses'])} | "
              f"{cell('time_per_iter')} | {cell('penalty_effectiveness')} | {cell('optimality')} | "
              f"{cell('time_per_unit')}{compromise} |")


def print_contrasts(keys, points, rows) -> None:
    """For each categorical key, its effect pooled over the numeric grid values, separately for
    every combination of the other categorical keys (so metrics or orders are not mixed)."""
    cats = [k for k in ("target_metric", "order", "allow_wait") if k in keys]
    for key in cats:
        j = keys.index(key)
        others = [keys.index(k) for k in cats if k != key]
        for group in dict.fromkeys(tuple(p[o] for o in others) for p in points):
            parts = []
            for value in dict.fromkeys(p[j] for p in points):
                sel = [r for p, r in zip(points, rows, strict=True)
                       if p[j] == value and tuple(p[o] for o in others) == group]
                its = [r["iterations"] for r in sel if np.isfinite(r["iterations"])]
                parts.append(f"{key}={value}: success {np.mean([r['success'] for r in sel]):.2f}, "
                             f"ISR {np.mean([r['isr'] for r in sel]):.2f}, median iterations "
                             f"{fmt(float(np.median(its))) if its else '-'}")
            where = ", ".join(f"{keys[o]}={v}" for o, v in zip(others, group, strict=True))
            print(f"\n> {where + ': ' if where else ''}" + "; ".join(parts))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(REPO / "configs/experiments/ch6_sweep.yaml"))
    ap.add_argument("--seeds", type=int, help="override every sweep's number of seeds")
    ap.add_argument("--max-steps", type=int, help="override max_steps")
    ap.add_argument("--only", help="run the sweeps whose name contains this text")
    args = ap.parse_args(argv)
    config = load_yaml(args.config)
    todo = [s for s in sweeps(config) if not args.only or args.only in s["name"]]
    if not todo:
        raise SystemExit(f"no sweep name contains {args.only!r}")
    print(f"# {config.get('name', 'ch6')}: {Path(args.config).name}, env {config.get('env') or {}}")
    for sweep in todo:
        run_sweep(sweep, args.seeds, args.max_steps)


if __name__ == "__main__":
    main()
