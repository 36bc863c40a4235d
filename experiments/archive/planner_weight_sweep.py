#!/usr/bin/env python3
"""MoD weight sweep on one ATC pair (east_to_west, 17:00 JST) with the authors' full-day CLiFF-map:
length vs MoD cost vs against-flow share as w_c grows (docs/results/planner.md, issue #6).
Chooses nothing; retired (experiments/archive/README.md): its only result is that record; the
weight was chosen later by experiments/planner_sweep.py on all tuning cases.

    experiments/archive/planner_weight_sweep.py BUILD_DIR [OUT_DIR] [COST]   (out/planner_sweep, upstream)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
from experiments import common  # noqa: E402
from experiments.planner_atc import config  # noqa: E402


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    build, out = common.enter_root(sys.argv[1], common.argv(2, "out/planner_sweep"))
    cost = common.argv(3, "upstream")
    lhmp = common.lhmp_binary(build)
    os.makedirs(out, exist_ok=True)
    cfg = config(f"{out}/plan.yaml", cost, drop_weight=False)
    rows = []
    for w in ("0", "0.25", "0.5", "1", "2", "4"):
        common.run([lhmp, "plan", "--map", common.authors_full_day_map(), "--map-format",
                    "cliff-matlab-csv", "--occupancy", "configs/atc/map.yaml", "--config", cfg,
                    "--start", "41", "-17", "3.1416", "--goal", "-23", "1", "3.1416", "--time",
                    "1351065600", "--w-c", w, "--json", f"{out}/w{w}.json", "--png", f"{out}/w{w}.png"],
                   quiet=True)
        j = common.load_json(f"{out}/w{w}.json")
        rows.append([w, f"{j['length_m']:.1f}", f"{j['mod_cost']:.1f}",
                     f"{j['against_flow_fraction']:.3f}", f"{j['total_cost']:.1f}"])
    print("\n".join(common.table(["w_c", "length [m]", f"MoD cost ({cost})", "against-flow share",
                                  "total cost"], rows)))


if __name__ == "__main__":
    main()
