#!/usr/bin/env python3
"""Whether the forecaster reads the last position itself, or knows the place only through the
map (issue 40's point-ADE and map goals), chosen on validation. Every model so far has the last
observed position among its inputs, as the peer has; with it the network can learn where people
go from the coordinates alone, and the map's answers add little (ATC test: 2.3 % at 60 s against
the zero-map retraining). `lhmp train-forecaster --position none` holds those two inputs at 0:
what the network knows of the place comes through the map, and what it learns of motion is not
tied to the recording's coordinates (fewer inputs to overfit on a small recording). No test split
is read (common.tuning refuses one).

Validation: the two sides of experiments/forecaster_tune_schedule.py with its folder, maps and
today's models (ATC: the split, the NeMo validation map, configs/atc/forecaster.yaml, seeds 0 and
1; the five ETH/UCY training sides, the no-config path, seeds 0 and 1, pooled).

The rule, fixed before any of its numbers existed (05:59 UTC, 2026-12-25):
  - candidate: `nopos` (--position none), against today's mixture (s0);
  - eligible: the eligibility of experiments/forecaster_tune_schedule.py (its `verdict`: on ATC
    the KDE-NLL at no horizon more than 0.05 nats above today's, the mean point-ADE ratio over
    10 and 20 s at most 1.00, training at most 1.3x; on the small sides the pooled point-ADE
    ratios at 4.8 and 12 s each at most 1.01 and the pooled KDE-NLL at neither more than 0.10
    above), and also the mean ATC point-ADE ratio over 30-60 s at most 1.01;
  - chosen if eligible and either (a) the mean ATC ratio over 30-60 s is at most 0.99 or the
    mean of the small sides' two pooled ratios is at most 0.97, or (b) both of those means are
    at most 1.00 and, on ATC validation, the candidate's zero-map retraining (`nopos_zero`:
    --position none --zero-map-inputs, seeds 0 and 1) is at least 1.05x its point ADE at 60 s
    (seed means): no worse anywhere, and its knowledge of the place demonstrably comes from the
    map, which is what makes a model that serves with any map of its kind. A choice becomes the
    mixture's default (`lhmp train-forecaster --map` and Python where not given, `lhmp
    calibrate`'s step 7); the MLP keeps the peer's inputs. If not chosen, nothing changes and
    --position none stays an option.
Reported beside it, chosen on nothing: today's zero-map retraining (`zero`, seeds 0 and 1) on
ATC validation, so that both map gains are measured alike, and the small sides' zero-map
retrainings of both.

Chose (2026-12-25): nothing; the position stays an input, --position none an option. Not
eligible: on ATC validation (mean of seeds 0 and 1) nopos's point ADE is 1.067 / 1.130 / 1.144 /
1.115 / 1.092 / 1.072x today's at 10-60 s (1.292 / 2.463 / 3.449 / 4.760 / 6.157 / 7.493 m) and its
KDE-NLL 0.25-0.48 nats worse; small sides pooled 0.630 / 1.694 m against 0.627 / 1.621 (1.005 /
1.045x). Reported, chosen on nothing: without the position the map carries most of what the
network knows of the place (its zero-map retraining is 1.154-1.196x nopos, 1.161x at 60 s), but
less than the coordinates themselves; with them the map adds 0.0-2.1 % (zero-map / today's 1.000
/ 1.000 / 1.008 / 1.010 / 1.013 / 1.021x). On the small sides the zero-map retrainings are ahead of
both (today's 0.597 / 1.549 m, nopos's 0.615 / 1.664).

    experiments/forecaster_tune_position.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_schedule; LHMP overrides BUILD_DIR's binary; NEMO_MAP the ATC
validation map). Writes OUT_DIR/position_choice.json.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.forecaster_tune_schedule import (pooled, run_and_judge,  # noqa: E402
                                                  run_candidates, seed_mean)

CANDIDATES = {"s0": [], "nopos": ["--position", "none"]}
ZERO = {"zero": ["--zero-map-inputs"], "nopos_zero": ["--zero-map-inputs", "--position", "none"]}


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_schedule", positional=True)
    atc, small, hz, small_sum, verdicts, _ = run_and_judge(
        lhmp, out, CANDIDATES, mlp_small=False)
    v = verdicts["nopos"]
    small_mean = common.mean(v["small_ratios"])
    long_ = v["atc_mean_ratio_30_60"]
    eligible = v["eligible"] and long_ <= 1.01
    # The zero-map retrainings, scored without a map (they read none).
    zatc, zsmall = run_candidates(lhmp, out, ZERO, with_map=False)
    gains = {name: [z / m for z, m in zip(seed_mean(zatc, zname, "ade"), seed_mean(atc, name, "ade"))]
             for name, zname in (("s0", "zero"), ("nopos", "nopos_zero"))}
    gain60 = gains["nopos"][-1]
    a = long_ <= 0.99 or small_mean <= 0.97
    b = long_ <= 1.00 and small_mean <= 1.00 and gain60 >= 1.05
    chosen = "nopos" if eligible and (a or b) else None
    print(f"nopos: ATC 30-60 s ratio {long_:.4f} (<= 1.01 to be eligible), small sides mean ratio "
          f"{small_mean:.4f}; (a) {a}, (b) {b} (zero-map / with map at 60 s {gain60:.4f}, >= 1.05)"
          f": {'eligible' if eligible else 'not eligible'}")
    for name in ("s0", "nopos"):
        print(f"ATC validation, zero-map retraining / {name} (point ADE, seed means): "
              + " / ".join(f"{g:.4f}" for g in gains[name]))
    zsum = {n: [pooled(zsmall, n, "ade", i) for i in range(2)] for n in ZERO}
    for name, zname in (("s0", "zero"), ("nopos", "nopos_zero")):
        print(f"small sides pooled {name}: point ADE "
              + " / ".join(f"{x:.3f}" for x in small_sum[name]["ade"]) + f" m; {zname} "
              + " / ".join(f"{x:.3f}" for x in zsum[zname]) + " m")
    common.write_json(f"{out}/position_choice.json", {
        "chosen": chosen, "eligible": eligible, "clause_a": a, "clause_b": b,
        "verdicts": verdicts, "small_mean_ratio": small_mean, "map_gains_atc": gains,
        "atc": atc, "small": small, "small_pooled": small_sum, "zero_atc": zatc,
        "zero_small": zsmall, "zero_small_pooled": zsum, "horizons_s": hz})
    print(f"chosen: {chosen or 'nothing (the position stays an input)'}")


if __name__ == "__main__":
    main()
