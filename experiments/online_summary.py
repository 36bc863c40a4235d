#!/usr/bin/env python3
"""Summarises experiments/online_atc.py: OUT/summary.json with one row per hour and the issue's goals.

  python3 experiments/online_summary.py OUT [--retrain-20 MODEL] [--markdown FILE] [--splice DOC]

--markdown writes the tables of docs/results/online.md (per hour, the NLL matrix, the goals) to
FILE; --splice replaces the part of DOC between the lines "<!-- online-tables:begin -->" and
"<!-- online-tables:end -->" with them (scripts/reproduce does both). Both written atomically.
Chooses nothing: it summarises one run of the protocol (reported, or a tuning candidate's).
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.common import atomic_write, load_json as load, mean  # noqa: E402

HOURS = list(range(9, 21))
GOAL_HOURS = [h for h in HOURS if h not in (9, 12)]


def nll(out, name, hour):
    j = load(os.path.join(out, "eval", f"{name}_h{hour}.json"))
    return (j["nll_mean"], j["n"]) if j else (None, None)


def markdown(summary):
    rows, matrix, g = summary["hours"], summary["nll_after_update"], summary["goals"]
    f3 = lambda v: "—" if v is None else f"{v:.3f}"
    f1 = lambda v: "—" if v is None else f"{v:.1f}"
    sg = lambda v: "—" if v is None else f"{v:+.3f}"
    out = ["| hour | test samples | online NeMo, current hour | earlier hours (mean) | "
           "Online CLiFF-map | lead | NeMo retrained on 9..h | update wall [s] | update CPU [s] |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lead = (None if r["online_cliff_nll"] is None or r["nll_current"] is None
                else r["online_cliff_nll"] - r["nll_current"])
        name = f"{r['hour']}" + ("" if r["counted_in_goals"] or r["hour"] == 9 else
                                 " (not in the goals)")
        out.append(f"| {name} | {r['n'] or '—'} | {f3(r['nll_current'])} | "
                   f"{f3(r['nll_earlier_mean'])} | {f3(r['online_cliff_nll'])} | {sg(lead)} | "
                   f"{f3(r['retrain_nll'])} | {f1(r['update_s'])} | {f1(r['update_cpu_s'])} |")
    out += ["", "NLL of the model after each update (rows) on each hour's test file (columns):", "",
            "| after \\ test | " + " | ".join(str(h) for h in HOURS) + " |",
            "|---|" + "---|" * len(HOURS)]
    for h in HOURS:
        m = matrix.get(str(h), {})
        out.append(f"| {h} | " + " | ".join(f3(m.get(str(e))) if e <= h else " "
                                             for e in HOURS) + " |")
    fg = g["forgetting"]
    close = [(r["hour"], r["nll_current"] - r["retrain_nll"]) for r in rows
             if r["counted_in_goals"] and r["retrain_nll"] is not None and r["nll_current"] is not None]
    met = lambda b: "met" if b else "**not met**"
    out += ["", "| goal | measured | |", "|---|---|---|",
            f"| lead over Online CLiFF, hours 10–20 without 12: mean ≥ 0.3 and ≥ 0.1 on every hour | "
            f"mean {f3(g['lead_mean'])}, min {f3(g['lead_min'])} | {met(g['lead_met'])} |",
            f"| within 0.03 of retraining from scratch on average | {sg(g['retrain_gap_mean'])} ("
            + ", ".join(f"{h}: {d:+.3f}" for h, d in close) + f") | {met(g['retrain_met'])} |",
            "| no forgetting: after the last update, hours 9 / 10 / 11 each ≤ 0.05 above their score "
            f"right after their update | {' / '.join(sg(fg[k]) for k in ('9', '10', '11'))} | "
            f"{met(g['forgetting_met'])} |",
            f"| each update ≤ 10 s on 2 cores | slowest {f1(g['update_s_max'])} s wall, "
            f"{f1(g['update_cpu_s_max'])} s CPU (load average {g['load_average_at_summary']:.1f} "
            f"when summarised) | {met(g['update_met'])} |"]
    return "\n".join(out) + "\n"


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
    if "--markdown" in sys.argv or "--splice" in sys.argv:
        tables = markdown(summary)
        if "--markdown" in sys.argv:
            atomic_write(sys.argv[sys.argv.index("--markdown") + 1], tables)
        if "--splice" in sys.argv:
            common.splice(sys.argv[sys.argv.index("--splice") + 1], tables)
    fmt = lambda v: "  -   " if v is None else f"{v:6.3f}"
    print("hour  current earlier  cliff  retrain  update_s")
    for r in rows:
        print(f"{r['hour']:4d}  {fmt(r['nll_current'])}  {fmt(r['nll_earlier_mean'])}  "
              f"{fmt(r['online_cliff_nll'])}  {fmt(r['retrain_nll'])}  {fmt(r['update_s'])}")
    print(json.dumps(goals, indent=1))


if __name__ == "__main__":
    main()
