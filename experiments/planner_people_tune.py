#!/usr/bin/env python3
"""How the people.* defaults of configs/atc/plan.yaml were chosen (issue #36; docs/results/planner.md,
"How the defaults were chosen"). A tuning entry (common.tuning()): it never reads a test person nor a
held-out planning case.

Validation: the replay of experiments/planner_replay.py with
- people: the *train-side* persons (the ATC *_train files), subsampled to the test split's density:
  per file, the persons sorted by id and every ninth kept (rank % 9 == j; the train side holds
  nine times as many persons as the test side, e.g. 1370 against 152 in the 14:00 hour), for the
  residues j of --residues (default 0, 3, 6: three disjoint validation sets of test density);
- pairs: configs/atc/plan_pairs.yaml only (the six tuning pairs; plan_pairs_holdout.yaml stays held
  out);
- planning times other than the test replay's (the test replay plans at 10:00 + 10 min steps):
  10:05 and every --every-min (30) minutes to 19:35.
The map is the one the test replay uses (hourly CLiFF-maps from the *_train files), so the
validation persons walked through the map's own data (a small in-sample advantage the test persons
do not have).

Candidates: (people.weight, people.radius_m, people.horizon_s) of CANDIDATES. Rule: among the
candidates whose pooled mean traversal is at most 5 % longer than flow-only's and whose mean
against-flow share rises by at most 0.05, the largest pooled reduction of close encounters
(present at T) against flow-only; ties: the smaller weight, then the smaller radius, then the
shorter horizon.

Chose the shipped `weight: 100.0`, `radius_m: 2.0`, `horizon_s: 90.0` (issue #36, second round;
the table in docs/results/planner.md) by this rule: close encounters 44 -> 27 (38.6 %) at
traversal x1.020 and against-flow +0.007, against 44 -> 39 for the first round's 2 / 1 m / 30 s. Two more candidates (weight 30 at radius
1.5 m; weight 30 at radius 2 m and horizon 90 s) were started and stopped unfinished for time; they
are not in CANDIDATES and played no part.

    experiments/planner_people_tune.py --map out/p36/cliff_hourly_train/atc.yaml --out out/p36/tune
        [--lhmp build/apps/lhmp] [--threads 1] [--residues 0 3 6] [--every-min 30]
        [--candidates w2_r1 w100_r2_h90 ...] [--report-only]
Writes OUT/people/r<j>/ (the subsampled files), OUT/<candidate>/r<j>/replay.json
(experiments/planner_replay.py) and OUT/tune.json.
"""
import argparse
import gzip
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments import planner_replay  # noqa: E402

# name: (people.weight, people.radius_m, people.horizon_s)
CANDIDATES = {"w2_r1": (2.0, 1.0, 30.0), "w10_r2": (10.0, 2.0, 30.0), "w30_r2": (30.0, 2.0, 30.0),
              "w100_r2": (100.0, 2.0, 30.0), "w30_r3": (30.0, 3.0, 30.0),
              "w100_r2_h90": (100.0, 2.0, 90.0), "w300_r2_h90": (300.0, 2.0, 90.0)}
MAX_TRAVERSAL_RATIO, MAX_AGAINST_RISE = 1.05, 0.05
KEEP_EVERY = 9


def subsample(files, residue, out_dir):
    """Per file, the rows of the persons whose rank among the file's person ids (sorted) is
    residue mod KEEP_EVERY; written as OUT_DIR/<name>_v<residue>.csv.gz (once)."""
    os.makedirs(out_dir, exist_ok=True)
    out = []
    for f in files:
        name = os.path.basename(f).replace(".csv.gz", f"_v{residue}.csv.gz")
        dst = os.path.join(out_dir, name)
        out.append(dst)
        if os.path.exists(dst):
            continue
        with gzip.open(f, "rt") as fh:
            lines = fh.readlines()
        ids = sorted({int(float(l.split(",", 2)[1])) for l in lines if l.strip()})
        keep = {pid for k, pid in enumerate(ids) if k % KEEP_EVERY == residue}
        text = "".join(l for l in lines if l.strip() and int(float(l.split(",", 2)[1])) in keep)
        tmp = dst + ".tmp"
        with gzip.open(tmp, "wt") as fh:
            fh.write(text)
        os.replace(tmp, dst)
    return out


def pooled(case_lists):
    cases = [c for cs in case_lists for c in cs]
    fo = sum(c["flow_only"]["close_encounters"] for c in cases)
    aw = sum(c["aware"]["close_encounters"] for c in cases)
    mean = lambda key, f: sum(c[key][f] for c in cases) / len(cases)  # noqa: E731
    w = common.wilcoxon_greater([c["flow_only"]["close_encounters"] - c["aware"]["close_encounters"]
                                 for c in cases])
    return {"cases": len(cases), "flow_only": fo, "aware": aw,
            "reduction": (1.0 - aw / fo) if fo else None, "p": w["p"], "n_nonzero": w["n_nonzero"],
            "traversal_ratio": mean("aware", "traversal_s") / mean("flow_only", "traversal_s"),
            "against_rise": mean("aware", "against_flow_fraction") - mean("flow_only", "against_flow_fraction"),
            "changed": sum(1 for c in cases if abs(c["aware"]["length_m"] - c["flow_only"]["length_m"]) > 1e-6),
            "median_people_present": statistics.median([c["people_present"] for c in cases])}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lhmp", default=common.lhmp_binary())
    ap.add_argument("--map", required=True)
    ap.add_argument("--map-format", default="")
    ap.add_argument("--out", required=True)
    ap.add_argument("--threads", default="1")
    ap.add_argument("--residues", nargs="+", type=int, default=[0, 3, 6])
    ap.add_argument("--every-min", type=int, default=30)
    ap.add_argument("--to", default="19:45")
    ap.add_argument("--candidates", nargs="+", default=list(CANDIDATES))
    ap.add_argument("--people-risk", action="store_true", help="for experiments/planner_people_diagnose.py")
    ap.add_argument("--report-only", action="store_true")
    a = ap.parse_args()
    common.tuning()
    train = common.atc_files("train")
    if not train:
        sys.exit("no ATC *_train files (set LHMP_DATA_DIR)")
    people = {j: subsample(train, j, os.path.join(a.out, "people", f"r{j}")) for j in a.residues}
    rows = {}
    for name in a.candidates:
        w, r, h = CANDIDATES[name]
        per = []
        for j in a.residues:
            s = planner_replay.main(
                ["--lhmp", a.lhmp, "--map", a.map, *(["--map-format", a.map_format] if a.map_format else []),
                 "--out", os.path.join(a.out, name, f"r{j}"), "--people", *people[j],
                 "--pair-sets", "plan_pairs.yaml", "--set", f"people.weight={w}", f"people.radius_m={r}",
                 f"people.horizon_s={h}", "--from", "10:05", "--to", a.to, "--every-min", str(a.every_min),
                 "--threads", a.threads, *(["--people-risk"] if a.people_risk else []),
                 *(["--report-only"] if a.report_only else [])])
            del s
            per.append(json.load(open(os.path.join(a.out, name, f"r{j}", "replay.json")))["cases"])
        rows[name] = {"weight": w, "radius_m": r, "horizon_s": h, **pooled(per)}
    ok = [n for n, x in rows.items() if x["reduction"] is not None
          and x["traversal_ratio"] <= MAX_TRAVERSAL_RATIO and x["against_rise"] <= MAX_AGAINST_RISE]
    chosen = (max(ok, key=lambda n: (rows[n]["reduction"], -rows[n]["weight"], -rows[n]["radius_m"],
                                     -rows[n]["horizon_s"]))
              if ok else None)
    print("\n".join(common.table(
        ["candidate", "cases", "close encounters flow-only → aware", "reduction", "one-sided p (non-zero)",
         "traversal aware / flow-only", "against-flow rise", "paths changed"],
        [[n + (" **(chosen)**" if n == chosen else ""), x["cases"], f"{x['flow_only']} → {x['aware']}",
          "—" if x["reduction"] is None else f"{100 * x['reduction']:.1f} %", f"{x['p']:.3g} ({x['n_nonzero']})",
          f"{x['traversal_ratio']:.3f}", f"{x['against_rise']:+.3f}", x["changed"]] for n, x in rows.items()])))
    common.write_json(os.path.join(a.out, "tune.json"),
                      {"chosen": chosen, "rule": "max reduction s.t. traversal ratio <= 1.05 and against rise <= 0.05",
                       "residues": a.residues, "every_min": a.every_min, "rows": rows})


if __name__ == "__main__":
    main()
