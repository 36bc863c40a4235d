#!/usr/bin/env python3
"""How the update defaults of online NeMo were chosen (configs/atc/online_nemo.yaml; docs/nemo.md,
"Online updates", "How the defaults were chosen"): the protocol of experiments/online_atc.py on the
ATC train files only. Every model learns from the train files' training persons
(`--persons train --person-modulus 7`) and is scored on their held-out persons (id divisible by 7,
`--persons test --person-modulus 7`, in the same hour's train file); hour 12 has no train file to
hold persons out of and is left out; no test file is read (a tuning entry: common.tuning()).
Retrains (on the training persons) only at TUNE_RETRAIN_HOURS (default none).

One run scores one candidate UPDATE_CONFIG; the rounds compared their OUT/summary.json. Chose, over
five rounds, the shipped configs/atc/online_nemo.yaml (8 epochs, learning_rate 3e-3 with
lr_schedule cosine, replay 20000, no penalty, ema_decay 0.99, weight_decay 0.03); the fifth round
by the rule written before it ran: among the candidates whose validation forgetting after hour 20 is at
most +0.025 on each of hours 9, 10 and 11 and which meet the lead and cost goals, the lowest
validation gap to retraining, shipped only if at least 0.005 below the shipped setting's.

    OUT=out/online_tune UPDATE_CONFIG=my.yaml experiments/online_tune.py
    TUNE_RETRAIN_HOURS="11 15 20" OUT=out/online_tune5_X UPDATE_CONFIG=... experiments/online_tune.py
env as experiments/online_atc.py (OUT default out/online_tune).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.online_atc import HOURS, protocol, train_file  # noqa: E402


def main():
    common.enter_root()
    common.tuning()
    # ATC ids are mostly multiples of 100: the held-out persons are those with id divisible by 7.
    protocol(common.env("OUT", "out/online_tune"), [h for h in HOURS if h != 12],
             [int(h) for h in os.environ.get("TUNE_RETRAIN_HOURS", "").split()],
             fit=common.persons("train"), score_side=common.persons("test"), scored_file=train_file)


if __name__ == "__main__":
    main()
