#!/usr/bin/env python3
"""Markdown tables of `planner_bench --compare` JSON files (docs/benchmarks/planner.md): per map
and planner the median / p90 query time, the speed-up against rrtstar_5000 of the same run, the
mean and largest cost relative to RRT* at 20 000 iterations (pairs with a cached reference) and to
rrtstar_5000 of the same run (every pair; exact FlowObjective total_cost of the final paths), and
on the holdout pairs the against-flow checks against the same planner's shortest path.
Usage: planner_bench_table.py BENCH.json ..."""
import json
import sys


def main():
    for path in sys.argv[1:]:
        b = json.load(open(path))
        m = b["machine"]
        print(f"\n`{path}`: {m['cpu']}, {m['hardware_threads']} hardware threads, load average "
              f"{m['loadavg_start'].split()[0]} at the start, {m['loadavg_end'].split()[0]} at the end.\n")
        for mj in b["maps"]:
            rrt = {p["planner"]: p for p in mj["planners"]}.get("rrtstar_5000")
            base = {e["name"]: e["total_cost"] for e in rrt["per_pair"]} if rrt else {}
            print(f"Map `{mj['map']}` ({mj.get('reference_pairs', 0)} of {len(mj['reference_total_cost'])} "
                  f"pairs with an RRT* 20 000 reference):\n")
            print("| planner | median query [s] | p90 query [s] | speed-up vs rrtstar_5000 | cost table [s] "
                  "| cost / RRT* 20 000 (mean, max) | cost / rrtstar_5000 (mean, max) | solved "
                  "| holdout: lower than shortest, mean reduction, mean length ratio |")
            print("|---|---|---|---|---|---|---|---|---|")
            for p in mj["planners"]:
                r5 = [e["total_cost"] / base[e["name"]] for e in p["per_pair"]
                      if e["solved"] and base.get(e["name"], -1) > 0]
                ref = (f"{p['mean_cost_vs_rrtstar20000']:.4f}, {p['max_cost_vs_rrtstar20000']:.4f}"
                       if p.get("pairs_with_reference", 0) else "n/a")
                five = f"{sum(r5) / len(r5):.4f}, {max(r5):.4f}" if r5 else "n/a"
                ho = (f"{p['holdout_against_flow_lower']}, {p['holdout_mean_reduction']:.3f}, "
                      f"{p['holdout_mean_length_ratio']:.3f}" if "holdout_against_flow_lower" in p else "")
                sp = p.get("speedup_vs_rrtstar_5000")
                print(f"| {p['planner']} | {p['median_query_s']:.4f} | {p['p90_query_s']:.4f} | "
                      f"{'' if sp is None else f'{sp:.1f}x'} | {p['cost_table_s']:.3f} | {ref} | {five} | "
                      f"{p['solved']}/{len(p['per_pair'])} | {ho} |")
            print()


if __name__ == "__main__":
    main()
