#!/usr/bin/env python3
"""The mixture forecaster's mode density and point rule, chosen on validation (issue 40,
docs/results/forecaster.md "Laplace modes"). Validation only: ATC *_train files, persons with
id % 7 != 0 train (`--persons train --person-modulus 7`), id % 7 == 0 score; maps built without
the scored persons (NeMo: configs/atc/nemo.yaml, CLiFF: configs/atc/cliff_hourly.yaml, on the same
training persons). Every model: seed 0, 2 threads, configs/atc/lhmp.yaml's grid,
--scale-bounds -60 80 -40 20; scored with configs/atc/forecaster.yaml (k = 20, seed 42). The
MLP peer (--kind mlp) is scored on the same windows.

Chose (2026-12-24): the auxiliary L1 point head as the mixture's default (`lhmp train-forecaster`
without --no-point-head), with Gaussian modes and configs/atc/forecaster.yaml's point rule `model`
(now the head): mean ratio to the MLP 0.992, against 1.108 for gaussian/model. The first rule
chose gaussian/geometric_median (1.036); Laplace modes were excluded by the KDE-NLL condition
(laplace/geometric_median 1.024, but its 30 s KDE-NLL 5.946 nats, 0.101 above gaussian/model's).

The rule, fixed before any number was seen:
  candidates: density (gaussian, laplace) x point rule (model: the most likely mode;
    geometric_median and mean of the 20 draws), on the NeMo-map mixture;
  score: the mean over the six horizons (10-60 s) of the point ADE ratio to the MLP's;
  admissible: KDE-NLL at no horizon more than 0.1 nats above gaussian/model's (today's default)
    and the mean minADE20 over the horizons at most 5 % above it;
  chosen: the admissible candidate of the lowest score; gaussian/model stays unless a candidate
    beats its score by at least 0.01. The density so chosen applies to every map; the zero-map and
    CLiFF mixtures are reported to show whether the choice holds for them (not used to choose).
Then, fixed before any point-head model was trained: the same NeMo-map mixture with the chosen
density and an auxiliary L1 point head (--point-head), point rule model (the head), replaces that
choice if it is admissible by the same conditions and its score is lower by at least 0.01.

    experiments/forecaster_tune_density.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_density; LHMP overrides BUILD_DIR's binary). Maps: NEMO_MAP
and CLIFF_MAP (built into OUT_DIR where not given or missing); CLIFF=0 skips the CLiFF pair.
Models and scores already in OUT_DIR are kept. Writes OUT_DIR/choice.json and prints the table.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

CFG = "configs/atc/forecaster.yaml"
RULES = ("model", "geometric_median", "mean")
DENSITIES = ("gaussian", "laplace")


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_density", positional=True)
    train, fit_side, val_side, nemo = common.atc_validation_sides(lhmp, out)
    maps = {"nemo": nemo, "zero": None}
    if common.env("CLIFF", "1") != "0":
        cliff = os.environ.get("CLIFF_MAP") or f"{out}/cliff_val.yaml"
        if not os.path.isfile(cliff):
            common.run([lhmp, "build", "--type", "cliff", "--config", "configs/atc/cliff_hourly.yaml",
                        *fit_side, "--out", cliff, "--quiet"])
        maps["cliff"] = cliff
    shared = ["--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20",
              "--threads", "2", "--seed", "0", "--quiet"]

    def score(name, model, map_path):
        if not os.path.isfile(f"{out}/{name}.json"):
            common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", model,
                        *(["--map", map_path] if map_path else []), *val_side, "--config", CFG,
                        "--seed", "42", "--threads", "2", "--json", f"{out}/{name}.json",
                        "--per-trajectory", f"{out}/{name}.traj.csv", "--quiet"])
        return common.load_json(f"{out}/{name}.json")

    mlp_model = f"{out}/val_mlp.lhmpf"
    if not os.path.isfile(mlp_model):
        common.run([lhmp, "train-forecaster", "--kind", "mlp", *fit_side, *shared, "--out", mlp_model])
    mlp = score("val_mlp", mlp_model, None)
    horizons = [h["horizon_s"] for h in mlp["horizons"]]
    mlp_ade = [h["ade_mean"] for h in mlp["horizons"]]
    res = {}
    for m, map_path in maps.items():
        for d in DENSITIES:
            name = f"val_{m}_{d}"
            model = f"{out}/{name}.lhmpf"
            if not os.path.isfile(model):
                args = ["--map", map_path] if map_path else ["--zero-map-inputs"]
                common.run([lhmp, "train-forecaster", *args, "--density", d, "--no-point-head",
                            *fit_side, *shared, "--out", model])
            res[(m, d)] = score(name, model, map_path)

    def row(j, rule):
        hs = j["horizons"]
        ade = [h["by_point_prediction"][rule]["ade_mean"] for h in hs]
        return {"ade": ade, "ratio": [a / b for a, b in zip(ade, mlp_ade)],
                "min_ade": [h["ade_min_k"] for h in hs], "kde_nll": [h["kde_nll_mean"] for h in hs],
                "model_nll": [h.get("model_nll_mean") for h in hs]}

    table = [["map / density / point rule", "mean ratio to MLP",
              *[f"{h:g} s ADE · minADE · KDE-NLL · NLL" for h in horizons]]]
    table.append(["MLP (--kind mlp)", "1", *[f"{a:.3f}" for a in mlp_ade]])
    rows = {}
    for (m, d), j in res.items():
        for rule in RULES:
            r = row(j, rule)
            rows[(m, d, rule)] = r
            table.append([f"{m} / {d} / {rule}", f"{common.mean(r['ratio']):.4f}",
                          *[f"{a:.3f} · {mk:.3f} · {k:.3f} · {n:.3f}" for a, mk, k, n in
                            zip(r["ade"], r["min_ade"], r["kde_nll"], r["model_nll"])]])
    print("\n".join(common.table(table[0], table[1:])))

    base = rows[("nemo", "gaussian", "model")]
    default_score = common.mean(base["ratio"])
    verdicts, beating = {}, []
    for d in DENSITIES:
        for rule in RULES:
            r = rows[("nemo", d, rule)]
            s = common.mean(r["ratio"])
            ok = (all(k <= b + 0.1 for k, b in zip(r["kde_nll"], base["kde_nll"])) and
                  common.mean(r["min_ade"]) <= 1.05 * common.mean(base["min_ade"]))
            verdicts[f"{d}/{rule}"] = {"score": s, "admissible": ok}
            if ok and s <= default_score - 0.01:
                beating.append((s, d, rule))
    best_score, *best = min(beating) if beating else (default_score, "gaussian", "model")
    # Rule 2: the point head with the chosen density.
    head_name = f"val_nemo_{best[0]}_head"
    head_model = f"{out}/{head_name}.lhmpf"
    if not os.path.isfile(head_model):
        common.run([lhmp, "train-forecaster", "--map", nemo, "--density", best[0], "--point-head",
                    *fit_side, *shared, "--out", head_model])
    head = row(score(head_name, head_model, nemo), "model")
    head_score = common.mean(head["ratio"])
    head_ok = (all(k <= b + 0.1 for k, b in zip(head["kde_nll"], base["kde_nll"])) and
               common.mean(head["min_ade"]) <= 1.05 * common.mean(base["min_ade"]))
    print(f"nemo / {best[0]} / point head: mean ratio to the MLP {head_score:.4f}; " +
          " | ".join(f"{a:.3f} · {mk:.3f} · {k:.3f} · {n:.3f}" for a, mk, k, n in
                     zip(head["ade"], head["min_ade"], head["kde_nll"], head["model_nll"])))
    rows[("nemo", best[0], "point_head")] = head
    verdicts[f"{best[0]}/point_head"] = {"score": head_score, "admissible": head_ok}
    point_head = head_ok and head_score <= best_score - 0.01
    if point_head:
        best, best_score = [best[0], "model"], head_score
    choice = {"density": best[0], "point_head": point_head, "point_prediction": best[1],
              "score": best_score,
              "default_score": default_score, "candidates": verdicts,
              "horizons_s": horizons, "mlp_ade": mlp_ade,
              "rows": {"/".join(k): v for k, v in rows.items()}}
    common.write_json(f"{out}/choice.json", choice)
    print(f"chosen: density {best[0]}, point head {point_head}, point rule {best[1]} (mean ratio "
          f"to the MLP "
          f"{best_score:.4f}; gaussian/model {default_score:.4f})")


if __name__ == "__main__":
    main()
