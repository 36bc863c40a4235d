#!/usr/bin/env python3
"""Seven-fold person cross-validation of per-scene NeMo settings on the ETH/UCY scenes.

Per scene the training persons of the person split (id % 10 != 0; the test persons are never
read) are split into seven folds by id % 7 (the fold files of experiments/predictor_cv_ethucy.py).
Each candidate is configs/ethucy/nemo_<scene>.yaml with a few keys changed; for every fold it is
trained on the other six folds (its own 10 % validation persons pick the best epoch as always)
and scored by `lhmp eval-nll` on the held-out fold, as is the CLiFF-map of configs/ethucy/cliff.yaml.
Per scene and candidate the printed NLL is the mean over all seven folds' samples, so every
training person is validated once.

Rule (written before the first run): per scene the candidate with the lowest pooled validation
NLL; the shipped config changes only if that is at least 0.02 below the shipped one's ("base").
Chose by it, in eight rounds, the per-scene keys of the shipped configs/ethucy/nemo_<scene>.yaml
(each config's comments name them: dropout, components, epochs, ensemble_members, weight_decay).
A tuning entry (common.tuning()): no test person is read.

Usage:
  experiments/nemo_scene_cv_ethucy.py [CANDIDATE ...]   (default: all below; a few minutes on 2 cores)
  OUT=out/nemo_scene_cv_ethucy_r2 experiments/nemo_scene_cv_ethucy.py j5 e300   (the second round)
  OUT=out/nemo_scene_cv_ethucy_r3 experiments/nemo_scene_cv_ethucy.py j7 e300 ema099   (the third)
  OUT=out/nemo_scene_cv_ethucy_r4 experiments/nemo_scene_cv_ethucy.py ens5   (the fourth)
  OUT=out/nemo_scene_cv_ethucy_r5 experiments/nemo_scene_cv_ethucy.py ens10  (the fifth; its base maps
    are the fourth round's ens5 maps, the same config)
  OUT=out/nemo_scene_cv_ethucy_r6 experiments/nemo_scene_cv_ethucy.py wd05x  (the sixth; base maps from
    the fourth and fifth rounds)
  SCENES=biwi_eth OUT=out/nemo_scene_cv_ethucy_r7 experiments/nemo_scene_cv_ethucy.py wd025x \
    wd05x_ens10 gs05x gs2x grid15x e600   (the seventh, eth only; base maps from the fourth round)
  SCENES=biwi_eth OUT=out/nemo_scene_cv_ethucy_r8 experiments/nemo_scene_cv_ethucy.py wd05x gs05x_wd \
    ens10   (the eighth, eth only; base maps = the seventh round's wd025x maps)
  env: LHMP (default build/apps/lhmp), OUT (default out/nemo_scene_cv_ethucy), LHMP_DATA_DIR,
       SCENES (default the five scenes)
Writes OUT/summary.json and prints a Markdown table.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments import predictor_cv_ethucy as folds  # noqa: E402

ROOT = common.ROOT
OUT = os.environ.get("OUT", os.path.join(ROOT, "out/nemo_scene_cv_ethucy"))
LHMP = common.lhmp_binary()
folds.O = OUT  # the fold files go under OUT/data

# name -> keys changed in configs/ethucy/nemo_<scene>.yaml ("section.key": value).
CANDIDATES = {
    "base": {},
    "drop0": {"network.dropout": 0.0},
    "drop0_noln": {"network.dropout": 0.0, "network.layer_norm": False},
    "drop02": {"network.dropout": 0.2},
    # Second round (on the configs the first round chose): five mixture components, 300 epochs.
    "j5": {"network.components": 5},
    "e300": {"training.epochs": 300},
    # Third round (on the configs the second round chose): seven components; parameter averaging
    # (an exponential moving average of the weights, as configs/atc/nemo.yaml).
    "j7": {"network.components": 7},
    "ema099": {"training.ema_decay": 0.99},
    # Fourth round (on the configs the third round chose): a seed ensemble of five networks (seeds
    # 42..46, each its own validation persons), one map answering with their mixture.
    "ens5": {"training.ensemble_members": 5},
    # Fifth round (on the configs the fourth round chose): ten members instead of five.
    "ens10": {"training.ensemble_members": 10},
    # Sixth round (on the configs the fifth round chose): half the weight decay. An ensemble
    # averages out its members' variance, so less regularised (lower-bias) members may now win.
    # A callable gets the config's value (text) and returns the new one.
    "wd05x": {"training.weight_decay": lambda v: round(float(v) * 0.5, 4)},
    # Seventh round (biwi_eth only, on the config the sixth round kept: five members, weight decay
    # 1.614, grid smoothness 0.1, 19 x 15 cells, 300 epochs): the weight decay again (a quarter;
    # and half with ten members), the grid smoothness halved and doubled, a finer grid (1.5 x the
    # cells per side) and 600 epochs.
    "wd025x": {"training.weight_decay": lambda v: round(float(v) * 0.25, 4)},
    "wd05x_ens10": {"training.weight_decay": lambda v: round(float(v) * 0.5, 4),
                    "training.ensemble_members": 10},
    "gs05x": {"training.grid_smoothness": lambda v: round(float(v) * 0.5, 4)},
    "gs2x": {"training.grid_smoothness": lambda v: round(float(v) * 2, 4)},
    "grid15x": {"network.grid_height": lambda v: int(round(int(v) * 1.5)),
                "network.grid_width": lambda v: int(round(int(v) * 1.5))},
    "e600": {"training.epochs": 600},
    # Eighth round (biwi_eth only, on the seventh round's choice, weight decay 0.4035): half of
    # it again, the grid smoothness halved (gs05x under its own name), ten members.
    "gs05x_wd": {"training.grid_smoothness": lambda v: round(float(v) * 0.5, 4)},
}


def run(cmd):
    common.run(cmd, quiet=True)


def config_for(scene, changes, path):
    """The scene's config with `changes` applied (common.set_key; a key the scene's config leaves
    at its default is added at the end of its section)."""
    with open(os.path.join(ROOT, f"configs/ethucy/nemo_{scene}.yaml")) as f:
        text = f.read()
    for key, v in changes.items():
        text = common.set_key(text, key, v)
    common.atomic_write(path, text)


def score_fold(scene, r, name):
    data = folds.fold_data(scene, r)
    side = lambda s: ["--data", data, "--data-format", "sgan", "--persons", s, "--person-modulus", "7"]
    if name == "cliff":
        m = os.path.join(OUT, f"cliff_{scene}_r{r}.lhmp")
        if not os.path.exists(m + ".json"):
            run([LHMP, "build", "--quiet", "--type", "cliff", "--config",
                 os.path.join(ROOT, "configs/ethucy/cliff.yaml"), *side("train"), "--out", m])
    else:
        m = os.path.join(OUT, f"{name}_{scene}_r{r}.nemo")
        if not os.path.exists(m + ".json"):
            cfg = os.path.join(OUT, f"{name}_{scene}.yaml")
            config_for(scene, CANDIDATES[name], cfg)
            run([LHMP, "train", "--quiet", "--config", cfg, *side("train"), "--threads", "2",
                 "--out", m])
    if not os.path.exists(m + ".json"):
        run([LHMP, "eval-nll", "--quiet", "--map", m, *side("test"), "--json", m + ".json"])
    j = json.load(open(m + ".json"))
    return j["n"], j["nll_mean"]


def main():
    common.tuning()
    names = sys.argv[1:] or list(CANDIDATES)
    if "base" not in names:
        names = ["base"] + names
    scenes = os.environ.get("SCENES", " ".join(folds.S)).split()
    os.makedirs(OUT, exist_ok=True)
    summary = {}
    for s in scenes:
        for name in ["cliff"] + names:
            rows = [score_fold(s, r, name) for r in range(7)]
            n = sum(x[0] for x in rows)
            summary.setdefault(s, {})[name] = {
                "n": n, "nll": sum(x[0] * x[1] for x in rows) / n, "folds": [x[1] for x in rows]}
            print(f"{s} {name}: {summary[s][name]['nll']:.4f} (n {n})", flush=True)
        best = min(names, key=lambda c: summary[s][c]["nll"])
        keep = best if summary[s][best]["nll"] <= summary[s]["base"]["nll"] - 0.02 else "base"
        summary[s]["chosen"] = keep
    with open(os.path.join(OUT, "summary.json.tmp"), "w") as f:
        json.dump(summary, f, indent=2)
    os.replace(os.path.join(OUT, "summary.json.tmp"), os.path.join(OUT, "summary.json"))
    print("| scene | CLiFF | " + " | ".join(names) + " | chosen |")
    print("|---|---|" + "---|" * len(names) + "---|")
    for s in scenes:
        print(f"| {s} | {summary[s]['cliff']['nll']:.3f} | " +
              " | ".join(f"{summary[s][c]['nll']:.3f}" for c in names) + f" | {summary[s]['chosen']} |")


if __name__ == "__main__":
    main()
