#!/usr/bin/env python3
"""Markdown tables from `lhmp predict` JSON files (docs/results/predictor.md).

Usage: scripts/predictor_table.py OUT/*.json
Prints, per file, ADE/FDE at every horizon (most likely rollout, mean ± std over trajectories),
min-over-k and the number of trajectories, then a 60 s summary table.
"""
import json
import os
import sys


def main(paths):
    runs = []
    for p in paths:
        with open(p) as f:
            j = json.load(f)
        if "horizons" not in j:
            continue
        runs.append((os.path.splitext(os.path.basename(p))[0], j))
    if not runs:
        sys.exit("no lhmp predict JSON given")
    horizons = [h["horizon_s"] for h in runs[0][1]["horizons"]]
    last = horizons[-1]
    print(f"### At {last:g} s (most likely rollout; min over k; mean over k)\n")
    print("| run | n | ADE [m] | FDE [m] | minADE | minFDE | avgADE | avgFDE | stopped rollouts | "
          "left out (truncated) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, j in runs:
        h = j["horizons"][-1]
        print(f"| {name} | {h['n']} | {h['ade_mean']:.2f} ± {h['ade_std']:.2f} | "
              f"{h['fde_mean']:.2f} ± {h['fde_std']:.2f} | {h['ade_min_k']:.2f} | "
              f"{h['fde_min_k']:.2f} | {h.get('ade_avg_k', float('nan')):.2f} | "
              f"{h.get('fde_avg_k', float('nan')):.2f} | {j.get('stopped_rollouts', 0)} / {j.get('rollouts', 0)} | "
              f"{h.get('truncated', 0)} |")
    print("\n### ADE / FDE [m] of the most likely rollout per horizon\n")
    print("| run | " + " | ".join(f"{h:g} s" for h in horizons) + " |")
    print("|---|" + "---|" * len(horizons))
    for name, j in runs:
        cells = [f"{h['ade_mean']:.2f} / {h['fde_mean']:.2f}" for h in j["horizons"]]
        print(f"| {name} | " + " | ".join(cells) + " |")
    print("\n| n per horizon | " + " | ".join(str(h["n"]) for h in runs[0][1]["horizons"]) + " |")
    print("|---|" + "---|" * len(horizons))
    for name, j in runs:  # runs that scored other trajectories (stopped_rollouts: truncate)
        ns = [h["n"] for h in j["horizons"]]
        if ns != [h["n"] for h in runs[0][1]["horizons"]]:
            print(f"| n ({name}) | " + " | ".join(str(n) for n in ns) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
