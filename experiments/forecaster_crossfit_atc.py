#!/usr/bin/env python3
"""Do in-sample NeMo features matter on ATC? (issue 40, "No leak through the map": cross-fit, or
show by a measured comparison that it does not matter.) The NeMo map that serves the ATC mixture
was trained on the same persons whose windows train the forecaster, so on those windows its
answers are in-sample. With CLiFF-maps this was measured on the test split (the in-sample and the
cross-fitted mixture within 1-4 %, p >= 0.08 either way; docs/history/forecaster.md); with NeMo,
whose fit of its training persons is closer, never: no NeMo fold maps had been trained. This runs
that comparison on validation persons only. No test split is read (common.tuning refuses one).

Validation: the schedule study's ATC side (experiments/forecaster_tune_schedule.py, its folder
and models): the ATC *_train files, persons with id % 7 != 0 fit, id % 7 == 0 scored; the NeMo
validation map of configs/atc/nemo.yaml on the fit persons serves every model; configs/atc/lhmp.yaml's
grid and the ATC bounds, today's defaults, seeds 0 and 1, scored with configs/atc/forecaster.yaml
(seed 42). In-sample: that study's `s0` models (`--map` only). Cross-fitted (`xfit`): the same
training with `--fold-maps A B`, A and B trained by configs/atc/nemo.yaml on the fit persons
without the even ids and without the odd ids (the fit persons' rows written to OUT_DIR/atc_fit/,
then `--persons train|test --person-modulus 2`, the --fold-maps contract).

Chooses nothing: a measurement. The reading, fixed before any of its numbers existed (06:22 UTC,
2026-12-25): with r the cross-fitted / in-sample point-ADE ratios (means of seeds 0 and 1) at
10-60 s, "cross-fitting helps" if the mean of r is at most 0.98 and the KDE-NLL is at no horizon
more than 0.05 nats worse; "in-sample features hurt nothing measurable" if every r is within
[0.98, 1.02]; else "mixed". Either way the shipped models stay as they are this round: adopting
cross-fitted NeMo features for the ATC models would retrain them and their calibrated spreads,
chosen on validation again, with the test split scored once after.

Measured (2026-12-25): "mixed" by the reading above, and on the side of in-sample: cross-fitted
features are nowhere better. Point ADE 1.216 / 2.201 / 3.066 / 4.361 / 5.736 / 7.114 m against
1.211 / 2.179 / 3.015 / 4.268 / 5.637 / 6.990 at 10-60 s (ratios 1.004 / 1.010 / 1.017 / 1.022 /
1.018 / 1.018, mean 1.015; seed 0 0.998-1.010, seed 1 1.006-1.038), KDE-NLL 0.06-0.13 nats worse,
minADE20 0.996-1.016x. On ATC the in-sample NeMo features do not put the forecaster behind; the
fold maps, each trained on half the fit persons, answer the training windows less well than the
served map answers the validation windows.

    experiments/forecaster_crossfit_atc.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_schedule; LHMP overrides BUILD_DIR's binary; NEMO_MAP the ATC
validation map). Writes OUT_DIR/crossfit_atc.json.
"""
import gzip
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.forecaster_tune_schedule import (SEEDS, print_atc, seed_mean,  # noqa: E402
                                                  train_and_score)


def fit_files(train, out):
    """The rows of the fit persons (not validation persons: id % 7 != 0) of every TRAIN file, as
    OUT/atc_fit/NAME (written once, atomically)."""
    files = []
    for src in train:
        dst = f"{out}/atc_fit/{os.path.basename(src)}"
        if not os.path.isfile(dst):
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            with gzip.open(src, "rt") as f:
                rows = [r for r in f if r.strip()
                        and int(float(r.split(",")[1])) % common.VALIDATION_MODULUS != 0]
            with gzip.open(dst + ".tmp", "wt") as g:
                g.writelines(rows)
            os.replace(dst + ".tmp", dst)
        files.append(dst)
    return files


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_schedule", positional=True)
    train, fit_side, val_side, nemo = common.atc_validation_sides(lhmp, out)
    fit = fit_files(train, out)
    folds = []
    for name, side in (("even", "train"), ("odd", "test")):  # without the even / the odd ids
        m = f"{out}/nemo_fit_{name}.nemo"
        if not os.path.isfile(m):
            common.run([lhmp, "train", "--config", "configs/atc/nemo.yaml", "--data", *fit,
                        "--persons", side, "--person-modulus", "2", "--out", m, "--threads", "2",
                        "--quiet"])
        folds.append(m)
    shared = ["--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20"]
    atc = {}
    for cand, extra in (("s0", []), ("xfit", ["--fold-maps", *folds])):
        for seed in SEEDS:
            atc[f"{cand}_seed{seed}"] = train_and_score(
                lhmp, out, f"atc_{cand}_seed{seed}", ["--map", nemo, *extra, *fit_side, *shared],
                ["--map", nemo, *val_side, "--config", "configs/atc/forecaster.yaml"], seed)
    hz = print_atc(atc, {"s0": [], "xfit": []})
    r = [x / y for x, y in zip(seed_mean(atc, "xfit", "ade"), seed_mean(atc, "s0", "ade"))]
    dk = [x - y for x, y in zip(seed_mean(atc, "xfit", "kde_nll"), seed_mean(atc, "s0", "kde_nll"))]
    per_seed = {s: [x / y for x, y in zip(atc[f"xfit_seed{s}"]["ade"], atc[f"s0_seed{s}"]["ade"])]
                for s in SEEDS}
    if common.mean(r) <= 0.98 and max(dk) <= 0.05:
        reading = "cross-fitting helps"
    elif all(0.98 <= v <= 1.02 for v in r):
        reading = "in-sample features hurt nothing measurable"
    else:
        reading = "mixed"
    print("cross-fitted / in-sample point ADE (seed means): " + " / ".join(f"{v:.4f}" for v in r)
          + f" (mean {common.mean(r):.4f}); per seed " + "; ".join(
              f"{s}: " + " / ".join(f"{v:.4f}" for v in per_seed[s]) for s in SEEDS)
          + "; KDE-NLL difference " + " / ".join(f"{v:+.3f}" for v in dk))
    print(f"reading: {reading}")
    common.write_json(f"{out}/crossfit_atc.json", {
        "reading": reading, "ratios": r, "kde_nll_difference": dk, "per_seed_ratios": per_seed,
        "atc": atc, "fold_maps": folds, "horizons_s": hz})


if __name__ == "__main__":
    main()
