#!/usr/bin/env python3
"""An ensemble of two mixture forecasters (issue 40's point-ADE goals; docs/forecaster.md
"Ensembles"), chosen on validation. Two trainings of the same settings with seeds 0 and 1 differ
by up to 2.5 % in ATC validation point ADE at 60 s (experiments/forecaster_tune_schedule.py);
served together (`lhmp predict --forecaster A --forecaster B`: the equal-weight mixture of the two densities,
the mean of the two point forecasts) the seeds' errors partly cancel. No test split is read
(common.tuning refuses one).

Validation: the two sides of experiments/forecaster_tune_schedule.py, with its models (today's
defaults, seeds 0 and 1; the MLP seeds 0 and 1): the ATC split (id % 7 != 0 fit, id % 7 == 0
scored, the NeMo validation map, configs/atc/forecaster.yaml, seed 42) and the training persons of
the five ETH/UCY scenes (the no-config path, pooled over their windows).
Reported beside them, chosen on nothing: the ensemble of the two MLPs.

The rule, fixed before any of its numbers existed (02:01 UTC, 2026-12-25):
  - candidate: the ensemble of seeds 0 and 1 of today's mixture, against the mean of the two
    single models' scores (per horizon);
  - adopted as `lhmp train-forecaster`'s default for the mixture (two members in one model file,
    trained one after the other, seeds s and s + 1) if on ATC the mean point-ADE ratio over
    30-60 s is at most 0.98 and over 10-20 s at most 1.00, the KDE-NLL at no horizon more than
    0.05 nats above the singles' mean, and on the small sides the pooled point-ADE ratios at 4.8
    and 12 s each at most 1.00 and the KDE-NLL at neither more than 0.10 above; and if training
    two members stays within the issue's time goals (the ATC split under 3 minutes on 2 cores,
    checked on the whole split before adoption). Otherwise an ensemble stays an option of
    `lhmp predict` (or is dropped).

Chose (2026-12-25): nothing; one model stays the default, the ensemble a serving option. ATC:
point ADE 0.986 / 0.986 / 0.987 / 0.989 / 0.991 / 0.992x the singles' mean (30-60 s 0.989, rule
0.98), KDE-NLL -0.11 to +0.04 nats, minADE20 0.97-0.99x; small sides 0.990 / 0.995x, KDE-NLL
-0.16 / +0.20 (the 12 s one over 0.10). Two MLPs gain alike (ATC 0.991-0.994x): the ensemble
does not widen the map-conditioned mixture's lead over the MLP (0.973-0.982x against the MLP
ensemble, 0.965-0.973x against a single MLP).

    experiments/forecaster_tune_ensemble.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_schedule: the schedule study's folder, whose models it reads;
LHMP overrides BUILD_DIR's binary; NEMO_MAP the ATC validation map). Writes
OUT_DIR/ensemble_choice.json.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.forecaster_tune_schedule import scores  # noqa: E402

SCENES = ("biwi_eth", "biwi_hotel", "crowds_zara01", "crowds_zara02", "students003")


def predict(lhmp, js, models, args):
    if not os.path.isfile(js):
        common.run([lhmp, "predict", "--predictor", "forecaster",
                    *[a for m in models for a in ("--forecaster", m)], *args, "--seed", "42",
                    "--threads", "2", "--json", js, "--quiet"])
    return scores(js)


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_schedule", positional=True)
    _, fit_side, val_side, nemo = common.atc_validation_sides(lhmp, out)
    mlp1 = f"{out}/atc_mlp_seed1.lhmpf"
    if not os.path.isfile(mlp1):
        common.run([lhmp, "train-forecaster", "--kind", "mlp", *fit_side, "--config",
                    "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20",
                    "--threads", "2", "--seed", "1", "--quiet", "--out", mlp1])
    cfg = ["--config", "configs/atc/forecaster.yaml"]
    atc = {}
    for name in ("s0", "mlp"):
        models = [f"{out}/atc_{name}_seed{s}.lhmpf" for s in (0, 1)]
        extra = ["--map", nemo] if name == "s0" else []
        atc[f"{name}_single0"] = predict(lhmp, f"{out}/atc_{name}_seed0.json", models[:1],
                                         [*extra, *val_side, *cfg])
        atc[f"{name}_single1"] = predict(lhmp, f"{out}/atc_{name}_seed1.json", models[1:],
                                         [*extra, *val_side, *cfg])
        atc[f"{name}_ens"] = predict(lhmp, f"{out}/atc_{name}_ens01.json", models,
                                     [*extra, *val_side, *cfg])
    small = {}
    for scene in SCENES:
        data = common.sgan(common.training_persons(scene, f"{out}/data/{scene}.txt"))
        val = [*data, *common.persons("test")]
        for name in ("s0", "mlp"):
            models = [f"{out}/{scene}_{name}_seed{s}.lhmpf" for s in (0, 1)]
            extra = ["--map", f"{out}/{scene}.nemo"] if name == "s0" else []
            for s in (0, 1):
                small[(scene, f"{name}_single{s}")] = predict(
                    lhmp, f"{out}/{scene}_{name}_seed{s}.json", models[s:s + 1], [*extra, *val])
            small[(scene, f"{name}_ens")] = predict(lhmp, f"{out}/{scene}_{name}_ens01.json",
                                                    models, [*extra, *val])

    def singles(r, name, key):
        return [common.mean([a, b]) for a, b in zip(r[f"{name}_single0"][key],
                                                    r[f"{name}_single1"][key])]

    def pooled(name, key, idx):
        rows = [small[(s, name)] for s in SCENES]
        return sum(r[key][idx] * r["n"][idx] for r in rows) / sum(r["n"][idx] for r in rows)

    hz = atc["s0_ens"]["horizons_s"]
    rows = []
    for name in ("s0", "mlp"):
        rows.append([f"{name} singles (mean)", *[f"{v:.3f}" for v in singles(atc, name, "ade")]])
        rows.append([f"{name} ensemble", *[f"{v:.3f}" for v in atc[f"{name}_ens"]["ade"]]])
    rows.append(["s0 singles KDE-NLL", *[f"{v:.3f}" for v in singles(atc, "s0", "kde_nll")]])
    rows.append(["s0 ensemble KDE-NLL", *[f"{v:.3f}" for v in atc["s0_ens"]["kde_nll"]]])
    rows.append(["s0 singles minADE20", *[f"{v:.3f}" for v in singles(atc, "s0", "min_ade")]])
    rows.append(["s0 ensemble minADE20", *[f"{v:.3f}" for v in atc["s0_ens"]["min_ade"]]])
    print("ATC validation, point ADE [m] unless said")
    print("\n".join(common.table(["model / horizon", *[f"{h:g} s" for h in hz]], rows)))
    r = [e / s for e, s in zip(atc["s0_ens"]["ade"], singles(atc, "s0", "ade"))]
    excess = [e - s for e, s in zip(atc["s0_ens"]["kde_nll"], singles(atc, "s0", "kde_nll"))]
    small_single = {k: [common.mean([pooled(f"s0_single{s}", k, i) for s in (0, 1)])
                        for i in range(2)] for k in ("ade", "kde_nll")}
    small_ens = {k: [pooled("s0_ens", k, i) for i in range(2)] for k in ("ade", "kde_nll")}
    sr = [e / s for e, s in zip(small_ens["ade"], small_single["ade"])]
    sx = [e - s for e, s in zip(small_ens["kde_nll"], small_single["kde_nll"])]
    mlp_small = {"single": [common.mean([pooled(f"mlp_single{s}", "ade", i) for s in (0, 1)])
                            for i in range(2)],
                 "ens": [pooled("mlp_ens", "ade", i) for i in range(2)]}
    ok = (common.mean(r[2:]) <= 0.98 and common.mean(r[:2]) <= 1.00 and max(excess) <= 0.05
          and all(v <= 1.00 for v in sr) and all(v <= 0.10 for v in sx))
    print("ensemble / singles on ATC: " + " / ".join(f"{v:.4f}" for v in r)
          + f" (30-60 s {common.mean(r[2:]):.4f} <= 0.98; 10-20 s {common.mean(r[:2]):.4f} <= 1.00)"
          + ", KDE-NLL " + " / ".join(f"{e:+.3f}" for e in excess) + " (<= 0.05)")
    print("small sides pooled: singles " + " / ".join(f"{v:.3f}" for v in small_single["ade"])
          + ", ensemble " + " / ".join(f"{v:.3f}" for v in small_ens["ade"])
          + " (ratios " + " / ".join(f"{v:.4f}" for v in sr) + " <= 1.00), KDE-NLL "
          + " / ".join(f"{e:+.3f}" for e in sx) + " (<= 0.10); MLP singles "
          + " / ".join(f"{v:.3f}" for v in mlp_small["single"]) + ", MLP ensemble "
          + " / ".join(f"{v:.3f}" for v in mlp_small["ens"]))
    mlp_ens = atc["mlp_ens"]["ade"]
    print("mixture ensemble / MLP ensemble on ATC (chosen on nothing): "
          + " / ".join(f"{a / b:.4f}" for a, b in zip(atc["s0_ens"]["ade"], mlp_ens))
          + "; mixture ensemble / single MLP (mean of seeds): "
          + " / ".join(f"{a / b:.4f}" for a, b in zip(atc["s0_ens"]["ade"],
                                                      singles(atc, "mlp", "ade"))))
    common.write_json(f"{out}/ensemble_choice.json", {
        "adopt": ok, "atc_ratios": r, "atc_kde_nll_excess": excess, "small_ratios": sr,
        "small_kde_nll_excess": sx, "small_single": small_single, "small_ens": small_ens,
        "mlp_small": mlp_small, "atc": atc,
        "small": {f"{k[0]}/{k[1]}": v for k, v in small.items()}})
    print("verdict: " + ("adopt (check the training time on the whole split)" if ok
                         else "not adopted as the default"))


if __name__ == "__main__":
    main()
