#!/usr/bin/env python3
"""Summarises scripts/online_atc.sh: OUT/summary.json with one row per hour and the issue's goals.

  python3 scripts/online_summary.py OUT [--retrain-20 MODEL]
"""
import json
import math
import os
import sys

HOURS = list(range(9, 21))
GOAL_HOURS = [h for h in HOURS if h not in (9, 12)]


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        return None


def nll(out, name, hour):
    j = load(os.path.join(out, "eval", f"{name}_h{hour}.json"))
    return (j["nll_mean"], j["n"]) if j else (None, None)


def mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None


def main():
    out = sys.argv[1]
    retrain_20 = sys.argv[sys.argv.index("--retrain-20") + 1] if "--retrain-20" in sys.argv else None
    rows, matrix = [], {}
    for h in HOURS:
        cur, n = nll(out, f"after{h}", h)
        earlier = {e: nll(out, f"after{h}", e)[0] for e in HOURS if e < h and e != 12}
        matrix[str(h)] = {str(e): nll(out, f"after{h}", e)[0] for e in HOURS if e <= h}
        oc, n_oc = nll(out, "online_cliff", h)
        rt, _ = nll(out, "retrain", h)
        wall, log = None, load(os.path.join(out, f"nemo_{h}.nemo.log.json"))
        p = os.path.join(out, f"nemo_{h}.wall_s")
        if os.path.exists(p):
            with open(p) as f:
                wall = float(f.read())
        cpu, rss, p = None, None, os.path.join(out, f"nemo_{h}.time")
        if os.path.exists(p):
            with open(p) as f:
                parts = f.read().split()
            if len(parts) >= 3:
                cpu = float(parts[1]) + float(parts[2])
            if len(parts) >= 4:
                rss = float(parts[3]) / 1024.0
        rows.append({
            "hour": h,
            "nll_current": cur,
            "nll_earlier_mean": mean(earlier.values()) if earlier else None,
            "update_s": wall,
            "update_s_in_process": log.get("seconds_total") if log else None,
            "update_cpu_s": cpu,
            "update_peak_mib": rss,
            "online_cliff_nll": oc,
            "retrain_nll": rt,
            "n": n,
            "n_online_cliff": n_oc,
            "counted_in_goals": h in GOAL_HOURS,
            "note": "no train file: scored with the model after hour 11" if h == 12 else None,
        })
    by = {r["hour"]: r for r in rows}
    lead = [by[h]["online_cliff_nll"] - by[h]["nll_current"] for h in GOAL_HOURS
            if by[h]["online_cliff_nll"] is not None and by[h]["nll_current"] is not None]
    close = [by[h]["nll_current"] - by[h]["retrain_nll"] for h in GOAL_HOURS
             if by[h]["retrain_nll"] is not None and by[h]["nll_current"] is not None]
    forget = {}
    for e in (9, 10, 11):
        a, b = matrix.get("20", {}).get(str(e)), by[e]["nll_current"]
        forget[str(e)] = None if a is None or b is None else a - b
    upd = [by[h]["update_s"] for h in GOAL_HOURS if by[h]["update_s"] is not None]
    goals = {
        "lead_mean": mean(lead), "lead_min": min(lead) if lead else None,
        "lead_met": bool(lead) and len(lead) == len(GOAL_HOURS) and mean(lead) >= 0.3 and min(lead) >= 0.1,
        "retrain_hours": [h for h in GOAL_HOURS if by[h]["retrain_nll"] is not None],
        "retrain_gap_mean": mean(close),
        "retrain_met": bool(close) and mean(close) <= 0.03,
        "forgetting": forget,
        "forgetting_met": all(v is not None and v <= 0.05 for v in forget.values()),
        "update_s_max": max(upd) if upd else None,
        "update_met": bool(upd) and max(upd) <= 10.0,
        "update_cpu_s_max": max([by[h]["update_cpu_s"] for h in GOAL_HOURS
                                 if by[h]["update_cpu_s"] is not None], default=None),
        "load_average_at_summary": os.getloadavg()[0],
        "same_samples": all(r["n"] == r["n_online_cliff"] for r in rows if r["n"] is not None),
    }
    summary = {"hours": rows, "nll_after_update": matrix, "goals": goals,
               "retrain_20_model": retrain_20}
    tmp = os.path.join(out, ".summary.json.tmp")
    with open(tmp, "w") as f:
        json.dump(summary, f, indent=2)
    os.replace(tmp, os.path.join(out, "summary.json"))
    fmt = lambda v: "  -   " if v is None else f"{v:6.3f}"
    print("hour  current earlier  cliff  retrain  update_s")
    for r in rows:
        print(f"{r['hour']:4d}  {fmt(r['nll_current'])}  {fmt(r['nll_earlier_mean'])}  "
              f"{fmt(r['online_cliff_nll'])}  {fmt(r['retrain_nll'])}  {fmt(r['update_s'])}")
    print(json.dumps(goals, indent=1))


if __name__ == "__main__":
    main()
