#!/usr/bin/env python3
"""NeMo on ATC (docs/results.md section 1, paper Table 1; docs/results/nemo.md).

Trains configs/atc/nemo.yaml on all ATC 2012-10-24 train files and scores it on all test files
(inside the published bounds; also without the 12:00 test file, which has no train file) next to
the original authors' full-day and hourly online CLiFF-maps, with `lhmp compare-nll` against both.
Chooses nothing: the shipped configs/atc/nemo.yaml (its weight decay and parameter averaging were
chosen on validation persons, docs/results/nemo.md) is scored once on the test split.

    experiments/nemo_atc.py                 # 100 epochs into results/nemo_atc
    EPOCHS=30 OUT=/tmp/n experiments/nemo_atc.py
    CONFIG=configs/atc/nemo_rowsplit.yaml NAME=nemo_rowsplit BASELINES=0 experiments/nemo_atc.py
Resumable: rerun after an interruption and training continues from OUT/NAME.nemo.ckpt.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402


def main():
    lhmp, out = common.entry("results/nemo_atc")
    name = common.env("NAME", "nemo")
    common.run([lhmp, "train", "--config", common.env("CONFIG", "configs/atc/nemo.yaml"), "--data",
                *common.atc_files("train"), "--out", f"{out}/{name}.nemo",
                "--epochs", common.env("EPOCHS", "100"), "--resume"])
    test = ["--data", *common.atc_files("test"), *common.ATC_BOUNDS, *common.ATC_UTC_OFFSET]

    def score(base, map_path):
        common.nll(lhmp, map_path, test, f"{out}/{base}.json", f"{out}/{base}.csv")
        common.nll(lhmp, map_path, test, f"{out}/{base}_no12.json", extra=["--exclude-hours", "12"])

    score(name, f"{out}/{name}.nemo")
    if common.env("BASELINES", "1") == "1":
        score("cliff_full_day", common.authors_full_day_map())
        score("online_hourly", "configs/atc/authors_online_cliff_hourly.yaml")
    for base in ("cliff_full_day", "online_hourly"):
        if not all(os.path.isfile(f"{out}/{b}.csv") for b in ("cliff_full_day", "online_hourly")):
            break
        common.compare_nll(lhmp, f"{out}/{name}.csv", f"{out}/{base}.csv",
                           f"{out}/{name}_vs_{base}.json")


if __name__ == "__main__":
    main()
