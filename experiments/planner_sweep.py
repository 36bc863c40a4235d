#!/usr/bin/env python3
"""Cost-type and weight sweep of flow-aware planning on the ATC tuning cases (issue #15;
docs/results/planner.md, "How the defaults were chosen").

Runs `lhmp plan --pairs` once per configuration (the shipped configs/atc/plan.yaml with a few keys
changed) on the tuning cases (configs/atc/plan_pairs.yaml plus the demo pair), and once with w_c = 0
(the shortest path, same sampler and seed). Then, per configuration, over the cases:
  - against: mean of (shortest - aware) / shortest of against_flow_fraction (the issue's measure),
  - better: cases where the aware share is below the shortest path's,
  - length: mean of aware / shortest length.
Writes DIR/sweep.md (table), DIR/sweep.json and DIR/pareto.svg (extra length vs mean against-flow
share). Runs already in DIR are reused (delete DIR/<name> to rerun one).

Chose the shipped `cost: upstream` and `w_c: 0.5` of configs/atc/plan.yaml by the rule (in the code,
--choose-max-length): among the configurations that lower the against-flow share on every tuning
case with a mean length ratio aware / shortest of at most 1.03, the largest mean relative
reduction. A tuning entry (common.tuning()): the held-out cases (plan_pairs_holdout.yaml) are
refused; experiments/planner_atc15.py scores them once.

  experiments/planner_sweep.py --lhmp BUILD/apps/lhmp --out DIR [--iterations 2000]
        [--map PATH --map-format F] [--pairs FILE] [--configs NAME ...]
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

ROOT = common.ROOT

# The demo pair (scripts/demo): west to east at 2012-10-24 20:15 JST.
DEMO = "  - {name: demo_west_to_east, start: [-23.0, 1.0, 0.0], goal: [41.0, -17.0, 0.0], time: 1351077300}\n"

# name -> keys changed in configs/atc/plan.yaml
CONFIGS = {"shortest": {"w_c": "0.0"}}
for w in ("0.5", "1.0", "2.0", "4.0"):
    CONFIGS[f"upstream_{w}"] = {"cost": "upstream", "w_c": w}
for w in ("0.1", "0.2", "0.4", "0.8"):
    CONFIGS[f"dtc_{w}"] = {"cost": "dtc", "dtc_trust": "none", "w_c": w}
for w in ("1.0", "3.0", "10.0"):
    CONFIGS[f"dtc_pq_{w}"] = {"cost": "dtc", "dtc_trust": "pq", "w_c": w}
    CONFIGS[f"dtc_intensity_{w}"] = {"cost": "dtc", "dtc_trust": "intensity", "w_c": w}
for w in ("1.0", "4.0"):
    CONFIGS[f"intensity_{w}"] = {"cost": "intensity", "w_c": w}


def tuning_pairs(path):
    """PATH: the tuning cases, configs/atc/plan_pairs.yaml and the demo pair."""
    with open(os.path.join(ROOT, "configs/atc/plan_pairs.yaml")) as f:
        text = f.read()
    common.atomic_write(path, text.rstrip("\n") + "\n" + DEMO)
    return path


def run(args, name, changes, pairs_file):
    out = os.path.join(args.out, name)
    summary = os.path.join(out, "summary.json")
    if os.path.exists(summary):
        return json.load(open(summary))
    os.makedirs(args.out, exist_ok=True)
    cfg = os.path.join(args.out, f"{name}.yaml")
    with open(os.path.join(ROOT, "configs/atc/plan.yaml")) as f:
        text = f.read()
    # The sweep of issue #15 ran RRT* (issue #36 made astar_refine the shipped planner).
    for k, v in {"planner": "rrtstar", **changes}.items():
        text = common.set_key(text, k, v)
    common.atomic_write(cfg, text)
    cmd = [args.lhmp, "plan", "--map", args.map, "--occupancy", os.path.join(ROOT, "configs/atc/map.yaml"),
           "--config", cfg, "--pairs", pairs_file, "--out-dir", out, "--iterations", str(args.iterations)]
    if args.map_format:
        cmd[4:4] = ["--map-format", args.map_format]
    print(f"== {name}", file=sys.stderr, flush=True)
    if common.run(cmd, check=False) != 0:
        return None
    return json.load(open(summary))


def compare(aware, shortest):
    rows = []
    for a, b in zip(aware["pairs"], shortest["pairs"]):
        ra, rb = a["aware"], b["aware"]
        sa, sb = ra["against_flow_fraction"], rb["against_flow_fraction"]
        rows.append({"name": a["name"], "solved": ra["solved"] and rb["solved"],
                     "against_aware": sa, "against_shortest": sb,
                     "reduction": (sb - sa) / sb if sb > 0 else 0.0,
                     "length_ratio": ra["length_m"] / rb["length_m"],
                     "mod_ratio": ra["mod_cost"] / rb["mod_cost"] if rb["mod_cost"] > 0 else 1.0})
    n = len(rows)
    return {"cases": rows,
            "mean_reduction": sum(r["reduction"] for r in rows) / n,
            "better": sum(1 for r in rows if r["against_aware"] < r["against_shortest"]),
            "n": n,
            "mean_length_ratio": sum(r["length_ratio"] for r in rows) / n,
            "mean_against": sum(r["against_aware"] for r in rows) / n,
            "mean_against_shortest": sum(r["against_shortest"] for r in rows) / n,
            "all_solved": all(r["solved"] for r in rows)}


def pareto_svg(points, path):
    """points: (label, extra length %, mean against share, chosen)."""
    W, H, L, B, T, R = 640, 420, 70, 50, 30, 20
    xs = [p[1] for p in points] + [0.0]
    ys = [p[2] for p in points]
    x0, x1 = min(xs) - 0.5, max(xs) + 0.5
    y0, y1 = min(ys) - 0.02, max(ys) + 0.02
    out, sx, sy = common.svg_plot(
        (W, H), (L, B, T, R), (x0, x1), (y0, y1),
        ("mean extra length vs the shortest path [%]", "mean against-flow share",
         "Pareto picture of the sweep (tuning cases); filled = chosen default"), 5, (".1f", ".3f"))
    colors = {"upstream": "#1f77b4", "dtc_pq": "#9467bd", "dtc_intensity": "#8c564b", "dtc": "#d62728",
              "intensity": "#2ca02c", "shortest": "black"}
    for label, x, y, chosen in points:
        fam = next(k for k in colors if label.startswith(k))
        c = colors[fam]
        fill = c if chosen or fam == "shortest" else "white"
        out.append(f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="5" stroke="{c}" stroke-width="2" fill="{fill}"/>')
        out.append(f'<text x="{sx(x)+7:.1f}" y="{sy(y)-5:.1f}" fill="{c}">{label}</text>')
    common.write_svg(path, out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lhmp", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--iterations", type=int, default=2000)
    ap.add_argument("--map", default=common.authors_full_day_map())
    ap.add_argument("--map-format", default="cliff-matlab-csv")
    ap.add_argument("--pairs", default=None, help="cases (default: plan_pairs.yaml + the demo pair)")
    ap.add_argument("--configs", nargs="*", default=None, help="names (default: all)")
    ap.add_argument("--choose-max-length", type=float, default=1.03,
                    help="the default is the best config whose mean length ratio is at most this")
    args = ap.parse_args()
    common.tuning()
    os.makedirs(args.out, exist_ok=True)
    pairs_file = args.pairs or tuning_pairs(os.path.join(args.out, "tuning_pairs.yaml"))
    names = args.configs or list(CONFIGS)
    if "shortest" not in names:
        names = ["shortest"] + names
    results = {}
    for name in names:
        r = run(args, name, CONFIGS[name], pairs_file)
        if r is None:
            print(f"{name}: failed", file=sys.stderr)
        else:
            results[name] = r
    shortest = results["shortest"]
    table = {n: compare(r, shortest) for n, r in results.items() if n != "shortest"}
    # The rule: every case reduced, mean length ratio <= the bound; then the largest mean reduction.
    ok = [n for n, t in table.items()
          if t["all_solved"] and t["better"] == t["n"] and t["mean_length_ratio"] <= args.choose_max_length]
    chosen = max(ok, key=lambda n: table[n]["mean_reduction"]) if ok else None
    lines = [f"| config | cases with less against-flow | mean reduction | mean length ratio | "
             f"mean against-flow share (aware / shortest) |", "|---|---|---|---|---|"]
    for n, t in table.items():
        mark = " **(chosen)**" if n == chosen else ""
        lines.append(f"| {n}{mark} | {t['better']} / {t['n']} | {t['mean_reduction']:.3f} | "
                     f"{t['mean_length_ratio']:.3f} | {t['mean_against']:.3f} / {t['mean_against_shortest']:.3f} |")
    md = "\n".join(lines) + "\n"
    print(md)
    print(f"chosen: {chosen}")
    with open(os.path.join(args.out, "sweep.md"), "w") as f:
        f.write(md + f"\nchosen: {chosen}\n")
    with open(os.path.join(args.out, "sweep.json"), "w") as f:
        json.dump({"chosen": chosen, "configs": {n: CONFIGS[n] for n in table}, "table": table}, f, indent=2)
    pts = [(n, 100 * (t["mean_length_ratio"] - 1), t["mean_against"], n == chosen) for n, t in table.items()]
    pts.append(("shortest", 0.0, table[next(iter(table))]["mean_against_shortest"], False))
    pareto_svg(pts, os.path.join(args.out, "pareto.svg"))


if __name__ == "__main__":
    main()
