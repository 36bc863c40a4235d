#!/usr/bin/env python3
"""The sampler's spread of futures on ATC, second round (issue #35 item 2): a persistent mode per
rollout, a speed random walk and importance resampling, each on top of configs/atc/lhmp.yaml as
it was after the first round, on validation persons of the ATC *training* recordings.

Validation persons: ids divisible by 7 of the *_train files (common.VALIDATION_MODULUS, the rule
of `lhmp calibrate`), one window per trajectory, free space, no --context-data, k = 20. The NeMo
map is trained by configs/atc/nemo.yaml on the other persons of the same files (NEMO, trained if
missing: `lhmp train --persons train --person-modulus 7`), so no validation person is in it and no
test file is read. Baselines on the same windows: --predictor cvm with configs/atc/lhmp.yaml (the
deterministic constant velocity) and with configs/atc/lhmp_cvm_noisy.yaml (the noisy one).
Objective: `lhmp calibrate`'s J = mean over 10..60 s of ADE / ADE(deterministic cvm) + minADE /
minADE(noisy cvm) + 0.1 x (KDE-NLL - KDE-NLL(noisy cvm)), the mean over seeds 42, 1 and 2.

Chose predictor.resample_factor 2 with predictor.resample_temperature 0.5 in configs/atc/lhmp.yaml
(the lowest mean J of the variants below; a factor above 2 was not eligible, since it would break
lhmp predict's 10 s budget on the ATC split); component_draw persistent and the speed random walk
lost and stay off.

Usage:
  experiments/predictor_tune_sampler.py
  LHMP=build/apps/lhmp OUT=out/predictor_tune_sampler NEMO=PATH.nemo \
    experiments/predictor_tune_sampler.py
Writes OUT/sampler.json (every run's J and scores) and OUT/sampler.md (the table).
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

common.tuning()
LHMP, OUT = common.entry("out/predictor_tune_sampler")
NEMO = common.env("NEMO", os.path.join(OUT, "nemo_val.nemo"))
SEEDS = ["42", "1", "2"]
TRAIN = common.atc_files("train")
VAL = common.persons("test", common.VALIDATION_MODULUS)
# The first round's config: the shipped one with the second round's keys off.
FIRST = {"predictor.resample_factor": None, "predictor.resample_temperature": None}
VARIANTS = [
    ("first round", {}),
    ("persistent", {"predictor.component_draw": "persistent"}),
    ("speed noise 0.03", {"predictor.speed_noise_mps_per_sqrt_s": 0.03}),
    ("speed noise 0.06, start 0.18", {"predictor.speed_noise_mps_per_sqrt_s": 0.06,
                                      "predictor.start_speed_sigma_mps": 0.18}),
] + [(f"resample 2, temperature {t:g}", {"predictor.resample_factor": 2,
                                         "predictor.resample_temperature": t})
     for t in (0.1, 0.3, 0.5, 1.0)]


def config(name, keys):
    with open(os.path.join(common.ROOT, "configs/atc/lhmp.yaml")) as f:
        text = f.read()
    for k, v in {**FIRST, **keys}.items():
        text = common.set_key(text, k, v)
    path = os.path.join(OUT, "runs", name + ".yaml")
    common.atomic_write(path, text)
    return path


def predict(name, cfg, seed, extra):
    return common.cached_predict(LHMP, os.path.join(OUT, "runs", f"{name}_s{seed}.json"),
                                 [*extra, "--data", *TRAIN, *VAL, "--config", cfg, "--seed", seed])


def main():
    os.makedirs(os.path.join(OUT, "runs"), exist_ok=True)
    if not os.path.exists(NEMO):
        common.run([LHMP, "train", "--config", "configs/atc/nemo.yaml", "--data", *TRAIN,
                    "--persons", "train", "--person-modulus", str(common.VALIDATION_MODULUS),
                    "--out", NEMO])
    cvm = predict("cvm", "configs/atc/lhmp.yaml", "42", ["--predictor", "cvm"])
    noisy = predict("noisy", "configs/atc/lhmp_cvm_noisy.yaml", "42", ["--predictor", "cvm"])
    results = []
    for label, keys in VARIANTS:
        name = label.replace(" ", "_").replace(",", "")
        cfg = config(name, keys)
        runs = [predict(name, cfg, s, ["--map", NEMO]) for s in SEEDS]
        results.append({"variant": label, "keys": keys,
                        "J": common.mean([common.calibrate_j(h, cvm, noisy) for h in runs]),
                        "kde_nll": common.mean([common.mean([x["kde_nll_mean"] for x in h])
                                                for h in runs]),
                        "coverage_50": [common.mean([h[i]["kde_coverage_50"] for h in runs])
                                        for i in range(len(runs[0]))]})
    common.write_json(os.path.join(OUT, "sampler.json"), results)
    rows = [[r["variant"], f"{r['J']:.4f}", f"{r['kde_nll']:.3f}",
             " / ".join(f"{c:.2f}" for c in r["coverage_50"])] for r in results]
    best = min(results, key=lambda r: r["J"])
    common.atomic_write(os.path.join(OUT, "sampler.md"),
                        "\n".join(common.table(["variant", "J (3 seeds)", "mean KDE-NLL",
                                                "in 50 % (10..60 s)"], rows)) +
                        f"\n\nlowest J: {best['variant']}\n")
    print(f"{common.prog()}: lowest J {best['J']:.4f}: {best['variant']}")


if __name__ == "__main__":
    main()
