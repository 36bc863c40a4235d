#!/usr/bin/env python3
"""Replay evaluation of prediction-aware planning (issue #36, docs/results/planner.md).

For every pair of configs/atc/plan_pairs.yaml and plan_pairs_holdout.yaml and every planning time
T (default every 10 minutes from 10:00 to 20:00 JST on 2012-10-24), `lhmp plan --pairs` plans
three paths with the configured planner: the shortest path (w_c = 0, --baseline-w-c 0), the
flow-only path (today's objective) and the prediction-aware path (--people: the people present at
T in the people files, predicted by the MoD predictor). Each path is then traversed at v_max from
T against the people's *recorded* futures (which the planner never saw): every 0.5 s the robot's
position by arc length, each person's position linearly interpolated in their track (absent
outside it). Per case and path: close_encounters (people the robot comes within 1.0 m of, each
once), min_person_distance_m, traversal_s, length_m, against_flow_fraction; "people" are those
present at T (the predicted ones); close_encounters_all also counts persons who appear after T.
The prediction-aware and flow-only paths are compared by a one-sided Wilcoxon signed-rank test
over cases (zeros dropped, normal approximation with tie correction, continuity-corrected).

Usage:
  planner_replay.py --lhmp build/apps/lhmp --map MAP [--map-format F] --out DIR
      [--people FILE ...] [--config configs/atc/plan.yaml] [--set people.weight=2 ...]
      [--from 10:00] [--to 20:00] [--every-min 10] [--offset-min 0] [--report-only]
The people files default to the ATC test split ($LHMP_DATA_DIR/atc/trajectories_20121024_1hz/
*_test.csv.gz). Chooses nothing: the people.* defaults of configs/atc/plan.yaml were chosen by
experiments/planner_people_tune.py (this replay on the train-side persons at other times); --set
runs variants for the record, each into its own --out.
"""
import argparse
import csv
import gzip
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

ROOT = common.ROOT
JST_10H = 1351040400  # 2012-10-24 10:00 JST in epoch seconds
STEP_S = 0.5
CLOSE_M = 1.0


def hhmm_to_epoch(s):
    h, m = s.split(":")
    return JST_10H + (int(h) - 10) * 3600 + int(m) * 60


def load_tracks(files):
    tracks = {}
    for f in files:
        op = gzip.open if f.endswith(".gz") else open
        with op(f, "rt") as fh:
            for line_no, row in enumerate(csv.reader(fh), 1):
                if not row:
                    continue
                try:
                    t, pid, x, y = float(row[0]), int(row[1]), float(row[2]), float(row[3])
                except (ValueError, IndexError):
                    sys.exit(f"{f}:{line_no}: not an atc row (t, person_id, x, y, speed, heading)")
                tracks.setdefault(pid, []).append((t, x, y))
    for v in tracks.values():
        v.sort()
    return tracks


def position(track, t):
    if t < track[0][0] or t > track[-1][0]:
        return None
    lo, hi = 0, len(track) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if track[mid][0] <= t:
            lo = mid
        else:
            hi = mid
    a, b = track[lo], track[hi]
    if b[0] <= a[0]:
        return a[1], a[2]
    f = (t - a[0]) / (b[0] - a[0])
    return a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])


def read_path(csv_path):
    with open(csv_path) as fh:
        rows = list(csv.DictReader(fh))
    return [(float(r["x_m"]), float(r["y_m"])) for r in rows]


def traverse(path, t0, v, tracks, ids):
    """Robot positions every STEP_S from t0 at speed v; per person the minimum distance."""
    cum = [0.0]
    for i in range(1, len(path)):
        cum.append(cum[-1] + math.dist(path[i - 1], path[i]))
    length = cum[-1]
    duration = length / v
    n = int(math.floor(duration / STEP_S))
    times = [k * STEP_S for k in range(n + 1)]
    if not times or times[-1] < duration:
        times.append(duration)
    robot = []
    j = 0
    for dt in times:
        s = min(length, dt * v)
        while j + 1 < len(cum) - 1 and cum[j + 1] < s:
            j += 1
        seg = cum[j + 1] - cum[j] if j + 1 < len(cum) else 0.0
        f = (s - cum[j]) / seg if seg > 0 else 0.0
        a, b = path[j], path[min(j + 1, len(path) - 1)]
        robot.append((t0 + dt, a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])))
    mins = {}
    for pid in ids:
        tr = tracks.get(pid)
        if not tr or tr[-1][0] < t0 or tr[0][0] > t0 + duration:
            continue
        best = math.inf
        for t, x, y in robot:
            p = position(tr, t)
            if p is not None:
                best = min(best, math.hypot(p[0] - x, p[1] - y))
        if best < math.inf:
            mins[pid] = best
    return length, duration, mins


def plan_all(a, times, pairs_file, people_files, cfg):
    for t in times:
        out = os.path.join(a.out, "runs", str(t))
        if os.path.exists(os.path.join(out, "summary.json")):
            continue
        cmd = [a.lhmp, "plan", "--map", a.map, "--occupancy", os.path.join(ROOT, "configs/atc/map.yaml"),
               "--config", cfg, "--pairs", pairs_file, "--out-dir", out, "--baseline-w-c", "0",
               "--time", str(t), "--people", *people_files, "--predictor-config", a.predictor_config,
               "--threads", str(a.threads), "--no-png", *(["--people-risk"] if a.people_risk else [])]
        if a.map_format:
            cmd[4:4] = ["--map-format", a.map_format]
        print(f"T = {t} ...", file=sys.stderr, flush=True)
        common.run(cmd, quiet=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lhmp", default=os.path.join(ROOT, "build/apps/lhmp"))
    ap.add_argument("--map", required=True)
    ap.add_argument("--map-format", default="")
    ap.add_argument("--out", required=True)
    ap.add_argument("--people", nargs="*")
    ap.add_argument("--config", default=os.path.join(ROOT, "configs/atc/plan.yaml"))
    ap.add_argument("--predictor-config", default=os.path.join(ROOT, "configs/atc/lhmp.yaml"))
    ap.add_argument("--set", nargs="*", default=[], help="people.KEY=VALUE overrides of the config")
    ap.add_argument("--from", dest="t_from", default="10:00")
    ap.add_argument("--to", dest="t_to", default="20:00")
    ap.add_argument("--every-min", type=int, default=10)
    ap.add_argument("--offset-min", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--report-only", action="store_true")
    ap.add_argument("--pair-sets", nargs="+", default=["plan_pairs.yaml", "plan_pairs_holdout.yaml"],
                    help="pairs files of configs/atc/ to plan (tuning: plan_pairs.yaml only)")
    ap.add_argument("--people-risk", action="store_true",
                    help="lhmp plan --people-risk: what the prediction said along each path (diagnosis)")
    a = ap.parse_args(argv)
    people_files = a.people or common.atc_files("test")
    if not people_files:
        sys.exit("no people files (set LHMP_DATA_DIR or pass --people)")
    os.makedirs(a.out, exist_ok=True)
    # One pairs file with both sets.
    if getattr(common, "_tuning", False):  # a tuning entry plans no held-out case either
        why = common.test_split_use([os.path.join(ROOT, "configs/atc", f) for f in a.pair_sets])
        if why:
            sys.exit(f"planner_replay: a tuning entry may not read a test split, and {why}")
    pairs_file = os.path.join(a.out, "pairs.yaml")
    with open(pairs_file, "w") as out:
        out.write("pairs:\n")
        for f in a.pair_sets:
            for line in open(os.path.join(ROOT, "configs/atc", f)):
                if line.strip().startswith("- {"):
                    out.write(line)
    cfg = a.config
    if a.set:
        with open(a.config) as f:
            text = f.read()
        for kv in a.set:
            k, v = kv.split("=", 1)
            if not k.startswith("people."):
                sys.exit(f"--set {kv}: only people.* keys")
            text = common.set_key(text, k, v)
        cfg = os.path.join(a.out, "plan.yaml")
        common.atomic_write(cfg, text)
    t0, t1 = hhmm_to_epoch(a.t_from), hhmm_to_epoch(a.t_to)
    times = list(range(t0 + 60 * a.offset_min, t1 + 1, 60 * a.every_min))
    if not a.report_only:
        plan_all(a, times, pairs_file, people_files, cfg)

    v = 0.5
    for line in open(cfg):
        if line.startswith("v_max_mps:"):
            v = float(line.split(":", 1)[1].split("#")[0])
    tracks = load_tracks(people_files)
    cases = []
    done = [t for t in times if os.path.exists(os.path.join(a.out, "runs", str(t), "summary.json"))]
    if a.report_only and len(done) < len(times):
        print(f"report on {len(done)} of {len(times)} planning times (the others not run)", file=sys.stderr)
    times = done
    for t in times:
        d = os.path.join(a.out, "runs", str(t))
        s = json.load(open(os.path.join(d, "summary.json")))
        for p in s["pairs"]:
            ids = p.get("people", {}).get("person_ids", [])
            case = {"time": t, "pair": p["name"], "people_present": len(ids),
                    "query_with_prediction_s": p.get("people", {}).get("query_with_prediction_s"),
                    "predict_s": p.get("people", {}).get("predict_s"),
                    "aware_cost_table_s": p["aware"]["cost_table_s"]}
            for key, which, suffix in (("shortest", "baseline", "_baseline.csv"),
                                       ("flow_only", "flow_only", "_flow_only.csv"),
                                       ("aware", "aware", "_aware.csv")):
                r = p[which]
                path = read_path(os.path.join(d, p["name"] + suffix))
                length, dur, mins = traverse(path, t, v, tracks, ids)
                _, _, mins_all = traverse(path, t, v, tracks, tracks.keys())
                case[key] = {"solved": r["solved"], "length_m": r["length_m"],
                             "against_flow_fraction": r["against_flow_fraction"],
                             "traversal_s": dur,
                             "close_encounters": sum(1 for m in mins.values() if m < CLOSE_M),
                             "close_encounters_all": sum(1 for m in mins_all.values() if m < CLOSE_M),
                             "min_person_distance_m": min(mins.values()) if mins else None,
                             "people_cost": r.get("people_cost", 0.0)}
            cases.append(case)

    def pooled(key, field):
        return sum(c[key][field] for c in cases)

    def mean(xs):
        xs = [x for x in xs if x is not None]
        return sum(xs) / len(xs) if xs else float("nan")

    def median(xs):
        xs = sorted(x for x in xs if x is not None)
        if not xs:
            return float("nan")
        n = len(xs)
        return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])

    summary = {"cases": len(cases), "times": len(times), "step_s": STEP_S, "close_m": CLOSE_M,
               "v_max_mps": v, "config": cfg, "map": a.map, "people_files": people_files}
    for key in ("shortest", "flow_only", "aware"):
        summary[key] = {
            "close_encounters": pooled(key, "close_encounters"),
            "close_encounters_all": pooled(key, "close_encounters_all"),
            "mean_traversal_s": mean([c[key]["traversal_s"] for c in cases]),
            "mean_against_flow_fraction": mean([c[key]["against_flow_fraction"] for c in cases]),
            "mean_min_person_distance_m": mean([c[key]["min_person_distance_m"] for c in cases]),
            "solved": sum(c[key]["solved"] for c in cases)}
    fo, aw = summary["flow_only"], summary["aware"]
    summary["encounter_reduction_vs_flow_only"] = (
        1.0 - aw["close_encounters"] / fo["close_encounters"] if fo["close_encounters"] else None)
    summary["encounter_reduction_all_vs_flow_only"] = (
        1.0 - aw["close_encounters_all"] / fo["close_encounters_all"] if fo["close_encounters_all"] else None)
    summary["wilcoxon_flow_only_minus_aware"] = common.wilcoxon_greater(
        [c["flow_only"]["close_encounters"] - c["aware"]["close_encounters"] for c in cases])
    summary["wilcoxon_all_flow_only_minus_aware"] = common.wilcoxon_greater(
        [c["flow_only"]["close_encounters_all"] - c["aware"]["close_encounters_all"] for c in cases])
    summary["traversal_ratio_aware_vs_flow_only"] = aw["mean_traversal_s"] / fo["mean_traversal_s"]
    summary["against_flow_rise_aware_vs_flow_only"] = (
        aw["mean_against_flow_fraction"] - fo["mean_against_flow_fraction"])
    summary["median_people_present"] = median([c["people_present"] for c in cases])
    summary["median_query_with_prediction_s"] = median(
        [c["query_with_prediction_s"] - c["aware_cost_table_s"] for c in cases
         if c["query_with_prediction_s"] is not None])
    summary["p90_query_with_prediction_s"] = sorted(
        c["query_with_prediction_s"] - c["aware_cost_table_s"] for c in cases
        if c["query_with_prediction_s"] is not None)[int(0.9 * (len(cases) - 1))]
    out = {"summary": summary, "cases": cases}
    tmp = os.path.join(a.out, "replay.json.tmp")
    with open(tmp, "w") as fh:
        json.dump(out, fh, indent=1)
    os.replace(tmp, os.path.join(a.out, "replay.json"))
    print(f"| path | close encounters (present at T) | close encounters (all persons) | mean traversal [s] "
          f"| mean against_flow_fraction | mean min distance [m] | solved |\n|---|---|---|---|---|---|---|")
    for key in ("shortest", "flow_only", "aware"):
        x = summary[key]
        print(f"| {key} | {x['close_encounters']} | {x['close_encounters_all']} | {x['mean_traversal_s']:.1f} | "
              f"{x['mean_against_flow_fraction']:.3f} | {x['mean_min_person_distance_m']:.2f} | "
              f"{x['solved']}/{len(cases)} |")
    w = summary["wilcoxon_flow_only_minus_aware"]
    red = summary["encounter_reduction_vs_flow_only"]
    print(f"\n{len(cases)} cases ({len(times)} times x {len(cases) // max(1, len(times))} pairs); "
          f"aware vs flow-only: encounters {'n/a' if red is None else f'{-100 * red:+.1f} %'}, Wilcoxon one-sided "
          f"p = {w['p']:.3g} (n = {w['n_nonzero']} non-zero); traversal x{summary['traversal_ratio_aware_vs_flow_only']:.3f}; "
          f"against_flow_fraction {summary['against_flow_rise_aware_vs_flow_only']:+.3f}; people present "
          f"median {summary['median_people_present']}; query with prediction median "
          f"{summary['median_query_with_prediction_s']:.3f} s, p90 {summary['p90_query_with_prediction_s']:.3f} s")
    return summary


if __name__ == "__main__":
    main()
