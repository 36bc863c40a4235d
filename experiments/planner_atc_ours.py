#!/usr/bin/env python3
"""Flow-aware planning on the ATC map with our own maps (issue #6; docs/results.md section 5;
docs/results/planner.md): NeMo (experiments/nemo_atc.py) and the hourly CLiFF-maps
(configs/atc/cliff_hourly.yaml) with DTC, the STeF-map (configs/atc/stef.yaml) with upstream on its
heading bins; each against the plain shortest path (w_c = 0). Chooses nothing.

    experiments/planner_atc_ours.py BUILD_DIR MAPS_DIR [OUT_DIR]
MAPS_DIR holds nemo_atc.nemo, atc_cliff_hourly.yaml (+ its .lhmp files) and atc_stef.stef.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments import planner_summary  # noqa: E402
from experiments.planner_atc import config, plan  # noqa: E402

RUNS = [("nemo", "nemo_atc.nemo", "dtc"), ("cliff_hourly", "atc_cliff_hourly.yaml", "dtc"),
        ("stef", "atc_stef.stef", "upstream")]


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    build, maps, out = common.enter_root(sys.argv[1], sys.argv[2], common.argv(3, "out/planner_atc"))
    lhmp = common.lhmp_binary(build)
    os.makedirs(out, exist_ok=True)
    for name, m, cost in RUNS:
        print(f"== {name} ({cost})", file=sys.stderr, flush=True)
        plan(lhmp, f"{maps}/{m}", "", config(f"{out}/plan_{cost}.yaml", cost),
             "configs/atc/plan_pairs.yaml", f"{out}/{name}_{cost}", "--baseline-w-c", "0")
    planner_summary.main([f"{out}/{name}_{cost}" for name, _, cost in RUNS])


if __name__ == "__main__":
    main()
