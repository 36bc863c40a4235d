#!/usr/bin/env python3
"""The mixture forecaster's correlated mode density (`--density correlated`: per draw one shared
latent offset with a learned loading per step, trained by the exact NLL), against today's Gaussian
modes, chosen on validation (issue 40 / 35, docs/forecaster.md). Validation only, the split of
experiments/forecaster_tune_density.py: ATC *_train files, persons with id % 7 != 0 train
(`--persons train --person-modulus 7`), id % 7 == 0 score (`--persons test --person-modulus 7`);
the NeMo map built without the scored persons (configs/atc/nemo.yaml on the training persons).
Every model: seed 0, 2 threads, configs/atc/lhmp.yaml's grid, --scale-bounds -60 80 -40 20, the
point head on (today's default); scored with configs/atc/forecaster.yaml (k = 20, seed 42, point
rule `model`). No test split is read (common.tuning refuses one).

Chose (2026-12-24): nothing new; Gaussian modes stay the default and `--density correlated` an
option. Correlated modes were not admissible: their KDE-NLL was 0.66-1.40 nats above Gaussian's at
every horizon (limit 0.05), though their mean minADE20 ratio was 0.930 and their mean point-ADE
ratio 0.996.

The rule, fixed by the lead before any number existed:
  - candidates: the NeMo-map mixture, seed 0, point head on (today's default), point rule `model`:
    density gaussian (today's default) and density correlated;
  - admissible: KDE-NLL at no horizon (10–60 s) more than 0.05 nats above gaussian's, and the mean
    over horizons of the point-ADE ratio correlated/gaussian ≤ 1.01;
  - chosen: correlated becomes `lhmp train-forecaster`'s default for the mixture
    (setMixtureDefaults, which `lhmp calibrate`'s step 7 also uses) if it is admissible and the
    mean over the horizons of its minADE₂₀ ratio to gaussian's is ≤ 0.97; otherwise gaussian
    stays.

Reported per horizon for both: point ADE, minADE20, KDE-NLL, the exact NLL (model_nll_mean),
kde_coverage_50 / 90; and each model's training time (wall and CPU seconds of the
train-forecaster process, measured when it was trained; kept beside the model).

    experiments/forecaster_tune_correlated.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_correlated; LHMP overrides BUILD_DIR's binary). NEMO_MAP: the
validation NeMo map (built into OUT_DIR where not given or missing). Models and scores already in
OUT_DIR are kept. Writes OUT_DIR/choice.json and prints the table.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

CFG = "configs/atc/forecaster.yaml"
DENSITIES = ("gaussian", "correlated")


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_correlated", positional=True)
    train, fit_side, val_side, nemo = common.atc_validation_sides(lhmp, out)
    shared = ["--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20",
              "--threads", "2", "--seed", "0", "--quiet"]

    res, train_time = {}, {}
    for d in DENSITIES:
        name = f"val_nemo_{d}"
        model = f"{out}/{name}.lhmpf"
        timing = f"{out}/{name}.train_time.json"
        if not os.path.isfile(model):
            t = common.timed_run([lhmp, "train-forecaster", "--map", nemo, "--density", d,
                                  *fit_side, *shared, "--out", model])
            common.write_json(timing, t)
        train_time[d] = common.load_json(timing) if os.path.isfile(timing) else None
        if not os.path.isfile(f"{out}/{name}.json"):
            common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", model,
                        "--map", nemo, *val_side, "--config", CFG, "--seed", "42", "--threads",
                        "2", "--json", f"{out}/{name}.json", "--per-trajectory",
                        f"{out}/{name}.traj.csv", "--quiet"])
        res[d] = common.load_json(f"{out}/{name}.json")

    horizons = [h["horizon_s"] for h in res["gaussian"]["horizons"]]

    def row(j):
        hs = j["horizons"]
        return {"ade": [h["by_point_prediction"]["model"]["ade_mean"] for h in hs],
                "min_ade": [h["ade_min_k"] for h in hs],
                "kde_nll": [h["kde_nll_mean"] for h in hs],
                "model_nll": [h.get("model_nll_mean") for h in hs],
                "kde_coverage_50": [h["kde_coverage_50"] for h in hs],
                "kde_coverage_90": [h["kde_coverage_90"] for h in hs]}

    rows = {d: row(res[d]) for d in DENSITIES}
    for d in DENSITIES:
        rows[d]["train_time"] = train_time[d]
    table = [["density / horizon", *[f"{h:g} s" for h in horizons]]]
    for d in DENSITIES:
        r = rows[d]
        for key, label in (("ade", "point ADE"), ("min_ade", "minADE20"), ("kde_nll", "KDE-NLL"),
                           ("model_nll", "NLL"), ("kde_coverage_50", "KDE cover 50"),
                           ("kde_coverage_90", "KDE cover 90")):
            table.append([f"{d} {label}",
                          *["—" if v is None else f"{v:.3f}" for v in r[key]]])
    print("\n".join(common.table(table[0], table[1:])))
    for d in DENSITIES:
        t = train_time[d]
        print(f"{d}: training " + (f"{t['wall_s']:.1f} s wall, {t['cpu_s']:.1f} s CPU" if t
                                   else "time unknown (model trained before this script)"))

    g, c = rows["gaussian"], rows["correlated"]
    kde_excess = [a - b for a, b in zip(c["kde_nll"], g["kde_nll"])]
    ade_ratio = common.mean([a / b for a, b in zip(c["ade"], g["ade"])])
    min_ade_ratio = common.mean([a / b for a, b in zip(c["min_ade"], g["min_ade"])])
    admissible = all(e <= 0.05 for e in kde_excess) and ade_ratio <= 1.01
    chosen = "correlated" if admissible and min_ade_ratio <= 0.97 else "gaussian"
    choice = {"density": chosen, "admissible": admissible,
              "kde_nll_excess": kde_excess, "max_kde_nll_excess": max(kde_excess),
              "mean_point_ade_ratio": ade_ratio, "mean_min_ade_ratio": min_ade_ratio,
              "horizons_s": horizons, "rows": rows}
    common.write_json(f"{out}/choice.json", choice)
    print(f"correlated vs gaussian: KDE-NLL excess at most {max(kde_excess):+.3f} nats (≤ 0.05), "
          f"mean point-ADE ratio {ade_ratio:.4f} (≤ 1.01): "
          f"{'admissible' if admissible else 'not admissible'}; mean minADE20 ratio "
          f"{min_ade_ratio:.4f} (≤ 0.97 to choose)")
    print(f"chosen: density {chosen}")


if __name__ == "__main__":
    main()
