#!/usr/bin/env python3
"""Flow-aware planning on the ATC map with the authors' full-day CLiFF-map (docs/results.md
section 5; docs/results/planner.md): every pair of configs/atc/plan_pairs.yaml, MoD-aware (each
cost: dtc, upstream, intensity) against the plain shortest path (w_c = 0), then the tables of
experiments/planner_summary.py. Chooses nothing. `config` and `plan` below are what
experiments/planner_atc_ours.py and experiments/planner_atc15.py run too.

    experiments/planner_atc.py [BUILD_DIR] [OUT_DIR]      (default build, out/planner_atc)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments import planner_summary  # noqa: E402


def config(path, cost=None, drop_weight=True):
    """PATH: configs/atc/plan.yaml with RRT* as the planner (these results were measured with it;
    issue #36 made astar_refine the shipped planner), and COST with its default weight."""
    with open("configs/atc/plan.yaml") as f:
        text = common.set_key(f.read(), "planner", "rrtstar")
    if cost:
        text = common.set_key(text, "cost", cost)
    if drop_weight:
        text = common.set_key(text, "w_c", None)
    common.atomic_write(path, text)
    return path


def plan(lhmp, map_path, fmt, cfg, pairs, out_dir, *args):
    """lhmp plan --pairs PAIRS with the ATC walkable mask into OUT_DIR."""
    common.run([lhmp, "plan", "--map", map_path, *(["--map-format", fmt] if fmt else []),
                "--occupancy", "configs/atc/map.yaml", "--config", cfg, "--pairs", pairs,
                "--out-dir", out_dir, *args])


def main():
    lhmp, out = common.entry("out/planner_atc", positional=True)
    for cost in ("dtc", "upstream", "intensity"):
        print(f"== {cost}", file=sys.stderr, flush=True)
        plan(lhmp, common.authors_full_day_map(), "cliff-matlab-csv",
             config(f"{out}/plan_{cost}.yaml", cost), "configs/atc/plan_pairs.yaml",
             f"{out}/cliff_{cost}", "--baseline-w-c", "0")
    planner_summary.main([f"{out}/cliff_{c}" for c in ("dtc", "upstream", "intensity")])


if __name__ == "__main__":
    main()
