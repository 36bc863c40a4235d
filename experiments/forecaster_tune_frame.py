#!/usr/bin/env python3
"""The learned forecaster's frame (`lhmp train-forecaster --frame heading`: the observed steps,
the map's velocities and the predicted offsets rotated so that the last observed step points along
+x; the position and the time stay absolute) against today's world frame, chosen on validation
(issue 40 / 35, docs/forecaster.md "frame"). No test split is read (common.tuning refuses one).

Validation, two parts:
  - ATC: the split of experiments/forecaster_tune_density.py (ATC *_train files, persons with
    id % 7 != 0 train, id % 7 == 0 score; the NeMo map of configs/atc/nemo.yaml on the training
    persons). Every model seed 0, 2 threads, configs/atc/lhmp.yaml's grid, --scale-bounds -60 80
    -40 20, today's mixture defaults otherwise (Gaussian, K = 6, the point head); scored with
    configs/atc/forecaster.yaml (k = 20, seed 42, point rule `model`).
  - small recordings, the no-config path: the training persons of the ETH/UCY scenes configs were
    chosen on, students003 and crowds_zara02 (the person split's training side; id % 7 != 0 train, id %
    7 == 0 score), `lhmp train` without a config, `lhmp train-forecaster --map M` without a config
    (seed 0), `lhmp predict` without a config.

The rule, fixed before any of its numbers existed (2026-12-25, 23:50 UTC on 2026-12-24):
  - candidates: the NeMo-map mixture in the world frame (today's default, the baseline) and in
    the heading frame;
  - `heading` becomes `lhmp train-forecaster`'s default for the mixture (setMixtureDefaults, also
    used by Python and `lhmp calibrate`'s step 7) if on ATC (a) its KDE-NLL is at no horizon
    (10-60 s) more than 0.05 nats above the baseline's, (b) the mean over the horizons of its
    minADE20 ratio to the baseline's is at most 1.01, (c) the mean of its point-ADE ratios is at
    most 0.995, and (d) on the small recordings, pooled over their windows, its point ADE at 12 s
    is at most the baseline's; else the world frame stays and `heading` is an option;
  - reported, chosen on nothing: the zero-map mixture in both frames on ATC (the map's share in
    each frame) and the built-in MLP (world) on the small recordings.

Chose (2026-12-25): nothing new; the world frame stays the default and `--frame heading` an
option. The heading frame failed every condition: on ATC its point ADE is 1.043 / 1.120 / 1.181 /
1.179 / 1.149 / 1.138x the world frame's at 10-60 s (mean 1.135), its minADE20 1.200x, its KDE-NLL
0.25-0.85 nats higher; on the small recordings, pooled, 1.872 against 1.728 m at 12 s. The map
matters far more in the heading frame (with / without the map 0.75-0.81x: without it the rotated
steps cannot tell where the routes go) than in the world frame (0.99-1.01x), but the world frame
with the map is better still. The world-frame model was byte for byte the
baseline of experiments/forecaster_tune_modes.py (trained before the field).

    experiments/forecaster_tune_frame.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_frame; LHMP overrides BUILD_DIR's binary). NEMO_MAP: the ATC
validation NeMo map (built into OUT_DIR where not given or missing). BASELINE: a model of today's
defaults on the same persons; the script trains the world-frame model itself and, given BASELINE,
checks that the two are byte for byte the same (the frame option changes nothing by default).
Models and scores already in OUT_DIR are kept. Writes OUT_DIR/choice.json and prints the tables.
"""
import filecmp
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

CFG = "configs/atc/forecaster.yaml"
# name: (train-forecaster arguments, served with the map)
ATC = {"world": (["--frame", "world"], True),
       "heading": (["--frame", "heading"], True),
       "zero_world": (["--zero-map-inputs", "--frame", "world"], False),
       "zero_heading": (["--zero-map-inputs", "--frame", "heading"], False)}
SCENES = ("students003", "crowds_zara02")
SMALL = {"world": ["--frame", "world"], "heading": ["--frame", "heading"],
         "mlp": ["--kind", "mlp"]}


def scores(js, rule="model"):
    hs = common.load_json(js)["horizons"]
    return {"horizons_s": [h["horizon_s"] for h in hs],
            "n": [h["count"] if "count" in h else h.get("n") for h in hs],
            "ade": [h["by_point_prediction"][rule]["ade_mean"] if "by_point_prediction" in h
                    and rule in h["by_point_prediction"] else h["ade_mean"] for h in hs],
            "min_ade": [h.get("ade_min_k") for h in hs],
            "kde_nll": [h.get("kde_nll_mean") for h in hs],
            "kde_coverage_50": [h.get("kde_coverage_50") for h in hs],
            "kde_coverage_90": [h.get("kde_coverage_90") for h in hs]}


def atc_part(lhmp, out):
    train, fit_side, val_side, nemo = common.atc_validation_sides(lhmp, out)
    shared = ["--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20",
              "--threads", "2", "--seed", "0", "--quiet"]
    res = {}
    for name, (args, with_map) in ATC.items():
        model = f"{out}/atc_{name}.lhmpf"
        timing = f"{out}/atc_{name}.train_time.json"
        if not os.path.isfile(model):
            common.write_json(timing, common.timed_run(
                [lhmp, "train-forecaster", *(["--map", nemo] if with_map else []), *args,
                 *fit_side, *shared, "--out", model]))
        js = f"{out}/atc_{name}.json"
        if not os.path.isfile(js):
            common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", model,
                        *(["--map", nemo] if with_map else []), *val_side, "--config", CFG,
                        "--seed", "42", "--threads", "2", "--json", js, "--quiet"])
        res[name] = scores(js)
        res[name]["train_time"] = common.load_json(timing) if os.path.isfile(timing) else None
    base = os.environ.get("BASELINE")
    same = filecmp.cmp(base, f"{out}/atc_world.lhmpf", shallow=False) if base else None
    if base:
        print(f"world-frame model byte for byte {BASE_WORD[same]} BASELINE ({base})")
    return res, same


BASE_WORD = {True: "the same as", False: "NOT the same as"}


def small_part(lhmp, out):
    res = {}
    for scene in SCENES:
        data = common.sgan(common.training_persons(scene, f"{out}/data/{scene}.txt"))
        fit, val = [*data, *common.persons("train")], [*data, *common.persons("test")]
        nemo = f"{out}/{scene}.nemo"
        if not os.path.isfile(nemo):
            common.run([lhmp, "train", *fit, "--out", nemo, "--threads", "2", "--quiet"])
        res[scene] = {}
        for name, args in SMALL.items():
            model = f"{out}/{scene}_{name}.lhmpf"
            if not os.path.isfile(model):
                common.run([lhmp, "train-forecaster", *(["--map", nemo] if name != "mlp" else []),
                            *args, *fit, "--threads", "2", "--seed", "0", "--quiet",
                            "--out", model])
            js = f"{out}/{scene}_{name}.json"
            if not os.path.isfile(js):
                common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", model,
                            *(["--map", nemo] if name != "mlp" else []), *val, "--seed", "42",
                            "--threads", "2", "--json", js, "--quiet"])
            res[scene][name] = scores(js)
    return res


def pooled(res, name, idx):
    """The window-weighted mean point ADE over the scenes at horizon index IDX."""
    num = sum(res[s][name]["ade"][idx] * res[s][name]["n"][idx] for s in SCENES)
    return num / sum(res[s][name]["n"][idx] for s in SCENES)


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_frame", positional=True)
    atc, same = atc_part(lhmp, out)
    small = small_part(lhmp, out)
    hz = atc["world"]["horizons_s"]
    rows = [[f"{name} {label}", *["—" if v is None else f"{v:.3f}" for v in r[key]]]
            for name, r in atc.items()
            for key, label in (("ade", "point ADE"), ("min_ade", "minADE20"),
                               ("kde_nll", "KDE-NLL"), ("kde_coverage_50", "in 50 %"),
                               ("kde_coverage_90", "in 90 %"))]
    print("ATC validation")
    print("\n".join(common.table(["candidate / horizon", *[f"{h:g} s" for h in hz]], rows)))
    shz = small[SCENES[0]]["world"]["horizons_s"]
    rows = [[f"{s} {name}", *[f"{v:.3f}" for v in r["ade"]],
             *[f"{v:.3f}" if v is not None else "—" for v in r["kde_nll"]], str(r["n"])]
            for s in SCENES for name, r in small[s].items()]
    print("small recordings (validation persons of the training sides): point ADE, KDE-NLL, n")
    print("\n".join(common.table(["scene model", *[f"ADE {h:g} s" for h in shz],
                                  *[f"KDE {h:g} s" for h in shz], "n"], rows)))
    b, c = atc["world"], atc["heading"]
    excess = [x - y for x, y in zip(c["kde_nll"], b["kde_nll"])]
    min_ade = common.mean([x / y for x, y in zip(c["min_ade"], b["min_ade"])])
    ade = common.mean([x / y for x, y in zip(c["ade"], b["ade"])])
    last = len(shz) - 1
    small_w, small_h = pooled(small, "world", last), pooled(small, "heading", last)
    small_m = pooled(small, "mlp", last)
    ok = [max(excess) <= 0.05, min_ade <= 1.01, ade <= 0.995, small_h <= small_w]
    print(f"(a) KDE-NLL excess at most {max(excess):+.3f} nats (<= 0.05): {ok[0]}")
    print(f"(b) mean minADE20 ratio {min_ade:.4f} (<= 1.01): {ok[1]}")
    print(f"(c) mean point-ADE ratio {ade:.4f} (<= 0.995): {ok[2]}")
    print(f"(d) small recordings, pooled {shz[last]:g} s point ADE heading {small_h:.3f} vs world "
          f"{small_w:.3f} m (MLP {small_m:.3f}): {ok[3]}")
    for frame in ("world", "heading"):
        r = [x / y for x, y in zip(atc[frame]["ade"], atc["zero_" + frame]["ade"])]
        print(f"the map's share, {frame} frame: point ADE with / without the map "
              + " / ".join(f"{v:.3f}" for v in r))
    chosen = "heading" if all(ok) else "world"
    common.write_json(f"{out}/choice.json", {
        "chosen": chosen, "conditions": ok, "kde_nll_excess": excess,
        "mean_min_ade_ratio": min_ade, "mean_point_ade_ratio": ade,
        "small_pooled_ade_last": {"world": small_w, "heading": small_h, "mlp": small_m},
        "world_model_same_as_baseline": same, "atc": atc, "small": small})
    print(f"chosen: {chosen}")


if __name__ == "__main__":
    main()
