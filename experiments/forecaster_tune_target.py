#!/usr/bin/env python3
"""What the forecaster's offsets are measured from (issue 40's point-ADE goals), chosen on
validation. Every model so far predicts the future's offsets from the last observed position;
`lhmp train-forecaster --target cv` has it predict the deviation from the constant-velocity
extrapolation of the last observed step instead (the served offsets add it back). On small
recordings the deterministic CVM beats both learned forecasters at 4.8 s (docs/results/
forecaster.md, the public stand-ins), with a few hundred optimiser steps the network has not
learned to keep walking; measured from the constant velocity, it starts there. No test split is
read (common.tuning refuses one).

Validation: the two sides of experiments/forecaster_tune_schedule.py with its folder, maps and
today's models (ATC: the split, the NeMo validation map, configs/atc/forecaster.yaml, seeds 0 and
1; the five ETH/UCY training sides, the no-config path, seeds 0 and 1, pooled).

The rule, fixed before any of its numbers existed (04:05 UTC, 2026-12-25):
  - candidate: `cvt` (--target cv), against today's mixture (--target last);
  - eligible: the eligibility of experiments/forecaster_tune_schedule.py (its `verdict`: on ATC
    the KDE-NLL at no horizon more than 0.05 nats above today's, the mean point-ADE ratio over
    10 and 20 s at most 1.00, training at most 1.3x; on the small sides the pooled point-ADE
    ratios at 4.8 and 12 s each at most 1.01 and the pooled KDE-NLL at neither more than 0.10
    above), and also the mean ATC point-ADE ratio over 30-60 s at most 1.01;
  - chosen if eligible and either the mean ATC ratio over 30-60 s is at most 0.99 or the mean of
    the small sides' two pooled ratios is at most 0.97. A choice becomes the mixture's default
    (`lhmp train-forecaster --map` and Python where not given, `lhmp calibrate`'s step 7); the
    MLP keeps the peer's offsets from the last position. If not chosen, nothing changes and
    --target cv stays an option.
Reported beside it, chosen on nothing: the built-in MLP with --target cv on both sides (ATC seed
0, small sides seeds 0 and 1) against today's MLP.

Chose (2026-12-25): nothing; offsets from the last position stay, --target cv an option. Not
eligible: on ATC validation, mean of seeds 0 and 1, cvt's point ADE is 1.032 / 1.030 / 1.024 /
1.013 / 1.006 / 1.007x today's at 10-60 s and its KDE-NLL 0.07-0.25 nats worse (the 1 Hz last
step is a poor base: the constant velocity from it is 1.5x the MLP's error at 10 s, which the
network must learn to undo); on the small sides pooled 0.593 / 1.663 m against 0.627 / 1.621
(0.946 / 1.026x: better at 4.8 s, worse at 12 s). The MLP with --target cv (chosen on nothing):
ATC 1.034-1.004x today's MLP, small sides 0.983 / 0.996x.

    experiments/forecaster_tune_target.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_schedule; LHMP overrides BUILD_DIR's binary; NEMO_MAP the ATC
validation map). Writes OUT_DIR/target_choice.json.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.forecaster_tune_schedule import (SCENES, SEEDS, pooled,  # noqa: E402
                                                  run_and_judge, seed_mean, train_and_score)

CANDIDATES = {"s0": [], "cvt": ["--target", "cv"]}


def mlp_runs(lhmp, out):
    """The MLP, today's and with --target cv, on both sides: (atc, small) score dicts."""
    _, fit_side, val_side, _ = common.atc_validation_sides(lhmp, out)
    shared = ["--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20"]
    atc, small = {}, {s: {} for s in SCENES}
    for name, extra in (("mlp", []), ("mlpcvt", ["--target", "cv"])):
        atc[name] = train_and_score(
            lhmp, out, f"atc_{name}_seed0", ["--kind", "mlp", *extra, *fit_side, *shared],
            [*val_side, "--config", "configs/atc/forecaster.yaml"], 0)
        for scene in SCENES:
            data = common.sgan(common.training_persons(scene, f"{out}/data/{scene}.txt"))
            fit, val = [*data, *common.persons("train")], [*data, *common.persons("test")]
            for seed in SEEDS:
                small[scene][f"{name}_seed{seed}"] = train_and_score(
                    lhmp, out, f"{scene}_{name}_seed{seed}", ["--kind", "mlp", *extra, *fit], val,
                    seed)
    return atc, small


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_schedule", positional=True)
    atc, small, hz, small_sum, verdicts, _ = run_and_judge(
        lhmp, out, CANDIDATES, mlp_small=False)
    v = verdicts["cvt"]
    small_mean = common.mean(v["small_ratios"])
    eligible = v["eligible"] and v["atc_mean_ratio_30_60"] <= 1.01
    chosen = "cvt" if eligible and (v["atc_mean_ratio_30_60"] <= 0.99 or small_mean <= 0.97) \
        else None
    print(f"cvt: ATC 30-60 s ratio {v['atc_mean_ratio_30_60']:.4f} (<= 1.01 to be eligible, "
          f"<= 0.99 to be chosen), small sides mean ratio {small_mean:.4f} (<= 0.97 to be chosen)"
          f": {'eligible' if eligible else 'not eligible'}")
    matc, msmall = mlp_runs(lhmp, out)
    mix_atc = seed_mean(atc, "s0", "ade")
    print("MLP on ATC validation (seed 0), point ADE: today "
          + " / ".join(f"{x:.3f}" for x in matc["mlp"]["ade"]) + ", --target cv "
          + " / ".join(f"{x:.3f}" for x in matc["mlpcvt"]["ade"]) + "; ratio "
          + " / ".join(f"{x / y:.4f}" for x, y in zip(matc["mlpcvt"]["ade"], matc["mlp"]["ade"])))
    for name in ("s0", "cvt"):
        print(f"mixture {name} / today's MLP on ATC validation: " + " / ".join(
            f"{x / y:.4f}" for x, y in zip(seed_mean(atc, name, "ade"), matc["mlp"]["ade"])))
    msum = {n: [pooled(msmall, n, "ade", i) for i in range(2)] for n in ("mlp", "mlpcvt")}
    for name, val in [("mixture s0", small_sum["s0"]["ade"]), ("mixture cvt", small_sum["cvt"]["ade"]),
                      ("MLP", msum["mlp"]), ("MLP --target cv", msum["mlpcvt"])]:
        print(f"small sides pooled {name}: point ADE " + " / ".join(f"{x:.3f}" for x in val)
              + " m; / today's MLP " + " / ".join(f"{x / y:.4f}" for x, y in zip(val, msum["mlp"])))
    common.write_json(f"{out}/target_choice.json", {
        "chosen": chosen, "eligible": eligible, "verdicts": verdicts, "small_mean_ratio": small_mean,
        "atc": atc, "small": small, "small_pooled": small_sum, "mlp_atc": matc,
        "mlp_small": msmall, "mlp_small_pooled": msum, "mixture_atc_mean": mix_atc,
        "horizons_s": hz})
    print(f"chosen: {chosen or 'nothing (offsets from the last position stay)'}")


if __name__ == "__main__":
    main()
