#!/usr/bin/env python3
"""The learned forecasters on the ATC split (docs/forecaster.md, docs/results/predictor.md
"Learned forecasters"): the MLP peer (seeds), hourly CLiFF-maps of the train split and their two
person folds, the map-conditioned mixture with cross-fitted features, its zero-map retraining,
each scored on the product's and the peer's windows (configs/atc/forecaster.yaml,
configs/atc/forecaster_peer.yaml). Chooses nothing: the forecaster's settings are its config's.

    SEEDS="0 1 2 3 4" MIX_SEEDS="0" experiments/forecaster_atc.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster; LHMP overrides BUILD_DIR's binary; THREADS, default 2).
Models already in OUT_DIR are kept.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

CFG = "configs/atc/forecaster.yaml"
PEER = "configs/atc/forecaster_peer.yaml"


def cliff_fold_maps(lhmp, train, out):
    """Hourly CLiFF-maps (configs/atc/cliff_hourly.yaml) of all training persons and of the even /
    the odd ids (the cross-fitting folds) as OUT/cliff_{all,even,odd}.yaml; kept where they exist."""
    for name, persons in (("all", "all"), ("even", "train"), ("odd", "test")):
        m = f"{out}/cliff_{name}.yaml"
        if not os.path.isfile(m):
            common.run([lhmp, "build", "--type", "cliff", "--config", "configs/atc/cliff_hourly.yaml",
                        "--data", *train, "--persons", persons, "--person-modulus", "2", "--out", m,
                        "--quiet"])


def main():
    lhmp, out = common.entry("out/forecaster", positional=True)
    train = common.atc_files("train")
    shared = ["--config", CFG, "--scale-bounds", "-60", "80", "-40", "20", "--threads",
              common.env("THREADS", "2")]

    def fit(model, *args):
        if not os.path.isfile(f"{out}/{model}"):
            common.run([lhmp, "train-forecaster", *args, "--data", *train, *shared,
                        "--out", f"{out}/{model}"])

    def score(model, name, map_path=None):
        for cfg, suffix in ((CFG, ""), (PEER, "_peer")):
            common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", f"{out}/{model}",
                        *(["--map", map_path] if map_path else []), "--data", *common.atc_files("test"),
                        "--config", cfg, "--seed", "42", "--json", f"{out}/{name}{suffix}.json",
                        "--per-trajectory", f"{out}/{name}{suffix}.traj.csv", "--quiet"])

    for s in common.env("SEEDS", "0").split():
        fit(f"mlp_s{s}.lhmpf", "--kind", "mlp", "--seed", s)
        score(f"mlp_s{s}.lhmpf", f"mlp_s{s}")
    mix_seeds = os.environ.get("MIX_SEEDS", "").split()
    if not mix_seeds:
        return
    # Hourly CLiFF-maps: of all training persons, and without the even / the odd ids (cross-fitting).
    cliff_fold_maps(lhmp, train, out)
    for s in mix_seeds:
        fit(f"mix_cliff_s{s}.lhmpf", "--seed", s, "--map", f"{out}/cliff_all.yaml", "--fold-maps",
            f"{out}/cliff_even.yaml", f"{out}/cliff_odd.yaml")
        score(f"mix_cliff_s{s}.lhmpf", f"mix_cliff_s{s}", f"{out}/cliff_all.yaml")
        fit(f"mix_zero_s{s}.lhmpf", "--seed", s, "--zero-map-inputs")
        score(f"mix_zero_s{s}.lhmpf", f"mix_zero_s{s}")


if __name__ == "__main__":
    main()
