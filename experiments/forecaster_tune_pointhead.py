#!/usr/bin/env python3
"""The weight of the mixture's point head (issue 40's point-ADE goals, on ATC and on small
recordings, where the built-in MLP, trained on its L1 alone, is 9 % / 7 % ahead of the mixture
whose point head shares its trunk with the NLL: docs/forecaster.md "training length"), chosen on
validation: `lhmp train-forecaster --point-head-weight W` weights the head's L1 [nats per m]
beside the NLL (today 1). No test split is read (common.tuning refuses one).

Validation: the two sides of experiments/forecaster_tune_schedule.py with its folder, maps and
today's models (ATC: the split, the NeMo validation map, configs/atc/forecaster.yaml, seeds 0 and
1; the five ETH/UCY training sides, the no-config path, seeds 0 and 1, pooled).

The rule, fixed before any of its numbers existed (02:47 UTC, 2026-12-25):
  - candidates: `phw3` (--point-head-weight 3) and `phw10` (--point-head-weight 10), against
    today's weight 1;
  - the eligibility and choice of experiments/forecaster_tune_schedule.py (its `verdict` and
    `choose`: ATC KDE-NLL at no horizon more than 0.05 nats above today's, the 10-20 s ratio at
    most 1.00, training at most 1.3x; small sides each ratio at most 1.01 and KDE-NLL at most
    0.10 above; chosen the lowest ATC 30-60 s ratio if at most 0.99);
  - this study changes no default: a chosen weight is recommended for the next round, whose
    adoption retrains every test model and re-scores every table and the held-back stand-ins.
Reported beside it, chosen on nothing: the small sides' pooled point ADE against the MLP's.

Chose (2026-12-25): nothing; weight 1 stays, --point-head-weight an option. ATC validation point
ADE / today's at 10-60 s: weight 3 1.003-1.008x (KDE-NLL 0.04-0.13 nats worse), weight 10
1.016-1.022x (0.16-0.21 worse); small sides pooled 0.622 / 1.641 and 0.620 / 1.633 m against
0.627 / 1.621. The heavier head does not close the small sides' gap to the MLP (0.571 / 1.512 m:
the mixture 1.086-1.098x at 4.8 s, 1.072-1.085x at 12 s whatever the weight).

    experiments/forecaster_tune_pointhead.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_schedule; LHMP overrides BUILD_DIR's binary; NEMO_MAP the ATC
validation map). Writes OUT_DIR/pointhead_choice.json.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.forecaster_tune_schedule import pooled, run_and_judge  # noqa: E402

CANDIDATES = {"s0": [], "phw3": ["--point-head-weight", "3"], "phw10": ["--point-head-weight", "10"]}


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_schedule", positional=True)
    atc, small, hz, small_sum, verdicts, chosen = run_and_judge(
        lhmp, out, CANDIDATES, mlp_small=True)
    mlp_small = [pooled(small, "mlp", "ade", i) for i in range(2)]
    print("small sides pooled point ADE / the MLP's (chosen on nothing): "
          + "; ".join(f"{c} " + " / ".join(f"{x / y:.4f}" for x, y in
                                            zip(small_sum[c]["ade"], mlp_small))
                      for c in CANDIDATES))
    common.write_json(f"{out}/pointhead_choice.json", {
        "chosen": chosen, "verdicts": verdicts, "atc": atc, "small": small,
        "small_pooled": small_sum, "mlp_small": mlp_small, "horizons_s": hz})
    print(f"chosen: {chosen or 'nothing (weight 1 stays)'}"
          + (" (recommended for the next round; no default changes here)" if chosen else ""))


if __name__ == "__main__":
    main()
