#!/usr/bin/env python3
"""Why prediction-aware paths meet the people they saw (issue #36, docs/results/planner.md
"Diagnosis"): reads a replay of experiments/planner_replay.py run with --people-risk and, for every
close encounter (< 1.0 m) of a flow-only or prediction-aware path with a person present at T, says
when it happens (the first step within 1 m, seconds after T), where (metres along the path), how
much the people field put on the robot there and then (P at the robot's position at that time,
the largest P within +-2 s), and how many of that person's rollouts the prediction had within
1 m of the robot at any time along the path (max_share_1m, and when).

    experiments/planner_people_diagnose.py --replay out/p36/tune/w2_r1/r0 [...] [--people FILE ...]
        [--horizon-s 30] [--json OUT.json]

Several --replay folders are pooled. The people files default to those each replay.json names.
Chooses nothing.
"""
import argparse
import json
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments import planner_replay as rp  # noqa: E402

BINS = [(0, 5), (5, 10), (10, 20), (20, 30), (30, 60), (60, math.inf)]


def first_within(path, t0, v, track, close):
    """Seconds after t0 of the first step (rp.STEP_S) the robot is within `close` of the person,
    the arc length there and the minimum distance; None if never."""
    cum = [0.0]
    for i in range(1, len(path)):
        cum.append(cum[-1] + math.dist(path[i - 1], path[i]))
    duration = cum[-1] / v
    k, j = 0, 0
    while True:
        dt = min(duration, k * rp.STEP_S)
        s = dt * v
        while j + 2 < len(cum) and cum[j + 1] < s:
            j += 1
        j1 = min(j + 1, len(path) - 1)
        seg = cum[j1] - cum[j]
        f = (s - cum[j]) / seg if seg > 0 else 0.0
        x = path[j][0] + f * (path[j1][0] - path[j][0])
        y = path[j][1] + f * (path[j1][1] - path[j][1])
        p = rp.position(track, t0 + dt)
        if p is not None and math.hypot(p[0] - x, p[1] - y) < close:
            return dt, s
        if dt >= duration:
            return None
        k += 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--replay", required=True, nargs="+",
                    help="planner_replay.py --out folders (run with --people-risk); pooled")
    ap.add_argument("--people", nargs="*")
    ap.add_argument("--horizon-s", type=float, default=30.0)
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    rows = []
    for folder in a.replay:
        rows += diagnose(folder, a.people)
    report(rows, a)


def diagnose(folder, people):
    rep = json.load(open(os.path.join(folder, "replay.json")))
    files = people or rep["summary"]["people_files"]
    v = rep["summary"]["v_max_mps"]
    tracks = rp.load_tracks(files)
    rows = []
    for case in rep["cases"]:
        d = os.path.join(folder, "runs", str(case["time"]))
        s = json.load(open(os.path.join(d, "summary.json")))
        pair = next(p for p in s["pairs"] if p["name"] == case["pair"])
        ids = pair.get("people", {}).get("person_ids", [])
        for key, suffix in (("flow_only", "_flow_only.csv"), ("aware", "_aware.csv")):
            risk = pair[key].get("people_risk")
            if risk is None:
                sys.exit(f"{d}/summary.json: no people_risk (run the replay with --people-risk)")
            path = rp.read_path(os.path.join(d, case["pair"] + suffix))
            prof = risk["profile"]
            for i, pid in enumerate(ids):
                hit = first_within(path, case["time"], v, tracks[pid], rp.CLOSE_M)
                if hit is None:
                    continue
                dt, s_m = hit
                near = [pv for (pt, pv) in prof if abs(pt - dt) <= 2.0 + 1e-9]
                at = min(prof, key=lambda q: abs(q[0] - dt))[1] if prof else 0.0
                rows.append({"time": case["time"], "pair": case["pair"], "path": key, "person": pid,
                             "people_present": len(ids), "t_after_T_s": dt, "arc_m": s_m,
                             "P_at_robot": at, "P_max_pm2s": max(near) if near else 0.0,
                             "max_share_1m": risk["persons"][i]["max_share_1m"],
                             "max_share_at_s": risk["persons"][i]["at_s"],
                             "aware_changed": abs(case["aware"]["length_m"] - case["flow_only"]["length_m"]) > 1e-6})
    return rows


def report(rows, a):
    out = {"replay": a.replay, "encounters": rows}
    for key in ("flow_only", "aware"):
        r = [x for x in rows if x["path"] == key]
        hist = {f"{lo}-{hi}": sum(1 for x in r if lo <= x["t_after_T_s"] < hi) for lo, hi in BINS}
        out[key] = {
            "encounters": len(r), "by_time_after_T_s": hist,
            "after_horizon": sum(1 for x in r if x["t_after_T_s"] > a.horizon_s),
            "median_P_at_robot": statistics.median([x["P_at_robot"] for x in r]) if r else None,
            "median_P_max_pm2s": statistics.median([x["P_max_pm2s"] for x in r]) if r else None,
            "foreseen_share_ge_0.25": sum(1 for x in r if x["max_share_1m"] >= 0.25),
            "foreseen_share_gt_0": sum(1 for x in r if x["max_share_1m"] > 0),
            "median_max_share_1m": statistics.median([x["max_share_1m"] for x in r]) if r else None,
            "aware_path_changed": sum(1 for x in r if x["aware_changed"])}
        print(f"{key}: {len(r)} encounters; first within 1 m at t - T [s]: {hist}; after the horizon "
              f"({a.horizon_s:g} s): {out[key]['after_horizon']}; median P at the robot then "
              f"{out[key]['median_P_at_robot']}, max within +-2 s {out[key]['median_P_max_pm2s']}; "
              f"the person's rollouts within 1 m at some time: share > 0 for "
              f"{out[key]['foreseen_share_gt_0']}, >= 0.25 for {out[key]['foreseen_share_ge_0.25']}, "
              f"median {out[key]['median_max_share_1m']}; in cases where the aware path differs: "
              f"{out[key]['aware_path_changed']}")
    if a.json:
        common.write_json(a.json, out)


if __name__ == "__main__":
    main()
