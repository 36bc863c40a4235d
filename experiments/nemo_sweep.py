#!/usr/bin/env python3
"""Regularisation sweep for NeMo on the five ETH/UCY scenes (docs/results/nemo.md, issue 13).

Every candidate is trained on the training persons of each scene (--persons train) and chosen by
the mean *validation* NLL over the five scenes; validation is carved out of the training persons
by the trainer itself (training.split, 10 % of the persons or whole time blocks). No test person is
read (a tuning entry: common.tuning()); the chosen setting is scored on the test persons by
experiments/nemo_ethucy.py. (Until the experiments layer this script also scored every candidate's
test persons beside its validation NLL, for the record: docs/results/nemo.md's tables of issue 13
show them; they chose nothing.)

Chose, in issue 13's first round (the candidates before CHOSEN below), static_g16_smooth1_wd
(`time_mode: static`, a 16 x 16 grid, grid_smoothness 0.1, weight_decay 0.1) by the lowest mean
validation NLL; the candidates on top of it (parameter averaging, 300 epochs) were recorded and
not shipped (docs/results/nemo.md). The shipped configs/ethucy/nemo_<scene>.yaml have since been
replaced by the no-config rule (experiments/nemo_noconfig_sweep.py) and the per-scene rounds
(experiments/nemo_scene_cv_ethucy.py).

    experiments/nemo_sweep.py [--lhmp build/apps/lhmp] [--out results/nemo_sweep] [--only NAME ...]

Writes OUT/<candidate>/<scene>.{yaml,nemo} and OUT/summary.{json,md}.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

SCENES = common.SCENES
ROOT = common.ROOT


def scene_bounds(scene):
    """The bounds of the shipped ETH/UCY config of the scene (the data extent to the metre)."""
    with open(os.path.join(ROOT, "configs", "ethucy", f"nemo_{scene}.yaml")) as f:
        for line in f:
            if line.strip().startswith("bounds:"):
                return line.split(":", 1)[1].strip()
    raise SystemExit(f"no bounds in configs/ethucy/nemo_{scene}.yaml")


# name -> overrides of the shipped ETH/UCY variant (network / normalization / training keys).
BASE = {
    "network": {"grid_height": 32, "grid_width": 32, "grid_features": 32, "dropout": 0.5,
                "layer_norm": True, "siren_omega_first": 30},
    "normalization": {"time_mode": "linear"},
    "training": {"epochs": 100, "batch_size": 256, "learning_rate": 0.001, "split": "person",
                 "seed": 42},
}


def cand(**kw):
    c = json.loads(json.dumps(BASE))
    for key, v in kw.items():
        sec, k = key.split("__")
        c[sec][k] = v
    return c


CANDIDATES = {
    "shipped": cand(),
    "omega3": cand(network__siren_omega_first=3),
    "omega1": cand(network__siren_omega_first=1),
    "static": cand(normalization__time_mode="static"),
    "static_g16": cand(normalization__time_mode="static", network__grid_height=16,
                       network__grid_width=16),
    "static_nodrop": cand(normalization__time_mode="static", network__dropout=0.0,
                          network__layer_norm=False),
    "static_wd": cand(normalization__time_mode="static", training__weight_decay=0.1),
    "static_smooth01": cand(normalization__time_mode="static", training__grid_smoothness=0.01),
    "static_smooth1": cand(normalization__time_mode="static", training__grid_smoothness=0.1),
    "static_smooth1_wd": cand(normalization__time_mode="static", training__grid_smoothness=0.1,
                              training__weight_decay=0.1),
    "static_g16_smooth1": cand(normalization__time_mode="static", network__grid_height=16,
                               network__grid_width=16, training__grid_smoothness=0.1),
    "static_lr3e4": cand(normalization__time_mode="static", training__learning_rate=3e-4),
    "omega3_smooth1": cand(network__siren_omega_first=3, training__grid_smoothness=0.1),
    "static_g16_smooth1_wd": cand(normalization__time_mode="static", network__grid_height=16,
                                  network__grid_width=16, training__grid_smoothness=0.1,
                                  training__weight_decay=0.1),
    "static_g8_smooth1": cand(normalization__time_mode="static", network__grid_height=8,
                              network__grid_width=8, training__grid_smoothness=0.1),
    "static_g16_smooth10": cand(normalization__time_mode="static", network__grid_height=16,
                                network__grid_width=16, training__grid_smoothness=1.0),
    "static_smooth10_wd": cand(normalization__time_mode="static", training__grid_smoothness=1.0,
                               training__weight_decay=0.1),
    "static_smooth1_wd1": cand(normalization__time_mode="static", training__grid_smoothness=0.1,
                               training__weight_decay=1.0),
}

# Parameter averaging (training.ema_decay) on top of the chosen static_g16_smooth1_wd, at 100 and
# 300 epochs (about 10-70 Adam steps per epoch on these scenes):
#   experiments/nemo_sweep.py --out results/nemo_sweep_ema --only static_g16_smooth1_wd <ema names>
CHOSEN = {"normalization__time_mode": "static", "network__grid_height": 16,
          "network__grid_width": 16, "training__grid_smoothness": 0.1,
          "training__weight_decay": 0.1}
for _name, _extra in {
        "ema09": {"training__ema_decay": 0.9},
        "ema095": {"training__ema_decay": 0.95},
        "ema099": {"training__ema_decay": 0.99},
        "e300": {"training__epochs": 300},
        "e300_ema099": {"training__epochs": 300, "training__ema_decay": 0.99},
        "e300_ema0995": {"training__epochs": 300, "training__ema_decay": 0.995},
        "e300_ema0999": {"training__epochs": 300, "training__ema_decay": 0.999}}.items():
    CANDIDATES[f"static_g16_smooth1_wd_{_name}"] = cand(**CHOSEN, **_extra)


def config(c, bounds):
    """The candidate's config: its network / normalization / training keys, the scene's bounds first
    in normalization."""
    return {"network": c["network"], "normalization": {"bounds": bounds, **c["normalization"]},
            "training": c["training"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lhmp", default=os.environ.get("LHMP", "build/apps/lhmp"))
    ap.add_argument("--out", default="results/nemo_sweep")
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--threads", default="2")
    a = ap.parse_args()
    common.tuning()
    names = a.only or list(CANDIDATES)
    rows = {}
    for name in names:
        c = CANDIDATES[name]
        d = os.path.join(a.out, name)
        os.makedirs(d, exist_ok=True)
        rows[name] = {}
        for s in SCENES:
            cfg = os.path.join(d, f"{s}.yaml")
            common.write_yaml(cfg, config(c, scene_bounds(s)))
            model = os.path.join(d, f"{s}.nemo")
            log = common.load_json(model + ".log.json")
            if not log or "status" not in log:  # not a finished training
                common.run([a.lhmp, "train", "--quiet", "--config", cfg,
                            *common.sgan(common.ethucy_file(s)), "--persons", "train", "--out",
                            model, "--threads", a.threads, "--resume"], quiet=True)
                log = common.load_json(model + ".log.json")
            rows[name][s] = {"validation": log["best_validation_nll"],
                             "best_epoch": log["best_epoch"], "epochs": log["epochs_completed"]}
        v = [rows[name][s]["validation"] for s in SCENES]
        rows[name]["_mean_validation"] = sum(v) / len(v)
        print(f"{name:22s} val {rows[name]['_mean_validation']:.3f}  " +
              "  ".join(f"{rows[name][s]['validation']:.2f}" for s in SCENES), flush=True)
    best = min(rows, key=lambda n: rows[n]["_mean_validation"])
    common.write_json(os.path.join(a.out, "summary.json"),
                      {"chosen_by_validation": best, "candidates": CANDIDATES, "rows": rows})
    mark = lambda n: f"**{n}**" if n == best else n  # noqa: E731
    common.atomic_write(os.path.join(a.out, "summary.md"), "\n".join(common.table(
        ["candidate", "mean validation", *(f"{s} validation (best epoch)" for s in SCENES)],
        [[mark(n), f"{rows[n]['_mean_validation']:.3f}",
          *(f"{rows[n][s]['validation']:.2f} ({rows[n][s]['best_epoch']})" for s in SCENES)]
         for n in sorted(rows, key=lambda n: rows[n]["_mean_validation"])])) + "\n")
    print(f"chosen on validation: {best}")


if __name__ == "__main__":
    main()
