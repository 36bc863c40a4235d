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

  scripts/planner_sweep.py --lhmp BUILD/apps/lhmp --out DIR [--iterations 2000]
        [--map PATH --map-format F] [--pairs FILE] [--configs NAME ...] [--holdout]
"""
import argparse
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.environ.get("LHMP_DATA_DIR", os.path.join(ROOT, "datasets"))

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


def config_text(base, changes):
    text = base
    for k, v in changes.items():
        pat = re.compile(rf"^{re.escape(k)}:.*$", re.M)
        text = pat.sub(f"{k}: {v}", text) if pat.search(text) else text + f"\n{k}: {v}\n"
    return text


def run(args, name, changes, pairs_file):
    out = os.path.join(args.out, name)
    summary = os.path.join(out, "summary.json")
    if os.path.exists(summary):
        return json.load(open(summary))
    os.makedirs(args.out, exist_ok=True)
    cfg = os.path.join(args.out, f"{name}.yaml")
    with open(os.path.join(ROOT, "configs/atc/plan.yaml")) as f:
        base = f.read()
    # The sweep of issue #15 ran RRT* (issue #36 made astar_refine the shipped planner).
    base = re.sub(r"(?m)^planner: .*$", "planner: rrtstar", base)
    with open(cfg, "w") as f:
        f.write(config_text(base, changes))
    cmd = [args.lhmp, "plan", "--map", args.map, "--occupancy", os.path.join(ROOT, "configs/atc/map.yaml"),
           "--config", cfg, "--pairs", pairs_file, "--out-dir", out, "--iterations", str(args.iterations)]
    if args.map_format:
        cmd[4:4] = ["--map-format", args.map_format]
    print(f"== {name}", file=sys.stderr, flush=True)
    subprocess.run(cmd, check=True)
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
    sx = lambda x: L + (x - x0) / (x1 - x0) * (W - L - R)
    sy = lambda y: H - B - (y - y0) / (y1 - y0) * (H - B - T)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="11">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<line x1="{L}" y1="{H-B}" x2="{W-R}" y2="{H-B}" stroke="black"/>',
           f'<line x1="{L}" y1="{T}" x2="{L}" y2="{H-B}" stroke="black"/>',
           f'<text x="{(L+W-R)/2}" y="{H-12}" text-anchor="middle">mean extra length vs the shortest path [%]</text>',
           f'<text x="14" y="{(T+H-B)/2}" transform="rotate(-90 14 {(T+H-B)/2})" text-anchor="middle">mean against-flow share</text>',
           f'<text x="{L}" y="18">Pareto picture of the sweep (tuning cases); filled = chosen default</text>']
    for i in range(6):
        xv = x0 + (x1 - x0) * i / 5
        yv = y0 + (y1 - y0) * i / 5
        out.append(f'<text x="{sx(xv)}" y="{H-B+14}" text-anchor="middle">{xv:.1f}</text>')
        out.append(f'<text x="{L-6}" y="{sy(yv)+4}" text-anchor="end">{yv:.3f}</text>')
    colors = {"upstream": "#1f77b4", "dtc_pq": "#9467bd", "dtc_intensity": "#8c564b", "dtc": "#d62728",
              "intensity": "#2ca02c", "shortest": "black"}
    for label, x, y, chosen in points:
        fam = next(k for k in colors if label.startswith(k))
        c = colors[fam]
        fill = c if chosen or fam == "shortest" else "white"
        out.append(f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="5" stroke="{c}" stroke-width="2" fill="{fill}"/>')
        out.append(f'<text x="{sx(x)+7:.1f}" y="{sy(y)-5:.1f}" fill="{c}">{label}</text>')
    out.append("</svg>")
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(path + ".tmp", path)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lhmp", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--iterations", type=int, default=2000)
    ap.add_argument("--map", default=os.path.join(DATA, "atc/mods/cliff_map_20121024_full_day.csv"))
    ap.add_argument("--map-format", default="cliff-matlab-csv")
    ap.add_argument("--pairs", default=None, help="cases (default: plan_pairs.yaml + the demo pair)")
    ap.add_argument("--configs", nargs="*", default=None, help="names (default: all)")
    ap.add_argument("--choose-max-length", type=float, default=1.03,
                    help="the default is the best config whose mean length ratio is at most this")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    pairs_file = args.pairs
    if pairs_file is None:
        pairs_file = os.path.join(args.out, "tuning_pairs.yaml")
        with open(os.path.join(ROOT, "configs/atc/plan_pairs.yaml")) as f:
            text = f.read()
        with open(pairs_file, "w") as f:
            f.write(text.rstrip("\n") + "\n" + DEMO)
    names = args.configs or list(CONFIGS)
    if "shortest" not in names:
        names = ["shortest"] + names
    results = {}
    for name in names:
        try:
            results[name] = run(args, name, CONFIGS[name], pairs_file)
        except subprocess.CalledProcessError as e:
            print(f"{name}: failed ({e})", file=sys.stderr)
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
