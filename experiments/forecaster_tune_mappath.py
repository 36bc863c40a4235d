#!/usr/bin/env python3
"""The mixture forecaster's map path (`--map-path flow`: the map asked along the path its own flow
leads to, plus the path point's offset), against today's constant-velocity line (`--map-path cv`),
chosen on validation (issue 40, docs/forecaster.md "map path"). Validation only, the split of
experiments/forecaster_tune_density.py: ATC *_train files, persons with id % 7 != 0 train
(`--persons train --person-modulus 7`), id % 7 == 0 score (`--persons test --person-modulus 7`);
the NeMo map built without the scored persons (configs/atc/nemo.yaml on the training persons).
Every model: 2 threads, configs/atc/lhmp.yaml's grid, --scale-bounds -60 80 -40 20, today's
mixture defaults otherwise (Gaussian modes, the point head); seeds 0 and 1; scored with
configs/atc/forecaster.yaml (k = 20, seed 42, point rule `model`). No test split is read
(common.tuning refuses one).

Chose (2026-12-24): nothing new; `--map-path cv` stays the default and `--map-path flow` an
option. Flow's point ADE was 1.004x cv's over 30-60 s (limit 0.98), 1.012 / 1.021 / 1.029 /
1.018 / 0.989 / 0.981x at 10-60 s (limit 1.01 at every horizon), and its KDE-NLL up to 0.167
nats above cv's (limit 0.05).

The rule, fixed by the lead before any number existed:
  - candidates: the NeMo-map mixture with today's defaults (Gaussian, point head, point rule
    `model`) and map_path cv vs flow, seeds 0 and 1 each;
  - score: per horizon the point ADE ratio flow / cv (mean over the two seeds of each's mean
    ADE); also reported: the MLP (`--kind mlp`, seed 0 and 1) and the zero-map mixture
    (`--zero-map`, seeds 0 and 1) on the same windows, minADE₂₀, KDE-NLL;
  - chosen: `flow` becomes `lhmp train-forecaster`'s default for the mixture (setMixtureDefaults,
    also used by `lhmp calibrate` step 7) if the mean of its ratios over 30–60 s is ≤ 0.98, no
    horizon's ratio is above 1.01 and its KDE-NLL is at no horizon more than 0.05 nats above
    cv's; else cv stays and flow stays an option.

(`--zero-map` is the CLI's `--zero-map-inputs`. KDE-NLL and minADE₂₀ of a pair are, like its point
ADE, the mean over the two seeds of each's value.)

Reported per horizon: point ADE of cv, flow, the MLP and the zero-map mixture, minADE20 and KDE-NLL
of cv, flow and zero-map, and each model's training time (wall and CPU seconds of the
train-forecaster process, measured when it was trained; kept beside the model).

    experiments/forecaster_tune_mappath.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_mappath; LHMP overrides BUILD_DIR's binary). NEMO_MAP: the
validation NeMo map (built into OUT_DIR where not given or missing). Models and scores already in
OUT_DIR are kept. Writes OUT_DIR/choice.json and prints the table.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

CFG = "configs/atc/forecaster.yaml"
SEEDS = (0, 1)
# name: (train-forecaster arguments, whether it is served with the map)
KINDS = {"cv": (["--map-path", "cv"], True),
         "flow": (["--map-path", "flow"], True),
         "mlp": (["--kind", "mlp"], False),
         "zero": (["--zero-map-inputs", "--map-path", "cv"], False)}


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_mappath", positional=True)
    train, fit_side, val_side, nemo = common.atc_validation_sides(lhmp, out)
    shared = ["--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20",
              "--threads", "2", "--quiet"]

    res, train_time = {}, {}
    for kind, (args, with_map) in KINDS.items():
        for seed in SEEDS:
            name = f"val_{kind}_s{seed}"
            model = f"{out}/{name}.lhmpf"
            timing = f"{out}/{name}.train_time.json"
            if not os.path.isfile(model):
                t = common.timed_run([lhmp, "train-forecaster",
                                      *(["--map", nemo] if with_map else []), *args, *fit_side,
                                      *shared, "--seed", str(seed), "--out", model])
                common.write_json(timing, t)
            train_time[name] = common.load_json(timing) if os.path.isfile(timing) else None
            if not os.path.isfile(f"{out}/{name}.json"):
                common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", model,
                            *(["--map", nemo] if with_map else []), *val_side, "--config", CFG,
                            "--seed", "42", "--threads", "2", "--json", f"{out}/{name}.json",
                            "--per-trajectory", f"{out}/{name}.traj.csv", "--quiet"])
            res[(kind, seed)] = common.load_json(f"{out}/{name}.json")

    horizons = [h["horizon_s"] for h in res[("cv", 0)]["horizons"]]

    def per_seed(j, kind):
        hs = j["horizons"]
        ade = [(h["by_point_prediction"]["model"]["ade_mean"] if kind != "mlp" else h["ade_mean"])
               for h in hs]
        return {"ade": ade, "min_ade": [h.get("ade_min_k") for h in hs],
                "kde_nll": [h.get("kde_nll_mean") for h in hs]}

    def seed_mean(values):
        return None if any(v is None for v in values) else common.mean(values)

    rows = {}
    for kind in KINDS:
        seeds = {s: per_seed(res[(kind, s)], kind) for s in SEEDS}
        rows[kind] = {key: [seed_mean([seeds[s][key][i] for s in SEEDS])
                            for i in range(len(horizons))]
                      for key in ("ade", "min_ade", "kde_nll")}
        rows[kind]["by_seed"] = seeds
        rows[kind]["train_time"] = {s: train_time[f"val_{kind}_s{s}"] for s in SEEDS}

    table = [["/ horizon", *[f"{h:g} s" for h in horizons]]]
    for kind in KINDS:
        r = rows[kind]
        keys = (("ade", "point ADE"),) if kind == "mlp" else (
            ("ade", "point ADE"), ("min_ade", "minADE20"), ("kde_nll", "KDE-NLL"))
        for key, label in keys:
            table.append([f"{kind} {label}", *["—" if v is None else f"{v:.3f}" for v in r[key]]])
    cv, flow = rows["cv"], rows["flow"]
    ratio = [f / c for f, c in zip(flow["ade"], cv["ade"])]
    table.append(["flow / cv point ADE", *[f"{v:.4f}" for v in ratio]])
    for other in ("mlp", "zero"):
        for kind in ("cv", "flow"):
            table.append([f"{kind} / {other} point ADE",
                          *[f"{a / b:.4f}" for a, b in zip(rows[kind]["ade"], rows[other]["ade"])]])
    print("\n".join(common.table(table[0], table[1:])))
    for kind in KINDS:
        for s in SEEDS:
            t = train_time[f"val_{kind}_s{s}"]
            print(f"{kind} seed {s}: training " +
                  (f"{t['wall_s']:.1f} s wall, {t['cpu_s']:.1f} s CPU" if t
                   else "time unknown (model trained before this script)"))

    late = [i for i, h in enumerate(horizons) if 30 <= h <= 60]
    late_ratio = common.mean([ratio[i] for i in late])
    max_ratio = max(ratio)
    kde_excess = [f - c for f, c in zip(flow["kde_nll"], cv["kde_nll"])]
    chosen = ("flow" if late_ratio <= 0.98 and max_ratio <= 1.01 and
              all(e <= 0.05 for e in kde_excess) else "cv")
    choice = {"map_path": chosen, "mean_ratio_30_60": late_ratio, "max_ratio": max_ratio,
              "ratio_flow_cv": ratio, "kde_nll_excess": kde_excess,
              "max_kde_nll_excess": max(kde_excess), "horizons_s": horizons, "rows": rows}
    common.write_json(f"{out}/choice.json", choice)
    print(f"flow vs cv: mean point-ADE ratio over 30-60 s {late_ratio:.4f} (≤ 0.98), largest "
          f"ratio {max_ratio:.4f} (≤ 1.01), KDE-NLL excess at most {max(kde_excess):+.3f} nats "
          f"(≤ 0.05)")
    print(f"chosen: map_path {chosen}")


if __name__ == "__main__":
    main()
