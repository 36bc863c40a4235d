#!/usr/bin/env python3
"""A pool of the sampler's and the learned forecaster's rollouts on ATC (issue #35 item 2, issue
#40): `predictor.type: pool` serves k = 20 rollouts, round(s k) of them independent draws of the
map-conditioned forecaster and the rest the sampler's of configs/atc/lhmp.yaml, both on the same
NeMo map: a mixture of the two distributions with weights s and 1 - s.

Validation persons only: ids divisible by 7 of the *_train files (common.VALIDATION_MODULUS, the
rule of `lhmp calibrate`), one window per trajectory, free space, no --context-data, k = 20. The
NeMo map (NEMO) is configs/atc/nemo.yaml trained on the other persons of the same files, the
forecaster (FORECASTER) `lhmp train-forecaster` with its defaults on those persons with that map
(features in-sample, as the shipped ATC model's), both trained if missing; no test file is read.
Baselines on the same windows: --predictor cvm with configs/atc/lhmp.yaml and with
configs/atc/lhmp_cvm_noisy.yaml. Objective: `lhmp calibrate`'s J = mean over 10..60 s of
ADE / ADE(deterministic cvm) + minADE / minADE(noisy cvm) + 0.1 x (KDE-NLL - KDE-NLL(noisy cvm)),
the mean over seeds 42, 1 and 2.

Candidates: the sampler alone (s = 0), the forecaster alone (s = 1), and pools at s = 0.25, 0.5,
0.75, each with the forecaster's point prediction (forecaster.pool_point: model) and with the
geometric median of the pooled rollouts (pool_point: rollouts).

Chose configs/atc/lhmp_pool.yaml's forecaster.pool_share 0.25 and forecaster.pool_point model:
the lowest mean J (0.922; the sampler alone 1.144, the forecaster alone 1.147, share 0.5 0.942,
0.75 1.003, the pooled geometric median 1.09-1.24). Rerun with the forecaster of K = 6 modes, the
default since 2026-12-24 (evening): share 0.25 with the forecaster's point again, J 0.901 (0.5:
0.906; 0.75: 0.933; the forecaster alone 1.009; the sampler alone 1.144).

Usage:
  experiments/predictor_tune_pool.py
  LHMP=build/apps/lhmp OUT=out/predictor_tune_pool NEMO=PATH.nemo FORECASTER=PATH.lhmpf \
    experiments/predictor_tune_pool.py
Writes OUT/pool.json (every run's J and scores) and OUT/pool.md (the table).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

common.tuning()
LHMP, OUT = common.entry("out/predictor_tune_pool")
NEMO = common.env("NEMO", os.path.join(OUT, "nemo_val.nemo"))
FORECASTER = common.env("FORECASTER", os.path.join(OUT, "forecaster_val.lhmpf"))
SEEDS = ["42", "1", "2"]
TRAIN = common.atc_files("train")
FIT = common.persons("train", common.VALIDATION_MODULUS)
VAL = common.persons("test", common.VALIDATION_MODULUS)
SHARES = [0.25, 0.5, 0.75]
POINTS = ["model", "rollouts"]


def config(name, type_, share=None, point=None):
    with open(os.path.join(common.ROOT, "configs/atc/lhmp.yaml")) as f:
        text = f.read()
    text = common.set_key(text, "predictor.type", type_)
    text = text.rstrip("\n") + "\nforecaster:\n  model: " + os.path.abspath(FORECASTER) + "\n"
    if share is not None:
        text += f"  pool_share: {share}\n  pool_point: {point}\n"
    path = os.path.join(OUT, "runs", name + ".yaml")
    common.atomic_write(path, text)
    return path


def predict(name, cfg, seed, extra):
    return common.cached_predict(LHMP, os.path.join(OUT, "runs", f"{name}_s{seed}.json"),
                                 [*extra, "--data", *TRAIN, *VAL, "--config", cfg, "--seed", seed])


def main():
    os.makedirs(os.path.join(OUT, "runs"), exist_ok=True)
    common.atc_pool_models(LHMP, TRAIN, FIT, NEMO, FORECASTER)
    cvm = predict("cvm", "configs/atc/lhmp.yaml", "42", ["--predictor", "cvm"])
    noisy = predict("noisy", "configs/atc/lhmp_cvm_noisy.yaml", "42", ["--predictor", "cvm"])
    variants = [("sampler alone", config("sampler", "mod")),
                ("forecaster alone", config("forecaster", "forecaster"))]
    variants += [(f"pool {s:g}, point {p}", config(f"pool_{s:g}_{p}", "pool", s, p))
                 for s in SHARES for p in POINTS]
    results = []
    for label, cfg in variants:
        name = os.path.splitext(os.path.basename(cfg))[0]
        runs = [predict(name, cfg, s, ["--map", NEMO]) for s in SEEDS]
        per_h = [{k: common.mean([h[i][k] for h in runs])
                  for k in ("ade_mean", "ade_min_k", "kde_nll_mean", "kde_coverage_50",
                            "kde_coverage_90")} for i in range(len(runs[0]))]
        results.append({"variant": label, "config": cfg,
                        "J": common.mean([common.calibrate_j(h, cvm, noisy) for h in runs]),
                        "horizons": per_h})
    common.write_json(os.path.join(OUT, "pool.json"),
                      {"cvm": cvm, "noisy": noisy, "results": results})
    rows = [[r["variant"], f"{r['J']:.4f}",
             " / ".join(f"{x['kde_nll_mean'] - n['kde_nll_mean']:+.2f}"
                        for x, n in zip(r["horizons"], noisy)),
             " / ".join(f"{x['ade_min_k'] / n['ade_min_k']:.2f}"
                        for x, n in zip(r["horizons"], noisy)),
             " / ".join(f"{x['ade_mean'] / c['ade_mean']:.3f}"
                        for x, c in zip(r["horizons"], cvm)),
             " / ".join(f"{x['kde_coverage_50']:.2f}" for x in r["horizons"])]
            for r in results]
    best = min(results, key=lambda r: r["J"])
    common.atomic_write(os.path.join(OUT, "pool.md"),
                        "\n".join(common.table(
                            ["variant", "J (3 seeds)", "KDE-NLL - noisy CVM (10..60 s)",
                             "minADE / noisy CVM", "ADE / CVM", "in 50 %"], rows)) +
                        f"\n\nlowest J: {best['variant']}\n")
    print(f"{common.prog()}: lowest J {best['J']:.4f}: {best['variant']}")


if __name__ == "__main__":
    main()
