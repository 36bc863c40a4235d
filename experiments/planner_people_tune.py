#!/usr/bin/env python3
"""How the people.* defaults of configs/atc/plan.yaml were chosen (issue #36; docs/results/planner.md,
"Defaults of people.* chosen on validation"): the replay of experiments/planner_replay.py with the
train-side persons as people (the ATC *_train files, never a test person; a tuning entry:
common.tuning()) at other planning times than the reported replay's (10:05 and every 80 minutes),
one run per candidate (people.weight, people.radius_m) at horizon 30 s.

Chose the shipped `weight: 2.0`, `radius_m: 1.0`, `horizon_s: 30.0` by the rule: the largest
reduction of close encounters against the flow-only path, among the candidates whose mean
traversal is at most 5 % longer than flow-only's and whose against-flow share rises by at most
0.05. (The record's table counts 60 cases, where eight times of the 12 pairs make 96; it does
not say which times ran.)

    experiments/planner_people_tune.py --map cliff_hourly_train/atc.yaml --out out/p36/tune
        [--lhmp build/apps/lhmp] [--threads 1] [--report-only] [--to 20:00]
Writes OUT/<candidate>/replay.json (experiments/planner_replay.py) and OUT/tune.json.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments import planner_replay  # noqa: E402

CANDIDATES = {"w2_r1": ("2", "1.0"), "w10_r1": ("10", "1.0"), "w5_r2": ("5", "2.0")}
MAX_TRAVERSAL_RATIO, MAX_AGAINST_RISE = 1.05, 0.05


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lhmp", default=common.lhmp_binary())
    ap.add_argument("--map", required=True)
    ap.add_argument("--map-format", default="")
    ap.add_argument("--out", required=True)
    ap.add_argument("--threads", default="1")
    ap.add_argument("--to", default="20:00")
    ap.add_argument("--report-only", action="store_true")
    a = ap.parse_args()
    common.tuning()
    people = common.atc_files("train")
    rows = {}
    for name, (w, r) in CANDIDATES.items():
        s = planner_replay.main(
            ["--lhmp", a.lhmp, "--map", a.map, *(["--map-format", a.map_format] if a.map_format else []),
             "--out", os.path.join(a.out, name), "--people", *people, "--set", f"people.weight={w}",
             f"people.radius_m={r}", "people.horizon_s=30.0", "--from", "10:05", "--to", a.to,
             "--every-min", "80", "--threads", a.threads, *(["--report-only"] if a.report_only else [])])
        rows[name] = {"weight": float(w), "radius_m": float(r), "cases": s["cases"],
                      "reduction": s["encounter_reduction_vs_flow_only"],
                      "traversal_ratio": s["traversal_ratio_aware_vs_flow_only"],
                      "against_rise": s["against_flow_rise_aware_vs_flow_only"],
                      "p": s["wilcoxon_flow_only_minus_aware"]["p"]}
    ok = [n for n, x in rows.items() if x["reduction"] is not None
          and x["traversal_ratio"] <= MAX_TRAVERSAL_RATIO and x["against_rise"] <= MAX_AGAINST_RISE]
    chosen = max(ok, key=lambda n: rows[n]["reduction"]) if ok else None
    print("\n".join(common.table(
        ["candidate", "cases", "reduction", "one-sided p", "traversal aware / flow-only",
         "against-flow rise"],
        [[n + (" **(chosen)**" if n == chosen else ""), x["cases"],
          "—" if x["reduction"] is None else f"{100 * x['reduction']:.1f} %", f"{x['p']:.3g}",
          f"{x['traversal_ratio']:.3f}", f"{x['against_rise']:+.3f}"] for n, x in rows.items()])))
    common.write_json(os.path.join(a.out, "tune.json"), {"chosen": chosen, "rows": rows})


if __name__ == "__main__":
    main()
