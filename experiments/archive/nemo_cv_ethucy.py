#!/usr/bin/env python3
"""Seven-fold person cross-validation of the NeMo training length on the ETH/UCY scenes.

Per scene the training persons of the person split (id % 10 != 0; the test persons are never
read) are split into seven folds by id % 7 (the fold files of experiments/predictor_cv_ethucy.py). For
each fold and each candidate number of epochs E, `lhmp train --config configs/ethucy/nemo_<scene>.yaml
--epochs E` runs on the other six folds (its own validation split, 10 % of those persons, picks the
best epoch as always) and `lhmp eval-nll` scores the held-out fold. Per scene and E the printed
NLL is the mean over all seven folds' samples, so every training person is validated once; the
whole procedure (train E epochs, keep the best validation epoch) is what is scored.
Chooses nothing: the configs kept their epochs then (docs/results/nemo.md, "Seven-fold check of
the training length"); retired (experiments/archive/README.md).

Usage:
  experiments/archive/nemo_cv_ethucy.py [E ...]          (default 100 300 500; about 25 min on 2 cores)
  env: LHMP (default build/apps/lhmp), OUT (default out/nemo_cv_ethucy), LHMP_DATA_DIR
Writes OUT/summary.json and prints a table.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
from experiments import common  # noqa: E402
from experiments import predictor_cv_ethucy as folds  # noqa: E402

ROOT = common.ROOT
OUT = os.environ.get("OUT", os.path.join(ROOT, "out/nemo_cv_ethucy"))
LHMP = common.lhmp_binary()
folds.O = OUT  # the fold files go under OUT/data


def run(cmd):
    common.run(cmd, quiet=True)


def score(scene, r, epochs):
    data = folds.fold_data(scene, r)
    m = os.path.join(OUT, f"nemo_{scene}_r{r}_e{epochs}.nemo")
    js = m + ".json"
    if not os.path.exists(js):
        run([LHMP, "train", "--quiet", "--config",
             os.path.join(ROOT, f"configs/ethucy/nemo_{scene}.yaml"), "--data", data,
             "--data-format", "sgan", "--persons", "train", "--person-modulus", "7",
             "--epochs", str(epochs), "--out", m, "--resume"])
        run([LHMP, "eval-nll", "--quiet", "--map", m, "--data", data, "--data-format", "sgan",
             "--persons", "test", "--person-modulus", "7", "--json", js])
    with open(js) as f:
        j = json.load(f)
    with open(m + ".log.json") as f:
        best = json.load(f).get("best_epoch")
    return j["n"], j["nll_mean"], best


def main():
    common.tuning()
    epochs = [int(e) for e in sys.argv[1:]] or [100, 300, 500]
    os.makedirs(OUT, exist_ok=True)
    summary = {}
    for s in folds.S:
        for e in epochs:
            rows = [score(s, r, e) for r in range(7)]
            n = sum(x[0] for x in rows)
            nll = sum(x[0] * x[1] for x in rows) / n
            summary.setdefault(s, {})[str(e)] = {
                "n": n, "nll": nll, "folds": [x[1] for x in rows], "best_epochs": [x[2] for x in rows]}
            print(f"{s} E={e}: {nll:.4f} (n {n}; best epochs {[x[2] for x in rows]})", flush=True)
    with open(os.path.join(OUT, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print("| scene | " + " | ".join(f"E = {e}" for e in epochs) + " |")
    print("|---|" + "---|" * len(epochs))
    for s in folds.S:
        print(f"| {s} | " + " | ".join(f"{summary[s][str(e)]['nll']:.3f}" for e in epochs) + " |")


if __name__ == "__main__":
    main()
