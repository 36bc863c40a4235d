#!/usr/bin/env python3
"""Regularising the mixture forecaster (issue 40's point-ADE goals, docs/forecaster.md
"Regularisation"), chosen on validation. experiments/forecaster_tune_schedule.py found that a
learning rate decayed to nearly 0 fits the training windows more closely and scores worse on
validation persons: the models overfit. Two remedies: AdamW's decoupled weight decay
(`lhmp train-forecaster --weight-decay W`), and three times as many distinct training windows
for the same optimiser steps (`--window-stride 1 --epochs 14`: a window at every grid step,
each seen about a third as often). No test split is read (common.tuning refuses one).

Validation: the two sides of experiments/forecaster_tune_schedule.py with its folder, maps and
today's models (ATC: the split, the NeMo validation map, configs/atc/forecaster.yaml, seeds 0 and
1; the five ETH/UCY training sides, the no-config path, seeds 0 and 1, pooled).

The rule, fixed before any of its numbers existed (02:12 UTC, 2026-12-25):
  - candidates: `wd0.01` (--weight-decay 0.01), `wd0.1` (--weight-decay 0.1) and `stride1`
    (--window-stride 1 --epochs 14), against today's (stride 3, 40 epochs, no decay);
  - the eligibility of experiments/forecaster_tune_schedule.py: on ATC the KDE-NLL at no
    horizon more than 0.05 nats above today's, the mean point-ADE ratio over 10 and 20 s at most
    1.00 and the validation fit's training at most 1.3x today's wall time (the mean of today's two
    seeds' train_time files in OUT_DIR, the schedule study's); on the small sides the
    pooled point-ADE ratios at 4.8 and 12 s each at most 1.01 and the pooled KDE-NLL at neither
    more than 0.10 nats above;
  - chosen: the eligible candidate with the lowest mean ATC point-ADE ratio over 30-60 s, if at
    most 0.99; it becomes the mixture's default (`lhmp train-forecaster --map` and Python where
    not given, `lhmp calibrate`'s step 7; the MLP keeps the peer's settings). If none, nothing
    changes and the flags stay options.

Chose (2026-12-25): nothing; no candidate is eligible and the settings stay (--weight-decay an
option). ATC validation point ADE / today's, 10-60 s: wd0.01 1.002-1.007x, wd0.1 1.001-1.015x
(KDE-NLL up to 0.06 nats worse), stride1 0.993-1.002x (30-60 s 0.997) with KDE-NLL up to 0.10
worse at 40-60 s; small sides pooled 4.8 / 12 s: 1.000 / 0.997x, 1.002 / 0.996x and 1.042 /
0.974x. Every difference is within the two seeds' spread (up to 2.5 % at 60 s).

    experiments/forecaster_tune_regularise.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_schedule; LHMP overrides BUILD_DIR's binary; NEMO_MAP the ATC
validation map). Writes OUT_DIR/regularise_choice.json.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.forecaster_tune_schedule import run_and_judge  # noqa: E402

CANDIDATES = {"s0": [], "wd0.01": ["--weight-decay", "0.01"], "wd0.1": ["--weight-decay", "0.1"],
              "stride1": ["--window-stride", "1", "--epochs", "14"]}


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_schedule", positional=True)
    atc, small, hz, small_sum, verdicts, chosen = run_and_judge(
        lhmp, out, CANDIDATES, mlp_small=False)
    common.write_json(f"{out}/regularise_choice.json", {
        "chosen": chosen, "verdicts": verdicts, "atc": atc, "small": small,
        "small_pooled": small_sum, "horizons_s": hz})
    print(f"chosen: {chosen or 'nothing (today settings stay)'}")


if __name__ == "__main__":
    main()
