#!/usr/bin/env python3
"""The paper's NeMo ablations on ATC (docs/results.md section 3; docs/results/nemo.md): the
temporal encodings (configs/atc/nemo_timegrid.yaml, nemo_fourier.yaml), J in {1..5}
(nemo_j<J>.yaml) and the grid 16 / 32 / 64 (nemo_grid<N>.yaml), each trained on the ATC train
split for EPOCHS epochs (default 100) and scored on all ATC test files. Chooses nothing: the
published main model (configs/atc/nemo.yaml) stays; the ablations are reported.

    EPOCHS=10 experiments/nemo_ablations.py [name ...]   (names: nemo nemo_timegrid nemo_fourier ...)
OUT (default results/nemo_ablations_e<EPOCHS>), LHMP.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

NAMES = ["nemo", "nemo_timegrid", "nemo_fourier", "nemo_j1", "nemo_j2", "nemo_j4", "nemo_j5",
         "nemo_grid16", "nemo_grid32"]


def main():
    epochs = common.env("EPOCHS", "100")
    lhmp, out = common.entry(f"results/nemo_ablations_e{epochs}")
    for n in common.args_or(sys.argv[1:], NAMES):
        common.run([lhmp, "train", "--config", f"configs/atc/{n}.yaml", "--data",
                    *common.atc_files("train"), "--out", f"{out}/{n}.nemo", "--epochs", epochs,
                    "--resume"])
        common.nll(lhmp, f"{out}/{n}.nemo", ["--data", *common.atc_files("test"), *common.ATC_BOUNDS],
                   f"{out}/{n}.json")


if __name__ == "__main__":
    main()
