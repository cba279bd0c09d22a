"""Compile and plan worlds × seeds in parallel from Python, on Ray or with concurrent.futures.

Each job is ``tsc.plan(world, seed=...)``: what ``tsc plan WORLD --seed S --format json``
does (compile, refine, plan, run the rollouts in the world), and what one row of
``tsc sweep`` does; the rows are the same numbers ``tsc sweep`` prints for those seeds.

    # without Ray: threads (tsc releases the GIL, so the jobs run side by side)
    python python/examples/sweep.py examples/lever.tw examples/gate.tw --seeds 0-3 --workers 2

    # on Ray: a local Ray with 2 workers, or a cluster's address
    python python/examples/sweep.py examples/*.tw --seeds 0-19 --backend ray --workers 2
    python python/examples/sweep.py examples/*.tw --seeds 0-19 --backend ray --address auto

On a cluster, every node needs the package installed and the world files at the same
paths (or a Ray ``runtime_env`` with a ``working_dir`` that holds them).
``--format json`` prints the rows as JSON, one object per (world, seed), in order.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from concurrent.futures import ThreadPoolExecutor


def job(world: str, seed: int, rollouts: int, time_limit: float) -> dict:
    """One row: compile, refine, plan and run ``world`` with ``seed``."""
    import tsc

    r = tsc.plan(os.path.abspath(world), seed=seed, rollouts=rollouts, time_limit=time_limit)
    success = r["world_success_rate"]
    p = r["model_goal_probability"]
    return {
        "world": world,
        "seed": seed,
        "world_success_rate": success,
        "model_goal_probability": p,
        "gap": abs(p - success),
        "plan_length": len(r["plan"]),
        "time_capped": r["time_capped"],
    }


def jobs(worlds, seeds):
    return [(w, s) for w in worlds for s in seeds]


def sweep_futures(worlds, seeds, rollouts=50, time_limit=60.0, workers=2) -> list[dict]:
    """The sweep on a thread pool of ``workers``."""
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(job, w, s, rollouts, time_limit) for w, s in jobs(worlds, seeds)]
        return [f.result() for f in futures]


def sweep_ray(worlds, seeds, rollouts=50, time_limit=60.0, workers=2, address=None) -> list[dict]:
    """The sweep as Ray tasks: a local Ray with ``workers`` CPUs, or the cluster at
    ``address``."""
    import ray

    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(job)
        refs = [remote.remote(w, s, rollouts, time_limit) for w, s in jobs(worlds, seeds)]
        return ray.get(refs)
    finally:
        if started:
            ray.shutdown()


def parse_seeds(text: str) -> list[int]:
    """``0-19``, ``3``, ``0,2,5-7``: as ``tsc sweep --seeds``."""
    seeds: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        seeds.extend(range(int(lo), int(hi or lo) + 1))
    return seeds


def table(rows: list[dict]) -> str:
    lines = ["| world | seed | success | model p | gap |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r['world']} | {r['seed']} | {r['world_success_rate']:.2f} | "
            f"{r['model_goal_probability']:.2f} | {r['gap']:.3f} |"
        )
    ok = sum(r["world_success_rate"] >= 0.95 for r in rows)
    mean_gap = sum(r["gap"] for r in rows) / max(len(rows), 1)
    lines.append(f"\n{ok} of {len(rows)} seeds at 0.95 or more; mean gap {mean_gap:.3f}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("worlds", nargs="+")
    ap.add_argument("--seeds", default="0-19")
    ap.add_argument("--rollouts", type=int, default=50)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--backend", choices=["futures", "ray"], default="futures")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--address", default=None, help="a Ray cluster's address (ray backend)")
    ap.add_argument("--format", choices=["table", "json"], default="table")
    a = ap.parse_args(argv)
    seeds = parse_seeds(a.seeds)
    if a.backend == "ray":
        rows = sweep_ray(a.worlds, seeds, a.rollouts, a.time_limit, a.workers, a.address)
    else:
        rows = sweep_futures(a.worlds, seeds, a.rollouts, a.time_limit, a.workers)
    print(json.dumps(rows, indent=1) if a.format == "json" else table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
