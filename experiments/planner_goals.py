#!/usr/bin/env python3
"""The goal measures of issue #15 from `lhmp plan --pairs ... --baseline-w-c 0` summaries
(docs/results/planner.md): per case the against_flow_fraction of the flow-aware and the shortest
path, the relative reduction (shortest - aware) / shortest and the length ratio aware / shortest;
then the means. With --convergence DIR (a --pairs run at 20000 iterations, aware only): the
planner's best cost at 5000 iterations (the last improvement at or before it) against the cost at
the end, per pair and on average.
Chooses nothing (experiments/planner_atc15.py runs it).
Usage: planner_goals.py [--title T] OUT_DIR ... [--convergence DIR [--at 5000] [--curve-svg SVG]]"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402


def goals(d, title):
    s = json.load(open(os.path.join(d, "summary.json")))
    print(f"\n#### {title or os.path.basename(d)}\n")
    print("| case | against-flow aware / shortest | reduction | length aware / shortest [m] | ratio "
          "| MoD cost aware / shortest | MoD cost timed (aware) | against, intensity-weighted aware / shortest |")
    print("|---|---|---|---|---|---|---|---|")
    red, ratio, better, n = 0.0, 0.0, 0, 0
    for p in s["pairs"]:
        a, b = p["aware"], p["baseline"]
        sa, sb = a["against_flow_fraction"], b["against_flow_fraction"]
        r = (sb - sa) / sb if sb > 0 else 0.0
        q = a["length_m"] / b["length_m"]
        red += r; ratio += q; n += 1; better += sa < sb
        ok = "" if a["solved"] and b["solved"] and a["all_states_free"] and b["all_states_free"] else " (!)"
        print(f"| {p['name']}{ok} | {sa:.3f} / {sb:.3f} | {r:.3f} | {a['length_m']:.1f} / {b['length_m']:.1f} | "
              f"{q:.3f} | {a['mod_cost']:.1f} / {b['mod_cost']:.1f} | {a['mod_cost_timed']:.1f} | "
              f"{a['against_flow_fraction_weighted']:.3f} / {b['against_flow_fraction_weighted']:.3f} |")
    print(f"| **mean of {n}** ({better} of {n} lower) | | **{red / n:.3f}** | | **{ratio / n:.3f}** | | | |")


def convergence(d, at):
    s = json.load(open(os.path.join(d, "summary.json")))
    print(f"\n| pair | cost at {at} | cost at the end | iterations | ratio |\n|---|---|---|---|---|")
    ratios = []
    for p in s["pairs"]:
        curve = p["aware"]["cost_curve"]
        before = [c for it, c in curve if it <= at]
        if not before:
            print(f"| {p['name']} | none | | | |")
            continue
        c_at, c_end = before[-1], curve[-1][1]
        ratios.append(c_at / c_end)
        print(f"| {p['name']} | {c_at:.2f} | {c_end:.2f} | {p['aware']['iterations']} | {c_at / c_end:.4f} |")
    if ratios:
        print(f"| **mean** | | | | **{sum(ratios) / len(ratios):.4f}** |")


def curve_svg(d, path, at):
    """Cost (relative to each pair's final cost) against iterations, one line per pair."""
    s = json.load(open(os.path.join(d, "summary.json")))
    W, H, L, B, T, R = 640, 400, 70, 50, 30, 150
    curves = [(p["name"], p["aware"]["cost_curve"], p["aware"]["iterations"]) for p in s["pairs"]
              if p["aware"]["cost_curve"]]
    xmax = max(it for _, _, it in curves)
    colors = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"]
    out, sx, sy = common.svg_plot(
        (W, H), (L, B, T, R), (0, xmax), (1.0, 1.3),
        ("RRT* iterations", "best cost / final cost (clipped at 1.3)",
         f"Cost against iterations (shipped config, seed 42); dashed: {at}"))
    out.append(f'<line x1="{sx(at)}" y1="{T}" x2="{sx(at)}" y2="{H-B}" stroke="grey" stroke-dasharray="4"/>')
    for k, (name, curve, it_end) in enumerate(curves):
        c_end = curve[-1][1]
        pts, last = [], None
        for it, c in curve:
            if last is not None:
                pts.append((it, last))
            pts.append((it, c / c_end))
            last = c / c_end
        pts.append((it_end, last))
        col = colors[k % len(colors)]
        out.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>' %
                   (col, " ".join(f"{sx(x):.1f},{sy(y):.1f}" for x, y in pts)))
        out.append(f'<text x="{W-R+8}" y="{T+14*k+10}" fill="{col}">{name}</text>')
    common.write_svg(path, out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dirs", nargs="*")
    ap.add_argument("--title", action="append", default=[])
    ap.add_argument("--convergence")
    ap.add_argument("--at", type=int, default=5000)
    ap.add_argument("--curve-svg", help="with --convergence: write the cost-vs-iterations picture")
    a = ap.parse_args()
    for i, d in enumerate(a.dirs):
        goals(d, a.title[i] if i < len(a.title) else None)
    if a.convergence:
        convergence(a.convergence, a.at)
        if a.curve_svg:
            curve_svg(a.convergence, a.curve_svg, a.at)


if __name__ == "__main__":
    main()
