#!/usr/bin/env python3
"""Seven-fold person cross-validation of ETH/UCY predictor configs on the training persons.

Per scene the training persons of the person split (id % 10 != 0; the test persons are never read)
are split into seven folds by id % 7; for fold r the persons with id % 7 == r are validation and a
NeMo map (configs/ethucy/nemo_<scene>.yaml) and a CLiFF-map (configs/ethucy/cliff.yaml) are made
from the others. Every candidate config is scored on every fold with both maps, predicted once per
person (first window) and from a window every 0.4 s (`lhmp predict --start-stride 0.4`), at 4.8 s
and 12 s; each of the eight pooled ADE / CVM ratios sums over all folds and scenes, and the line
printed per candidate starts with their mean (the objective of docs/results/predictor.md,
"Fourth round"). A tuning entry (common.tuning()): no test person is read.

Chose, in the fifth, ninth and tenth ETH/UCY rounds (configs/ethucy/lhmp.yaml's comments), the
shipped `cvm_blend_time_s: 3`, `beta: 2`, the group start velocity (within 1 m, |dv| < 0.6 m/s,
weight 0.3) and `location_choice: pooled` by the rule: the lowest mean of the pooled ratios
(candidates named in each round, the rule written before it ran). Its fold files (OUT/data) are
those of experiments/nemo_scene_cv_ethucy.py too.

Usage:
  experiments/predictor_cv_ethucy.py                       # make the 35 + 35 maps (about 3 min)
  experiments/predictor_cv_ethucy.py NAME=CONFIG.yaml ...  # score candidates (about 50 s each)
  env: LHMP (default build/apps/lhmp), OUT (default out/predictor_cv_ethucy), LHMP_DATA_DIR;
       CLIFF_GRID_M and CLIFF_RADIUS_M build the fold CLiFF-maps of configs/ethucy/cliff.yaml on
       another grid step / sample radius (the tenth round's fine maps: both 0.2; the NeMo maps,
       data and CVM runs of another OUT can be linked in, they do not depend on it)
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

ROOT = common.ROOT
O = os.environ.get("OUT", os.path.join(ROOT, "out/predictor_cv_ethucy"))
LHMP = common.lhmp_binary()
S = common.SCENES


def sh(cmd):
    common.run(cmd, quiet=True)


def fold_data(s, r):
    """The scene's training persons with ids shifted so that id % 7 == r becomes id % 7 == 0 (the
    held-out side of `--person-modulus 7`); the test persons of the person split are never read."""
    return common.training_persons(s, f"{O}/data/{s}_r{r}.txt", (7 - r) % 7)


def cliff_config():
    """configs/ethucy/cliff.yaml, with grid_step_m / radius_m from CLIFF_GRID_M / CLIFF_RADIUS_M."""
    base = f"{ROOT}/configs/ethucy/cliff.yaml"
    grid, radius = os.environ.get("CLIFF_GRID_M"), os.environ.get("CLIFF_RADIUS_M")
    if not grid and not radius:
        return base
    text = open(base).read()
    for key, val in (("grid_step_m", grid), ("radius_m", radius)):
        if val:
            float(val)  # a clear error for a value that is not a number
            lines = [ln for ln in text.splitlines() if ln.strip().startswith(key + ":")]
            if len(lines) != 1:
                sys.exit(f"predictor_cv_ethucy: {base} has no single '{key}:' line to replace")
            text = text.replace(lines[0], f"  {key}: {val}")
    os.makedirs(O, exist_ok=True)
    dst = f"{O}/cliff.yaml"
    with open(dst + ".tmp", "w") as f:
        f.write(text + "\n")
    os.replace(dst + ".tmp", dst)
    return dst


def maps(s, r):
    d = fold_data(s, r)
    n = f"{O}/nemo_{s}_r{r}.nemo"; c = f"{O}/cliff_{s}_r{r}.lhmp"
    if not os.path.exists(n):
        sh([LHMP, "train", "--quiet", "--config", f"{ROOT}/configs/ethucy/nemo_{s}.yaml", "--data", d, "--data-format", "sgan",
            "--persons", "train", "--person-modulus", "7", "--out", n])
    if not os.path.exists(c):
        sh([LHMP, "build", "--quiet", "--type", "cliff", "--config", cliff_config(), "--data", d,
            "--data-format", "sgan", "--persons", "train", "--person-modulus", "7", "--out", c])
    return d, n, c


def run(cfgname, cfg, s, r, kind, stride):
    d, n, c = maps(s, r)
    tag = "cvm" if kind == "cvm" else cfgname
    js = f"{O}/runs/{s}_r{r}_{kind}_{tag}_{stride}.json"
    if not os.path.exists(js):
        os.makedirs(f"{O}/runs", exist_ok=True)
        cmd = [LHMP, "predict", "--data", d, "--data-format", "sgan", "--persons", "test", "--person-modulus", "7",
               "--config", cfg if kind != "cvm" else f"{ROOT}/configs/ethucy/lhmp.yaml", "--seed", "42", "--quiet",
               "--json", js, "--start-stride", str(stride)]
        cmd += {"cvm": ["--predictor", "cvm"], "nemo": ["--map", n], "cliff": ["--map", c]}[kind]
        sh(cmd)
    return {h["horizon_s"]: h for h in json.load(open(js))["horizons"]}


def main():
    common.tuning()
    cands = sys.argv[1:]  # name=path
    if not cands:  # just build maps
        for s in S:
            for r in range(7): maps(s, r)
        sys.exit(0)
    for cand in cands:
        name, path = cand.split("=", 1)
        path = os.path.abspath(path)
        vals = []; per = {}
        for stride in (0, 0.4):
            for kind in ("nemo", "cliff"):
                for H in (4.8, 12.0):
                    num = den = 0
                    for s in S:
                        sn = sd = 0
                        for r in range(7):
                            cv = run(name, path, s, r, "cvm", stride)[H]; m = run(name, path, s, r, kind, stride)[H]
                            num += m["n"] * m["ade_mean"]; den += cv["n"] * cv["ade_mean"]
                            sn += m["n"] * m["ade_mean"]; sd += cv["n"] * cv["ade_mean"]
                        if stride == 0 and kind == "nemo" and H == 4.8: per[s] = sn / sd if sd else float("nan")
                    vals.append(num / den)
        print(f"{name:10s} mean8 {sum(vals)/8:.4f} max {max(vals):.3f} | first windows NeMo 4.8 / 12 s, CLiFF 4.8 / 12 s; every window the same: " +
              " ".join(f"{v:.3f}" for v in vals) +
              " | per-scene first-window NeMo 4.8: " + " ".join(f"{per[s]:.3f}" for s in S), flush=True)


if __name__ == "__main__":
    main()
