#!/usr/bin/env python3
"""Eighth round of the no-config sweep: the number of epochs chosen by repeated validation splits.

On the sweep's folds (experiments/nemo_noconfig_sweep.py: the training persons of eight ETH/UCY
scenes, (id + k) % 7 == 0 held out, k = 0, 1, 2; no test person read), the rule's model keeps
the epoch with the lowest NLL on one random tenth of its training persons. On dense scenes that
tenth is noisy (students001: the kept epoch moved between 25 and 86 from one training set to the
next). This candidate replaces the one split by R of them: R trainings with the rule's config and
seeds 1..R (each a different random tenth of the persons validates, and a different start), their
validation curves averaged epoch by epoch, E* = the epoch of the lowest mean; then one training on
all the fold's training persons (`validation_fraction: 0`) for E* epochs, scored on the held-out
fold like the sweep's candidates. Chooses nothing: the candidate lost and the rule stays
(docs/results/nemo.md, "Eighth round"); retired (experiments/archive/README.md). The R seed models are experiments/nemo_noconfig_seeds.py's
(OUT/seeds_<base>/). It runs on the binary's own options, so nothing is built in
before it wins; R + 1 trainings per model.

    experiments/archive/nemo_noconfig_cvepochs.py [--lhmp build/apps/lhmp] [--out out/noconfig_sweep5] [--r 5]

Needs the sweep's OUT/noconfig/<scene>_f<k>.nemo.config.yaml (the rule's config, with averaging
from 2026-12-23 on) and OUT/cliff/; writes OUT/cvepochs_r<R>/ and prints the sweep's row.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
from experiments import common  # noqa: E402
from experiments.nemo_noconfig_seeds import seed_model  # noqa: E402
from experiments.nemo_noconfig_sweep import SCENES, g, side, train_args  # noqa: E402


def run(cmd):
    common.run(cmd, quiet=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lhmp", default=os.environ.get("LHMP", "build/apps/lhmp"))
    ap.add_argument("--out", default="out/noconfig_sweep5")
    ap.add_argument("--base", default="ema099", help="candidate whose configs are the rule's")
    ap.add_argument("--r", type=int, default=5)
    ap.add_argument("--folds", type=int, default=3)
    ap.add_argument("--threads", default="2")
    a = ap.parse_args()
    common.tuning()
    od = os.path.join(a.out, f"cvepochs_r{a.r}")
    os.makedirs(od, exist_ok=True)
    res, cliff = {}, {}
    for s in SCENES:
        per, cl = [], []
        for k in range(a.folds):
            d = train_args(a.out, s, k)
            cfg = common.read_yaml(os.path.join(a.out, a.base, f"{s}_f{k}.yaml"))
            # The R seed models are those of experiments/nemo_noconfig_seeds.py (trained once).
            curves = []
            for seed in range(1, a.r + 1):
                m = seed_model(a.lhmp, a.out, a.base, s, k, seed, a.threads)
                log = json.load(open(m + ".nemo.log.json"))
                curves.append([e["validation_nll"] for e in log["epochs"]])
            n_ep = min(len(c) for c in curves)
            mean = [sum(c[i] for c in curves) / len(curves) for i in range(n_ep)]
            e_star = min(range(n_ep), key=lambda i: mean[i]) + 1
            m = os.path.join(od, f"{s}_f{k}_final")
            if not os.path.exists(m + ".json"):
                c = json.loads(json.dumps(cfg))
                c["training"]["validation_fraction"] = 0.0
                c["training"]["epochs"] = e_star
                common.write_yaml(m + ".yaml", c, g)
                run([a.lhmp, "train", "--quiet", *d, *side("train"), "--config", m + ".yaml",
                     "--out", m + ".nemo", "--threads", a.threads])
                run([a.lhmp, "eval-nll", "--quiet", "--map", m + ".nemo", *d, *side("test"),
                     "--json", m + ".json"])
            per.append((json.load(open(m + ".json"))["nll_mean"], e_star))
            cl.append(json.load(open(os.path.join(a.out, "cliff", f"{s}_f{k}.json")))["nll_mean"])
        res[s] = (sum(p[0] for p in per) / len(per), [p[1] for p in per])
        cliff[s] = sum(cl) / len(cl)
        print(f"{s}: {res[s][0]:.3f} (E* {res[s][1]}; CLiFF {cliff[s]:.3f})", flush=True)
    mean = sum(v[0] for v in res.values()) / len(SCENES)
    wins = sum(res[s][0] <= cliff[s] for s in SCENES)
    print(f"{'cvepochs_r' + str(a.r):22s} val {mean:.3f}  " +
          "  ".join(f"{res[s][0]:.3f}" for s in SCENES) + f"  (<= CLiFF on {wins})")
    with open(os.path.join(od, "summary.json"), "w") as f:
        json.dump({"mean": mean, "scenes": res, "cliff": cliff}, f, indent=1)


if __name__ == "__main__":
    main()
