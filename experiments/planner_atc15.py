#!/usr/bin/env python3
"""Issue #15's goal measures (docs/results/planner.md): the shipped configs/atc/plan.yaml (with
RRT*, the shipped planner then; issue #36 made astar_refine the default) against the shortest path
(w_c = 0) on the tuning cases (plan_pairs.yaml + the demo pair) and on the held-out cases
(plan_pairs_holdout.yaml), with the authors' full-day CLiFF-map and, if given, a NeMo model; then
the convergence run (20 000 iterations on plan_pairs.yaml) and experiments/planner_goals.py.
Chooses nothing: the defaults were chosen by experiments/planner_sweep.py on the tuning cases.

    experiments/planner_atc15.py BUILD_DIR OUT_DIR [NEMO_MODEL]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.planner_atc import config, plan  # noqa: E402
from experiments.planner_sweep import tuning_pairs  # noqa: E402


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    build, out, nemo = common.enter_root(sys.argv[1], common.argv(2, "out/planner15"),
                                         common.argv(3, ""))
    lhmp = common.lhmp_binary(build)
    os.makedirs(out, exist_ok=True)
    cfg = config(f"{out}/plan_rrtstar.yaml", drop_weight=False)
    tuning = tuning_pairs(f"{out}/tuning_pairs.yaml")
    holdout = "configs/atc/plan_pairs_holdout.yaml"
    cliff = common.authors_full_day_map()
    runs = [(cliff, "cliff-matlab-csv", "cliff")] + ([(nemo, "", "nemo")] if nemo else [])
    dirs = []
    for m, fmt, name in runs:
        for pairs, kind in ((tuning, "final"), (holdout, "holdout")):
            plan(lhmp, m, fmt, cfg, pairs, f"{out}/{kind}_{name}", "--baseline-w-c", "0")
            dirs.append(f"{out}/{kind}_{name}")
    plan(lhmp, cliff, "cliff-matlab-csv", cfg, "configs/atc/plan_pairs.yaml", f"{out}/conv",
         "--iterations", "20000")
    common.run([sys.executable, os.path.join(common.ROOT, "experiments", "planner_goals.py"), *dirs,
                "--convergence", f"{out}/conv", "--curve-svg", f"{out}/convergence.svg"])


if __name__ == "__main__":
    main()
