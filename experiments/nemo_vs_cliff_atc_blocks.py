#!/usr/bin/env python3
"""NeMo (configs/atc/nemo.yaml) against the hourly CLiFF-maps (configs/atc/cliff_hourly.yaml) on ATC
under a time-block split (docs/results.md section 1; docs/results/nemo.md, "ATC under the
time-block split"): the train and test files of 2012-10-24 pooled, 10-minute blocks of the
recording's clock, every 5th block test (--time-blocks 600 --block-modulus 5), the others train.
Not-found samples are scored at the floor; lhmp compare-nll gives the paired one-sided test
(d = CLiFF − NeMo); the protocol of experiments/nemo_vs_cliff_ethucy.py. Chooses nothing.

    OUT=out/atc_blocks experiments/nemo_vs_cliff_atc_blocks.py     (resumable; 100 epochs ≈ 2 min)
EPOCHS (default 100), OUT (default results/atc_blocks), LHMP.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.nemo_vs_cliff_ethucy import compare  # noqa: E402


def main():
    lhmp, out = common.entry("results/atc_blocks")
    tb = ["--time-blocks", "600", "--block-modulus", "5", "--block-side"]
    n, c, k = compare(lhmp, f"{out}/tb", ["--data", *common.atc_files("")],
                      (tb + ["train"], tb + ["test"]),
                      nemo=["--config", "configs/atc/nemo.yaml", "--epochs", common.env("EPOCHS", "100")],
                      cliff=["--config", "configs/atc/cliff_hourly.yaml"], cliff_suffix=".cliff.yaml",
                      score=common.ATC_BOUNDS)
    print(f"ATC time blocks: NeMo {n['nll_mean']:.3f}, CLiFF {c['nll_mean']:.3f} ({c['not_found']} not "
          f"found), d = {k['diff_mean']:+.3f} [{k['ci95_low']:+.3f}, {k['ci95_high']:+.3f}], "
          f"p = {k['p_value']:.2g}, n = {n['n']}")


if __name__ == "__main__":
    main()
