#!/usr/bin/env python3
"""More modes for the next round (issue 40 / 35): does K = 10 lower the 10 s minADE20 and KDE-NLL
that keep configs/atc/lhmp_calibrated.yaml from the issues' ATC goals at 10 s? Validation only,
the split, map and scoring of experiments/forecaster_tune_modes.py (ATC *_train files, id % 7 != 0
train, id % 7 == 0 score; the NeMo validation map; seed 0, 2 threads, configs/atc/lhmp.yaml's
grid, the ATC bounds; today's defaults otherwise), each model scored twice: with
configs/atc/forecaster.yaml (spreads as trained) and with configs/atc/lhmp_calibrated.yaml as it
was then (its spread scale 0.55, no exponent: written into OUT_DIR/x0.55.yaml, since the config's
temperature has changed). No test split is read (common.tuning refuses one).

The rule, fixed before any of its numbers existed (00:25 UTC, 2026-12-25): the admissibility of
experiments/forecaster_tune_modes.py against today's K = 6 (KDE-NLL at no horizon more than 0.05
nats above K = 6's, the mean point-ADE ratio at most 1.01, the mean minADE20 ratio at most 0.97;
spreads as trained). If admissible, K = 10 is recommended as the next round's default; adopting it
means retraining every test model and re-scoring every ATC table and the held-back stand-ins,
which this study does not do (it changes no default). Reported beside it, chosen on nothing: with
spreads x 0.55, the 10 s cells of the issues' goals on these windows against the calibrated
noisy CVM (KDE-NLL 1.5 nats below, minADE20 at most 0.80x, the 90 % region 0.80-0.95), and the
training time.

Chose (2026-12-25): nothing; K = 10 is not admissible, by 0.009 nats: K = 10's KDE-NLL is 0.059
above K = 6's at 10 s (below it from 20 s on, by up to 0.13), its minADE20 0.917x, point ADE
0.998x. With spreads x 0.55 its 10 s cells come closer but stay open: KDE-NLL 1.40 nats below the
calibrated noisy CVM (K = 6: 1.34; goal 1.5), minADE20 0.759x (0.806x; goal 0.80), 90 % region
0.796 (0.784; goal 0.80), and its KDE-NLL is 0.10-0.27 nats lower than K = 6's from 20 s on.
Training 116 s wall, 216 s CPU (K = 6: 73-103 s, 137-143 s). K = 6 stays the default;
experiments/predictor_tune_spread.py (amended) then chose K = 10's model for
configs/atc/lhmp_calibrated.yaml.

    experiments/forecaster_tune_modes_k10.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_modes_k10; LHMP overrides BUILD_DIR's binary). NEMO_MAP: the
validation NeMo map; BASELINE: today's K = 6 validation model (both trained into OUT_DIR where not
given). NOISY: the calibrated noisy CVM's `lhmp predict --json` on the same windows (the
predictor_tune_spread.py run; computed into OUT_DIR where not given). Writes OUT_DIR/choice.json.
"""
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

CONFIGS = {"as_trained": "configs/atc/forecaster.yaml", "x0.55": None}  # None: x0_55_config


def x0_55_config(out):
    """configs/atc/lhmp_calibrated.yaml as this study scored it: spread_scale 0.55, no exponent."""
    path = f"{out}/x0.55.yaml"
    with open(os.path.join(common.ROOT, "configs/atc/lhmp_calibrated.yaml")) as f:
        text = common.set_key(f.read(), "forecaster.spread_scale", 0.55)
    common.atomic_write(path, common.set_key(text, "forecaster.spread_exponent", None))
    return path


def row(js):
    hs = common.load_json(js)["horizons"]
    return {"ade": [h["by_point_prediction"]["model"]["ade_mean"] for h in hs],
            "min_ade": [h["ade_min_k"] for h in hs], "kde_nll": [h["kde_nll_mean"] for h in hs],
            "kde_coverage_50": [h["kde_coverage_50"] for h in hs],
            "kde_coverage_90": [h["kde_coverage_90"] for h in hs],
            "horizons_s": [h["horizon_s"] for h in hs]}


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_modes_k10", positional=True)
    train, fit_side, val_side, nemo = common.atc_validation_sides(lhmp, out)
    shared = ["--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20",
              "--threads", "2", "--seed", "0", "--quiet"]
    base = os.environ.get("BASELINE")
    if base and not os.path.isfile(f"{out}/val_k6.lhmpf"):
        shutil.copyfile(base, f"{out}/val_k6.lhmpf")
    res, times = {}, {}
    for k in (6, 10):
        model = f"{out}/val_k{k}.lhmpf"
        timing = f"{out}/val_k{k}.train_time.json"
        if not os.path.isfile(model):
            common.write_json(timing, common.timed_run(
                [lhmp, "train-forecaster", "--map", nemo, "--modes", str(k), *fit_side, *shared,
                 "--out", model]))
        times[k] = common.load_json(timing) if os.path.isfile(timing) else None
        for name, cfg in CONFIGS.items():
            cfg = cfg or x0_55_config(out)
            js = f"{out}/val_k{k}_{name}.json"
            if not os.path.isfile(js):
                common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", model,
                            "--map", nemo, *val_side, "--config", cfg, "--seed", "42",
                            "--threads", "2", "--json", js, "--quiet"])
            res[f"k{k}_{name}"] = row(js)
    noisy_js = os.environ.get("NOISY") or f"{out}/noisy.json"
    if not os.path.isfile(noisy_js):
        common.run([lhmp, "predict", "--predictor", "cvm", *val_side, "--config",
                    "configs/atc/lhmp_cvm_noisy.yaml", "--seed", "42", "--threads", "2",
                    "--json", noisy_js, "--quiet"])
    nh = common.load_json(noisy_js)["horizons"]
    noisy = {"kde_nll": [h["kde_nll_mean"] for h in nh], "min_ade": [h["ade_min_k"] for h in nh]}
    hz = res["k6_as_trained"]["horizons_s"]
    rows = [[f"{name} {label}", *[f"{v:.3f}" for v in r[key]]] for name, r in res.items()
            for key, label in (("ade", "point ADE"), ("min_ade", "minADE20"),
                               ("kde_nll", "KDE-NLL"), ("kde_coverage_90", "in 90 %"))]
    print("\n".join(common.table(["model / horizon", *[f"{h:g} s" for h in hz]], rows)))
    b, c = res["k6_as_trained"], res["k10_as_trained"]
    excess = [x - y for x, y in zip(c["kde_nll"], b["kde_nll"])]
    ade = common.mean([x / y for x, y in zip(c["ade"], b["ade"])])
    min_ade = common.mean([x / y for x, y in zip(c["min_ade"], b["min_ade"])])
    ok = max(excess) <= 0.05 and ade <= 1.01 and min_ade <= 0.97
    print(f"K = 10 against K = 6: KDE-NLL excess at most {max(excess):+.3f} (<= 0.05), point ADE "
          f"{ade:.4f} (<= 1.01), minADE20 {min_ade:.4f} (<= 0.97): "
          f"{'recommended for the next round' if ok else 'not admissible'}")
    cells = {}
    for k in (6, 10):
        r = res[f"k{k}_x0.55"]
        cells[k] = {"kde_below_noisy_10s": noisy["kde_nll"][0] - r["kde_nll"][0],
                    "min_ade_ratio_10s": r["min_ade"][0] / noisy["min_ade"][0],
                    "in_90_10s": r["kde_coverage_90"][0]}
        print(f"K = {k}, spreads x 0.55, 10 s: KDE-NLL {cells[k]['kde_below_noisy_10s']:.3f} below "
              f"the calibrated noisy CVM (>= 1.5), minADE20 {cells[k]['min_ade_ratio_10s']:.3f}x "
              f"(<= 0.80), 90 % region {cells[k]['in_90_10s']:.3f} (0.80-0.95)")
    for k, t in times.items():
        if t:
            print(f"K = {k} training: {t['wall_s']:.1f} s wall, {t['cpu_s']:.1f} s CPU")
    common.write_json(f"{out}/choice.json", {"recommended": ok, "kde_nll_excess": excess,
                                             "mean_point_ade_ratio": ade,
                                             "mean_min_ade_ratio": min_ade, "cells_10s": cells,
                                             "noisy": noisy, "rows": res, "train_time": times})


if __name__ == "__main__":
    main()
