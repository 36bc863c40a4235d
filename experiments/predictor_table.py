#!/usr/bin/env python3
"""Markdown tables from `lhmp predict` JSON files (docs/results/predictor.md).

Usage: experiments/predictor_table.py OUT/*.json
Prints, per file, ADE/FDE at every horizon (most likely rollout, mean ± std over trajectories),
min-over-k and the number of trajectories, then a 60 s summary table. Chooses nothing.
"""
import json
import os
import sys


def markdown(paths):
    """The tables as one text (what main prints)."""
    lines = []
    print_ = lines.append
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
    print_(f"### At {last:g} s (most likely rollout; min over k; mean over k)\n")
    print_("| run | n | ADE [m] | FDE [m] | minADE | minFDE | avgADE | avgFDE | stopped rollouts | "
           "left out (truncated) |")
    print_("|---|---|---|---|---|---|---|---|---|---|")
    for name, j in runs:
        h = j["horizons"][-1]
        print_(f"| {name} | {h['n']} | {h['ade_mean']:.2f} ± {h['ade_std']:.2f} | "
               f"{h['fde_mean']:.2f} ± {h['fde_std']:.2f} | {h['ade_min_k']:.2f} | "
               f"{h['fde_min_k']:.2f} | {h.get('ade_avg_k', float('nan')):.2f} | "
               f"{h.get('fde_avg_k', float('nan')):.2f} | {j.get('stopped_rollouts', 0)} / {j.get('rollouts', 0)} | "
               f"{h.get('truncated', 0)} |")
    print_("\n### ADE / FDE [m] of the most likely rollout per horizon\n")
    print_("| run | " + " | ".join(f"{h:g} s" for h in horizons) + " |")
    print_("|---|" + "---|" * len(horizons))
    for name, j in runs:
        cells = [f"{h['ade_mean']:.2f} / {h['fde_mean']:.2f}" for h in j["horizons"]]
        print_(f"| {name} | " + " | ".join(cells) + " |")
    print_("\n| n per horizon | " + " | ".join(str(h["n"]) for h in runs[0][1]["horizons"]) + " |")
    print_("|---|" + "---|" * len(horizons))
    for name, j in runs:  # runs that scored other trajectories (stopped_rollouts: truncate)
        ns = [h["n"] for h in j["horizons"]]
        if ns != [h["n"] for h in runs[0][1]["horizons"]]:
            print_(f"| n ({name}) | " + " | ".join(str(n) for n in ns) + " |")
    return "\n".join(lines) + "\n"


def main(paths):
    sys.stdout.write(markdown(paths))


if __name__ == "__main__":
    main(sys.argv[1:])
