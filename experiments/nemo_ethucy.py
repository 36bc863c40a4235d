#!/usr/bin/env python3
"""NeMo on the five ETH/UCY scenes (docs/results.md section 2, paper Table 2; docs/results/nemo.md):
per scene configs/ethucy/nemo_<scene>.yaml trained on the whole recording's training persons of the
person split (all_data/<scene>.txt, `--persons train`) and scored on its test persons. Chooses
nothing: the per-scene configs were chosen on person folds of the training persons
(experiments/nemo_scene_cv_ethucy.py, experiments/nemo_noconfig_sweep.py).

    experiments/nemo_ethucy.py [scene ...]     (default: the five scenes of configs/ethucy)
EPOCHS (unset: each config's training.epochs) overrides the number of epochs; OUT (default
results/nemo_ethucy), LHMP.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402


def main():
    lhmp, out = common.entry("results/nemo_ethucy")
    epochs = ["--epochs", os.environ["EPOCHS"]] if os.environ.get("EPOCHS") else []
    for s in common.args_or(sys.argv[1:], common.SCENES):
        data = common.sgan(common.ethucy_file(s))
        common.run([lhmp, "train", "--config", f"configs/ethucy/nemo_{s}.yaml", *data,
                    "--persons", "train", "--out", f"{out}/nemo_{s}.nemo", *epochs, "--resume"])
        common.nll(lhmp, f"{out}/nemo_{s}.nemo", [*data, "--persons", "test"],
                   f"{out}/nemo_{s}.json", f"{out}/nemo_{s}.csv")


if __name__ == "__main__":
    main()
