#!/usr/bin/env python3
"""The shipped ATC distribution of futures on the ATC test split, scored once with the final
configs (issue #35): k = 20 for every predictor, free space and with the walls, no
--context-data.

    experiments/predictor_atc_distribution.py LHMP NEMO_MAP OUT_DIR [FORECASTER [CALIBRATED ...]]

NEMO_MAP: the NeMo map of configs/atc/nemo.yaml on every ATC training person (`lhmp train --config
configs/atc/nemo.yaml --data .../*_train.csv.gz --out nemo_atc.nemo`). Runs, all on the *_test files:

  nemo           --map NEMO_MAP --config configs/atc/lhmp.yaml
  cvm_noisy      --predictor cvm --config configs/atc/lhmp_cvm_noisy.yaml (calibrated)
  cvm_raw        --predictor cvm --config configs/atc/lhmp_cvm_noisy_cvmnoise.yaml (cvm-noise's sigma)
  cvm_det        --predictor cvm --config configs/atc/lhmp.yaml (deterministic: displacements, 0.75)
  cvm_det_cols   the cvm-noise config with sigma 0 and 1 rollout (columns, window 1.5: the
                 deterministic CVM of issue 14's ratios)
  nemo_occ, cvm_det_occ, cvm_det_cols_occ   the same with --occupancy configs/atc/map.yaml
  pool, pool_occ (with FORECASTER, the mixture forecaster trained with --map NEMO_MAP on the same
                 training persons)   --map NEMO_MAP --forecaster FORECASTER
                 --config configs/atc/lhmp_pool.yaml, free space and with the walls
  calibrated, calibrated_occ (with FORECASTER)   --map NEMO_MAP --forecaster CALIBRATED
                 [--forecaster CALIBRATED2 ...] --config configs/atc/lhmp_calibrated.yaml (the
                 forecaster alone, spreads x 0.35 (i / H)^-0.3 since 2026-12-25; CALIBRATED: its
                 model, the mixture of ten modes, trained as FORECASTER with --modes 10, default
                 FORECASTER; more model files after it make the served ensemble: the config's
                 two K = 10 models of seeds 0 and 1)

then `lhmp predict-plot --metric kde_coverage_50|kde_coverage_90` of nemo, cvm_noisy, cvm_raw,
pool and calibrated (the calibration curves), and the KDE pictures: one test window, the one whose NeMo KDE-NLL at
30 s is the median over the windows covered at 30 s (a typical window, chosen by that rule before
any picture was drawn), `lhmp predict --png --png-window I --png-horizon 10|30` for nemo and
cvm_noisy. Writes OUT_DIR/atc_distribution.json (every run's horizons, the 60 s ratios, the
window, and per run the paired KDE-NLL against both noisy CVMs: mean difference and the
one-sided p of "lower" over the windows both cover, common.compare) and prints a table. Chooses
nothing.
"""
import csv
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

LHMP_YAML = "configs/atc/lhmp.yaml"
POOL_YAML = "configs/atc/lhmp_pool.yaml"
CALIBRATED_YAML = "configs/atc/lhmp_calibrated.yaml"
NOISY = "configs/atc/lhmp_cvm_noisy.yaml"
RAW = "configs/atc/lhmp_cvm_noisy_cvmnoise.yaml"
OCC = "configs/atc/map.yaml"
PICTURE_HORIZONS = (10, 30)


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    lhmp, nemo_map, out = common.enter_root(*sys.argv[1:4])
    os.makedirs(out, exist_ok=True)
    test = common.atc_files("test")
    if not test:
        print("no ATC *_test files under %s" % common.atc_dir())
        return 77
    cols = os.path.join(out, "cvm_det_cols.yaml")
    text = open(RAW).read()
    for key, value in (("cvm.heading_sigma_rad", 0.0), ("cvm.speed_sigma_mps", 0.0),
                       ("cvm.rollouts", 1)):
        text = common.set_key(text, key, value)
    common.atomic_write(cols, text)
    runs = {"nemo": ["--map", nemo_map, "--config", LHMP_YAML],
            "cvm_noisy": ["--predictor", "cvm", "--config", NOISY],
            "cvm_raw": ["--predictor", "cvm", "--config", RAW],
            "cvm_det": ["--predictor", "cvm", "--config", LHMP_YAML],
            "cvm_det_cols": ["--predictor", "cvm", "--config", cols]}
    if len(sys.argv) > 4:
        runs["pool"] = ["--map", nemo_map, "--forecaster", os.path.abspath(sys.argv[4]),
                        "--config", POOL_YAML]
        calibrated = sys.argv[5:] or sys.argv[4:5]
        runs["calibrated"] = ["--map", nemo_map,
                              *[a for m in calibrated for a in ("--forecaster", os.path.abspath(m))],
                              "--config", CALIBRATED_YAML]
    for name in [n for n in ("nemo", "cvm_det", "cvm_det_cols", "pool", "calibrated")
                 if n in runs]:
        runs[name + "_occ"] = runs[name] + ["--occupancy", OCC]
    res = {}
    for name, args in runs.items():
        js, pt = (os.path.join(out, name + e) for e in (".json", ".csv"))
        common.run([lhmp, "predict", "--data"] + test + args +
                   ["--json", js, "--per-trajectory", pt, "--threads", "2", "--quiet"],
                   log=os.path.join(out, name + ".log"))
        j = json.load(open(js))
        res[name] = {"horizons": j["horizons"], "predict_s": j.get("predict_s")}
    curves = [("nemo", "NeMo (lhmp.yaml)"), ("cvm_noisy", "noisy CVM calibrated"),
              ("cvm_raw", "noisy CVM cvm-noise sigma")]
    if "pool" in runs:
        curves.append(("pool", "pool (lhmp_pool.yaml)"))
        curves.append(("calibrated", "forecaster (lhmp_calibrated.yaml)"))
    for level in ("50", "90"):
        common.run([lhmp, "predict-plot", "--json"] +
                   [os.path.join(out, n + ".json") for n, _ in curves] +
                   ["--labels"] + [label for _, label in curves] +
                   ["--metric", "kde_coverage_" + level,
                    "--title", "ATC test split, k = 20",
                    "--png", os.path.join(out, "predictor_atc_calibration_k20_%s.png" % level)],
                   quiet=True)
    # The picture's window: the median NeMo KDE-NLL at 30 s.
    rows = [r for r in csv.DictReader(open(os.path.join(out, "nemo.csv")))
            if r["covered"] == "1" and abs(float(r["horizon_s"]) - 30) < 1e-6]
    rows.sort(key=lambda r: (float(r["kde_nll"]), int(r["trajectory_index"])))
    pick = rows[len(rows) // 2]
    window = int(pick["trajectory_index"])
    per = {}
    for name in ("nemo", "cvm_noisy"):
        per[name] = {r["horizon_s"]: float(r["kde_nll"])
                     for r in csv.DictReader(open(os.path.join(out, name + ".csv")))
                     if r["trajectory_index"] == str(window) and r["covered"] == "1"}
        person = {r["person_id"] for r in csv.DictReader(open(os.path.join(out, name + ".csv")))
                  if r["trajectory_index"] == str(window)}
        if person != {pick["person_id"]}:
            sys.exit("window %d is person %s in %s, %s in nemo" % (window, person, name,
                                                                  pick["person_id"]))
        for h in PICTURE_HORIZONS:
            png = os.path.join(out, "predictor_atc_kde_%s_%ds.png" % (name, h))
            common.run([lhmp, "predict", "--data"] + test + runs[name] +
                       ["--json", os.path.join(out, "png_%s_%d.json" % (name, h)), "--png", png,
                        "--png-window", str(window), "--png-horizon", str(h), "--threads", "2",
                        "--quiet"], quiet=True)
    at = lambda name, h: next(x for x in res[name]["horizons"] if abs(x["horizon_s"] - h) < 1e-6)
    ratios = {}
    for space in ("", "_occ"):
        for det in ("cvm_det", "cvm_det_cols"):
            for name in [n for n in ("nemo", "pool", "calibrated") if n in runs]:
                ratios["%s%s / %s%s" % (name, space, det, space)] = (
                    at(name + space, 60)["ade_mean"] / at(det + space, 60)["ade_mean"])
    paired = {}
    for name in [n for n in ("nemo", "pool", "calibrated") if n in runs]:
        for base in ("cvm_noisy", "cvm_raw"):
            cmp = common.compare(
                *(common.load_traj(os.path.join(out, n + ".csv"), "kde_nll") for n in (name, base)))
            paired["%s - %s" % (name, base)] = {h: {"n": n, "mean": m, "ci95": [lo, hi], "p": p}
                                                for h, (n, m, lo, hi, p) in cmp.items()}
    summary = {"runs": res, "ade_60s_ratios": ratios, "kde_nll_paired": paired,
               "picture": {"trajectory_index": window, "person_id": pick["person_id"],
                           "rule": "median NeMo KDE-NLL at 30 s over the covered windows",
                           "kde_nll": per}}
    common.write_json(os.path.join(out, "atc_distribution.json"), summary)
    hs = [x["horizon_s"] for x in res["nemo"]["horizons"]]
    print("| run | " + " | ".join("%g s" % h for h in hs) + " |")
    print("|---|" + "---|" * len(hs))
    for name in runs:
        for key, label in (("kde_nll_mean", "KDE-NLL"), ("ade_min_k", "minADE"),
                           ("ade_mean", "ADE"), ("kde_coverage_50", "in 50 %"),
                           ("kde_coverage_90", "in 90 %")):
            print("| %s %s | " % (name, label) + " | ".join(
                "%.2f" % at(name, h)[key] for h in hs) + " |")
    for k, v in ratios.items():
        print("60 s point ADE %s: %.3f" % (k, v))
    for k, v in paired.items():
        print("KDE-NLL %s: " % k + ", ".join("%g s %+.2f (p %.2g)" % (float(h), d["mean"], d["p"])
                                             for h, d in v.items()))
    print("picture window %d (person %s): %s" % (window, pick["person_id"], per))
    return 0


if __name__ == "__main__":
    sys.exit(main())
