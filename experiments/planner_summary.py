#!/usr/bin/env python3
"""Markdown tables from `lhmp plan --pairs ... --baseline-w-c 0` summaries (docs/results/planner.md).
Chooses nothing (experiments/planner_atc.py and planner_atc_ours.py print it).
Usage: planner_summary.py OUT_DIR [OUT_DIR ...]   (each holds summary.json)"""
import json
import os
import sys


def main(dirs):
    for d in dirs:
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        with open(os.path.join(d, "plan.effective.yaml")) as f:
            cfg = dict(l.split(": ", 1) for l in f.read().splitlines() if ": " in l and not l.startswith("#"))
        print(f"\n### {os.path.basename(d)} — cost {cfg['cost']}, w_c {cfg['w_c']} vs w_c 0 "
              f"({cfg['state_space']}, {cfg['iterations']} iterations, seed {cfg['seed']})\n")
        print("| pair | length aware / plain [m] | MoD cost aware / plain | against-flow aware / plain "
              "| solved | all free | time aware / plain [s] |")
        print("|---|---|---|---|---|---|---|")
        sums = {"la": 0, "lp": 0, "ma": 0, "mp": 0, "aa": 0, "ap": 0}
        n = 0
        for p in s["pairs"]:
            a, b = p["aware"], p["baseline"]
            print(f"| {p['name']} | {a['length_m']:.1f} / {b['length_m']:.1f} | {a['mod_cost']:.1f} / "
                  f"{b['mod_cost']:.1f} | {a['against_flow_fraction']:.3f} / {b['against_flow_fraction']:.3f} "
                  f"| {a['solved']} / {b['solved']} | {a['all_states_free']} / {b['all_states_free']} "
                  f"| {a['time_s']:.1f} / {b['time_s']:.1f} |")
            if a["solved"] and b["solved"]:
                n += 1
                sums["la"] += a["length_m"]; sums["lp"] += b["length_m"]
                sums["ma"] += a["mod_cost"]; sums["mp"] += b["mod_cost"]
                sums["aa"] += a["against_flow_fraction"]; sums["ap"] += b["against_flow_fraction"]
        if n:
            print(f"| **mean of {n}** | {sums['la']/n:.1f} / {sums['lp']/n:.1f} | {sums['ma']/n:.1f} / "
                  f"{sums['mp']/n:.1f} | {sums['aa']/n:.3f} / {sums['ap']/n:.3f} | | | |")


if __name__ == "__main__":
    main(sys.argv[1:])
