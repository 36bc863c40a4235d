#!/usr/bin/env python3
"""Sweep of the no-config NeMo rule (`lhmp train` without --config) on validation persons.

Chooses how the derived config should scale with the data (docs/results/nemo.md, "Training and
building without a config"). Only the training persons of each ETH/UCY scene are read (ids not
divisible by 10; the test persons are dropped here and never scored). Of those, three folds hold
out the persons with (id + k) % 7 == 0, k = 0, 1, 2, as validation persons; the model (and a
no-config CLiFF-map for comparison) is trained on the other training persons and scored on them.

Candidate "noconfig" is the binary's own no-config rule; every other candidate takes the config
that rule derived for the same data (OUT/noconfig/<scene>_f<k>.nemo.config.yaml) and changes a few
keys, so a sweep run on an old binary measures the proposed rules before any of them is built in.
A tuning entry (common.tuning()): no test person is read; experiments/nemo_noconfig.py scores the
rule once on the test persons of the three held-back scenes.

Chose, round by round (the candidates below, in their rounds), the no-config rule of short
(static) recordings built into nemo::autoConfig (mod/nemo/src/AutoConfig.cpp; docs/nemo.md,
"Training without a config"): weight_decay 8000 / samples within [1, 3], patience 0 and
ema_decay 0.99, each by the rule: the lowest mean validation NLL over the eight scenes, built in
when it beats the rule of that time (its ensemble size: experiments/nemo_noconfig_seeds.py).

    experiments/nemo_noconfig_sweep.py [--lhmp build/apps/lhmp] [--out results/nemo_noconfig_sweep]
                                   [--only NAME ...] [--folds 3] [--threads 2]

Writes OUT/data/, OUT/cliff/, OUT/<candidate>/<scene>_f<k>.{yaml,nemo,json} and
OUT/summary.{json,md} (the mean validation NLL over the eight scenes, each scene the mean of its
folds, against the CLiFF-maps' on the same persons).
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

SCENES = common.SCENES + common.HELD_SCENES
MODULUS = common.VALIDATION_MODULUS


def g(x):
    """The sweep's number format in written configs (a config's bounds as %g)."""
    return f"{x:g}"


def grid_for(cfg, n, samples_per_cell, min_cell=0.5):
    """The no-config grid rule with another samples-per-cell target (AutoConfig.cpp)."""
    x0, x1, y0, y1 = cfg["normalization"]["bounds"]
    w, h = x1 - x0, y1 - y0
    cell = max(min_cell, math.sqrt(w * h * samples_per_cell / n))

    def cells(length):
        return min(64, max(8, int(math.floor(length / cell + 0.5)) + 1))
    return {"network__grid_width": cells(w), "network__grid_height": cells(h)}


# name -> function (derived config, training sample count) -> overrides "section__key".
CANDIDATES = {
    "noconfig": None,
    "patience0": lambda c, n: {"training__patience": 0},
    "patience50": lambda c, n: {"training__patience": 50},
    "wd1": lambda c, n: {"training__weight_decay": 1.0},
    "smooth1": lambda c, n: {"training__grid_smoothness": 1.0},
    "lr3e4": lambda c, n: {"training__learning_rate": 3e-4},
    "lr3e4_e300": lambda c, n: {"training__learning_rate": 3e-4, "training__epochs": 300,
                                "training__patience": 40},
    "batch1024": lambda c, n: {"training__batch_size": 1024},
    "batch1024_lr3e3": lambda c, n: {"training__batch_size": 1024,
                                     "training__learning_rate": 3e-3},
    "ema099": lambda c, n: {"training__ema_decay": 0.99},
    "ema0999": lambda c, n: {"training__ema_decay": 0.999},
    "cosine": lambda c, n: {"training__lr_schedule": "cosine", "training__patience": 0},
    "spc50": lambda c, n: grid_for(c, n, 50),
    "spc100": lambda c, n: grid_for(c, n, 100),
    "feat8": lambda c, n: {"network__grid_features": 8},
    "j1": lambda c, n: {"network__components": 1},
    "j5": lambda c, n: {"network__components": 5},
    "drop03": lambda c, n: {"network__dropout": 0.3},
    # Second round, around the first round's best (weight_decay 1).
    "wd03": lambda c, n: {"training__weight_decay": 0.3},
    "wd3": lambda c, n: {"training__weight_decay": 3.0},
    "wd10": lambda c, n: {"training__weight_decay": 10.0},
    "wd1_patience0": lambda c, n: {"training__weight_decay": 1.0, "training__patience": 0},
    "wd3_patience0": lambda c, n: {"training__weight_decay": 3.0, "training__patience": 0},
    "wd03_feat8": lambda c, n: {"training__weight_decay": 0.3, "network__grid_features": 8},
    "wd1_feat8": lambda c, n: {"training__weight_decay": 1.0, "network__grid_features": 8},
    "wd3_feat8": lambda c, n: {"training__weight_decay": 3.0, "network__grid_features": 8},
    # Third round: no early stopping with weight_decay 1 (the second round's best), and around it.
    "wd2_patience0": lambda c, n: {"training__weight_decay": 2.0, "training__patience": 0},
    "wd1_patience0_feat8": lambda c, n: {"training__weight_decay": 1.0, "training__patience": 0,
                                         "network__grid_features": 8},
    "wd1_patience0_spc50": lambda c, n: {"training__weight_decay": 1.0, "training__patience": 0,
                                         **grid_for(c, n, 50)},
    # Fourth round: weight decay falling with the sample count n (the optimum of the 32-feature
    # runs fell from 3 on the smallest scenes to 1 on the densest), 8000 / n clamped to [1, 3].
    "wd3_patience0_feat8": lambda c, n: {"training__weight_decay": 3.0, "training__patience": 0,
                                         "network__grid_features": 8},
    "wdn_patience0": lambda c, n: {"training__weight_decay": min(3.0, max(1.0, 8000.0 / n)),
                                   "training__patience": 0},
    "wdn_patience0_feat8": lambda c, n: {"training__weight_decay":
                                         min(3.0, max(1.0, 8000.0 / n)),
                                         "training__patience": 0, "network__grid_features": 8},
    # Fifth round (2026-12-23), on the fourth round's rule (now "noconfig"): the whole-sample
    # dropout it kept from the published ETH/UCY variant, off or lower, and with more decay.
    "drop0": lambda c, n: {"network__dropout": 0.0},
    "drop02": lambda c, n: {"network__dropout": 0.2},
    "drop0_noln": lambda c, n: {"network__dropout": 0.0, "network__layer_norm": False},
    "drop0_wd2n": lambda c, n: {"network__dropout": 0.0,
                                "training__weight_decay": min(6.0, max(2.0, 16000.0 / n))},
    # Sixth round (2026-12-23, the per-scene third round's winner and parameter averaging): 300
    # epochs, and an exponential moving average of the weights.
    "e300": lambda c, n: {"training__epochs": 300},
    "ema099": lambda c, n: {"training__ema_decay": 0.99},
    # Seventh round (on the sixth round's choice, averaging with 0.99): how the kept epoch is
    # chosen. A fifth of the persons validate instead of a tenth, or none (then the epoch of the
    # lowest training NLL is kept, in practice one of the last).
    "ema099_vf02": lambda c, n: {"training__ema_decay": 0.99, "training__validation_fraction": 0.2},
    "ema099_vf0": lambda c, n: {"training__ema_decay": 0.99, "training__validation_fraction": 0.0},
    # Ninth round: the averaging constant, tried at one value in the sixth round, on both sides.
    "ema098": lambda c, n: {"training__ema_decay": 0.98},
    "ema0995": lambda c, n: {"training__ema_decay": 0.995},
    "ema0999p0": lambda c, n: {"training__ema_decay": 0.999},
}


def fold_data(out, scene, k):
    """OUT/data/<scene>_f<k>.txt: the training persons (id % 10 != 0), ids shifted by k."""
    return common.training_persons(scene, os.path.join(out, "data", f"{scene}_f{k}.txt"), k)


def side(s):
    return common.persons(s, MODULUS)


def train_args(out, scene, k):
    return common.sgan(fold_data(out, scene, k))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lhmp", default=os.environ.get("LHMP", "build/apps/lhmp"))
    ap.add_argument("--out", default="results/nemo_noconfig_sweep")
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--folds", type=int, default=3)
    ap.add_argument("--threads", default="2")
    a = ap.parse_args()
    common.tuning()
    names = a.only or list(CANDIDATES)
    if "noconfig" not in names:
        names = ["noconfig"] + names
    folds = range(a.folds)
    run = lambda cmd: common.run(cmd, quiet=True)  # noqa: E731

    # The no-config CLiFF-map on the same training / validation persons.
    cliff = {}
    os.makedirs(os.path.join(a.out, "cliff"), exist_ok=True)
    for s in SCENES:
        v = []
        for k in folds:
            d = train_args(a.out, s, k)
            m = os.path.join(a.out, "cliff", f"{s}_f{k}")
            if not os.path.exists(m + ".json"):
                run([a.lhmp, "build", "--quiet", "--type", "cliff", *d, *side("train"), "--out",
                     m + ".lhmp"])
                run([a.lhmp, "eval-nll", "--quiet", "--map", m + ".lhmp", *d, *side("test"),
                     "--json", m + ".json"])
            v.append(json.load(open(m + ".json"))["nll_mean"])
        cliff[s] = sum(v) / len(v)
    cliff_mean = sum(cliff.values()) / len(SCENES)
    print(f"{'cliff':22s} val {cliff_mean:.3f}  " +
          "  ".join(f"{cliff[s]:.3f}" for s in SCENES), flush=True)

    rows = {}
    for name in names:
        od = os.path.join(a.out, name)
        os.makedirs(od, exist_ok=True)
        rows[name] = {}
        for s in SCENES:
            per = []
            for k in folds:
                d = train_args(a.out, s, k)
                m = os.path.join(od, f"{s}_f{k}")
                if not os.path.exists(m + ".json"):
                    cmd = [a.lhmp, "train", "--quiet", *d, *side("train"), "--out", m + ".nemo",
                           "--threads", a.threads, "--resume"]
                    if CANDIDATES[name] is not None:
                        base = os.path.join(a.out, "noconfig", f"{s}_f{k}.nemo")
                        cfg = common.read_yaml(base + ".config.yaml")
                        log = json.load(open(base + ".log.json"))
                        n = log["train_samples"] + log["validation_samples"]
                        for key, v in CANDIDATES[name](cfg, n).items():
                            sec, kk = key.split("__")
                            cfg[sec][kk] = v
                        common.write_yaml(m + ".yaml", cfg, g)
                        cmd += ["--config", m + ".yaml"]
                    run(cmd)
                    run([a.lhmp, "eval-nll", "--quiet", "--map", m + ".nemo", *d, *side("test"),
                         "--json", m + ".json"])
                log = json.load(open(m + ".nemo.log.json"))
                ev = json.load(open(m + ".json"))
                per.append({"validation": ev["nll_mean"], "n": ev["n"],
                            "internal_validation": log["best_validation_nll"],
                            "best_epoch": log["best_epoch"], "epochs": log["epochs_completed"]})
            rows[name][s] = {
                "validation": sum(p["validation"] for p in per) / len(per),
                "best_epoch": sum(p["best_epoch"] for p in per) / len(per),
                "epochs": sum(p["epochs"] for p in per) / len(per), "folds": per}
        v = [rows[name][s]["validation"] for s in SCENES]
        rows[name]["_mean"] = sum(v) / len(v)
        rows[name]["_wins"] = sum(rows[name][s]["validation"] <= cliff[s] for s in SCENES)
        print(f"{name:22s} val {rows[name]['_mean']:.3f}  " +
              "  ".join(f"{rows[name][s]['validation']:.3f}" for s in SCENES) +
              f"  (<= CLiFF on {rows[name]['_wins']})", flush=True)

    best = min(rows, key=lambda n: rows[n]["_mean"])
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump({"chosen_by_validation": best, "cliff": cliff, "rows": rows}, f, indent=1)
    with open(os.path.join(a.out, "summary.md"), "w") as f:
        f.write("| candidate | mean validation | scenes <= CLiFF | " +
                " | ".join(f"{s} (best epoch)" for s in SCENES) + " |\n")
        f.write("|---" * (3 + len(SCENES)) + "|\n")
        f.write(f"| CLiFF, no config | {cliff_mean:.3f} | | " +
                " | ".join(f"{cliff[s]:.3f}" for s in SCENES) + " |\n")
        for n in sorted(rows, key=lambda n: rows[n]["_mean"]):
            mark = "**" if n == best else ""
            f.write(f"| {mark}{n}{mark} | {rows[n]['_mean']:.3f} | {rows[n]['_wins']} | " +
                    " | ".join(f"{rows[n][s]['validation']:.3f} ({rows[n][s]['best_epoch']:.0f})"
                               for s in SCENES) + " |\n")
    print(f"chosen on validation: {best}")


if __name__ == "__main__":
    main()
