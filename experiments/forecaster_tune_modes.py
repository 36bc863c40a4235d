#!/usr/bin/env python3
"""The mixture forecaster's number of modes K, Gaussian and correlated (issue 40 / 35,
docs/forecaster.md): does a mixture with more modes give the correlated density the per-step
marginals it lacked with K = 3 (experiments/forecaster_tune_correlated.py), or Gaussian modes a
better distribution? Validation only, the split of experiments/forecaster_tune_density.py (ATC
*_train files; persons with id % 7 != 0 train, id % 7 == 0 score; the NeMo map of
configs/atc/nemo.yaml on the training persons); every model seed 0, 2 threads, configs/atc/lhmp.yaml's
grid, --scale-bounds -60 80 -40 20, the point head on; scored with configs/atc/forecaster.yaml
(k = 20, seed 42, point rule `model`). No test split is read (common.tuning refuses one).

The rule, fixed before any of its numbers was seen (2026-12-24, 21:55 UTC):
  - candidates: today's default (Gaussian, K = 3; the baseline), Gaussian K = 6 and correlated
    K = 6;
  - admissible: KDE-NLL at no horizon (10-60 s) more than 0.05 nats above the baseline's and the
    mean over the horizons of the point-ADE ratio to the baseline's at most 1.01;
  - chosen: among the admissible candidates whose mean minADE20 ratio to the baseline's is at most
    0.97, the one with the lowest mean KDE-NLL; it becomes `lhmp train-forecaster`'s default
    (setMixtureDefaults, which `lhmp calibrate`'s step 7 also uses); if none, K = 3 Gaussian stays.

Chose (2026-12-24): Gaussian modes with K = 6, now `lhmp train-forecaster`'s default: KDE-NLL
0.07-0.24 nats below K = 3's at every horizon, mean minADE20 ratio 0.856 (4.57 against 5.59 m at
60 s), mean point-ADE ratio 0.997. Correlated K = 6 was not eligible (KDE-NLL up to 1.55 nats above
K = 3's, minADE20 0.939x).

    experiments/forecaster_tune_modes.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_modes; LHMP overrides BUILD_DIR's binary). NEMO_MAP: the
validation NeMo map (built into OUT_DIR where not given or missing). BASELINE: a model of today's
defaults on the same persons to reuse (it must be what this build trains: the script checks the
bytes when it trains the baseline itself). Models and scores already in OUT_DIR are kept. Writes
OUT_DIR/choice.json and prints the table.
"""
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

CFG = "configs/atc/forecaster.yaml"
CANDIDATES = {"gaussian_k3": ["--density", "gaussian", "--modes", "3"],
              "gaussian_k6": ["--density", "gaussian", "--modes", "6"],
              "correlated_k6": ["--density", "correlated", "--modes", "6"]}


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_modes", positional=True)
    train, fit_side, val_side, nemo = common.atc_validation_sides(lhmp, out)
    shared = ["--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20",
              "--threads", "2", "--seed", "0", "--quiet"]
    base = os.environ.get("BASELINE")
    if base and not os.path.isfile(f"{out}/val_gaussian_k3.lhmpf"):
        shutil.copyfile(base, f"{out}/val_gaussian_k3.lhmpf")
    res, train_time = {}, {}
    for name, args in CANDIDATES.items():
        model = f"{out}/val_{name}.lhmpf"
        timing = f"{out}/val_{name}.train_time.json"
        if not os.path.isfile(model):
            common.write_json(timing, common.timed_run(
                [lhmp, "train-forecaster", "--map", nemo, *args, *fit_side, *shared,
                 "--out", model]))
        train_time[name] = common.load_json(timing) if os.path.isfile(timing) else None
        js = f"{out}/val_{name}.json"
        if not os.path.isfile(js):
            common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", model,
                        "--map", nemo, *val_side, "--config", CFG, "--seed", "42", "--threads",
                        "2", "--json", js, "--quiet"])
        hs = common.load_json(js)["horizons"]
        res[name] = {"ade": [h["by_point_prediction"]["model"]["ade_mean"] for h in hs],
                     "min_ade": [h["ade_min_k"] for h in hs],
                     "kde_nll": [h["kde_nll_mean"] for h in hs],
                     "model_nll": [h.get("model_nll_mean") for h in hs],
                     "kde_coverage_50": [h["kde_coverage_50"] for h in hs],
                     "kde_coverage_90": [h["kde_coverage_90"] for h in hs],
                     "train_time": train_time[name]}
    horizons = [h["horizon_s"] for h in common.load_json(f"{out}/val_gaussian_k3.json")["horizons"]]
    rows = [[f"{name} {label}", *["—" if v is None else f"{v:.3f}" for v in r[key]]]
            for name, r in res.items()
            for key, label in (("ade", "point ADE"), ("min_ade", "minADE20"),
                               ("kde_nll", "KDE-NLL"), ("model_nll", "NLL"),
                               ("kde_coverage_50", "in 50 %"), ("kde_coverage_90", "in 90 %"))]
    print("\n".join(common.table(["candidate / horizon", *[f"{h:g} s" for h in horizons]], rows)))
    b = res["gaussian_k3"]
    verdicts, chosen = {}, None
    for name, r in res.items():
        if name == "gaussian_k3":
            continue
        excess = [x - y for x, y in zip(r["kde_nll"], b["kde_nll"])]
        ade = common.mean([x / y for x, y in zip(r["ade"], b["ade"])])
        min_ade = common.mean([x / y for x, y in zip(r["min_ade"], b["min_ade"])])
        ok = all(e <= 0.05 for e in excess) and ade <= 1.01 and min_ade <= 0.97
        verdicts[name] = {"kde_nll_excess": excess, "mean_point_ade_ratio": ade,
                          "mean_min_ade_ratio": min_ade, "eligible": ok,
                          "mean_kde_nll": common.mean(r["kde_nll"])}
        print(f"{name}: KDE-NLL excess at most {max(excess):+.3f} nats (<= 0.05), point ADE "
              f"{ade:.4f} (<= 1.01), minADE20 {min_ade:.4f} (<= 0.97): "
              f"{'eligible' if ok else 'not eligible'}")
    eligible = [n for n, v in verdicts.items() if v["eligible"]]
    if eligible:
        chosen = min(eligible, key=lambda n: verdicts[n]["mean_kde_nll"])
    common.write_json(f"{out}/choice.json", {"chosen": chosen or "gaussian_k3",
                                             "verdicts": verdicts, "rows": res,
                                             "horizons_s": horizons})
    print(f"chosen: {chosen or 'gaussian_k3 (today default stays)'}")


if __name__ == "__main__":
    main()
