#!/usr/bin/env python3
"""The mixture forecaster's training length on small recordings (`lhmp train-forecaster
--min-steps S`: at least S optimiser steps, more epochs where the 40 give fewer), chosen on
validation (issue 40's held-back goal, docs/forecaster.md "training length"). On a recording of
half an hour a training side has 1-12 mini-batches per epoch, so the issue's 40 epochs are 40-480
optimiser steps; on ATC (329 per epoch) they are 13 160. No test split is read (common.tuning
refuses one).

Validation: the training persons (the person split's training side) of the five ETH/UCY scenes
configs were chosen on (biwi_eth, biwi_hotel, crowds_zara01, crowds_zara02, students003); persons
with id % 7 != 0 train, id % 7 == 0 score. The no-config path the held-back check runs: `lhmp
train` without a config, `lhmp train-forecaster --map M` without a config (today's defaults,
seeds 0 and 1), `lhmp predict` without a config (seed 42). Also reported, chosen on nothing: the
built-in MLP (`--kind mlp`, the peer's 40 epochs, seeds 0 and 1).

The rule, fixed before any of its numbers existed (23:50 UTC, 2026-12-24):
  - candidates: S = 0 (today: 40 epochs), 2000 and 5000;
  - per candidate: the point ADE at 4.8 s and at 12 s pooled over the five scenes (the mean over
    their windows), the mean over the two seeds; r4.8 and r12 its ratios to S = 0's; the pooled
    KDE-NLL likewise;
  - chosen: among the candidates with r4.8 <= 1.00, r12 <= 1.00, a pooled KDE-NLL at neither
    horizon more than 0.05 nats above S = 0's and (r4.8 + r12) / 2 <= 0.98, the lowest
    (r4.8 + r12) / 2; it becomes the mixture's default (`lhmp train-forecaster` and Python where
    no epochs are given, `lhmp calibrate`'s step 7); if none, S = 0 stays and --min-steps is an
    option. Where S is below 40 epochs' steps (ATC: 13 160) the models stay byte for byte the same.
Amended at 23:54 UTC, while the first scene ran and before any candidate's number was read: a
candidate is eligible only if its training also takes at most 60 s wall on every scene (mean of
the two seeds; the issue's goal of at most a minute on one ETH/UCY scene).

Chose (2026-12-25): nothing new; 40 epochs stay the default and --min-steps an option. More steps
overfit the small sides: pooled point ADE 0.603 / 1.704 m at 4.8 / 12 s with S = 2000 and 0.624 /
1.799 with S = 5000 against 0.627 / 1.621 (ratios 0.962 / 1.051 and 0.995 / 1.109), KDE-NLL 2.3-6.6
nats higher (the spreads shrink onto the training windows); S = 5000 also took up to 88 s on
biwi_eth (with a checkpoint per epoch, the rule of then). The built-in MLP, 40 epochs: 0.571 /
1.512 m, ahead of every mixture (n = 119 / 42 windows pooled: few).

    experiments/forecaster_tune_steps.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_steps; LHMP overrides BUILD_DIR's binary). Models and scores
already in OUT_DIR are kept. Writes OUT_DIR/choice.json and prints the tables.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

SCENES = ("biwi_eth", "biwi_hotel", "crowds_zara01", "crowds_zara02", "students003")
STEPS = (0, 2000, 5000)
SEEDS = (0, 1)


def scores(js):
    hs = common.load_json(js)["horizons"]
    rule = "model"
    return {"horizons_s": [h["horizon_s"] for h in hs], "n": [h["n"] for h in hs],
            "ade": [h["by_point_prediction"][rule]["ade_mean"]
                    if rule in h.get("by_point_prediction", {}) else h["ade_mean"] for h in hs],
            "min_ade": [h.get("ade_min_k") for h in hs],
            "kde_nll": [h.get("kde_nll_mean") for h in hs]}


def run_scene(lhmp, out, scene):
    data = common.sgan(common.training_persons(scene, f"{out}/data/{scene}.txt"))
    fit, val = [*data, *common.persons("train")], [*data, *common.persons("test")]
    nemo = f"{out}/{scene}.nemo"
    if not os.path.isfile(nemo):
        common.run([lhmp, "train", *fit, "--out", nemo, "--threads", "2", "--quiet"])
    res = {}
    models = [(f"s{s}_seed{seed}", ["--min-steps", str(s)], True, seed)
              for s in STEPS for seed in SEEDS]
    models += [(f"mlp_seed{seed}", ["--kind", "mlp"], False, seed) for seed in SEEDS]
    for name, args, with_map, seed in models:
        model = f"{out}/{scene}_{name}.lhmpf"
        timing = f"{out}/{scene}_{name}.train_time.json"
        if not os.path.isfile(model):
            common.write_json(timing, common.timed_run(
                [lhmp, "train-forecaster", *(["--map", nemo] if with_map else []), *args, *fit,
                 "--threads", "2", "--seed", str(seed), "--quiet", "--out", model]))
        js = f"{out}/{scene}_{name}.json"
        if not os.path.isfile(js):
            common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", model,
                        *(["--map", nemo] if with_map else []), *val, "--seed", "42",
                        "--threads", "2", "--json", js, "--quiet"])
        res[name] = scores(js)
        res[name]["train_time"] = common.load_json(timing) if os.path.isfile(timing) else None
    return res


def pooled(res, name, key, idx):
    """The window-weighted mean of KEY at horizon index IDX over SCENES, mean over SEEDS."""
    return common.scene_pooled(res, name, key, idx, SCENES, SEEDS)


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_steps", positional=True)
    res = {scene: run_scene(lhmp, out, scene) for scene in SCENES}
    hz = res[SCENES[0]]["s0_seed0"]["horizons_s"]
    rows = []
    for scene in SCENES:
        for name, r in res[scene].items():
            rows.append([scene, name, *[f"{v:.3f}" for v in r["ade"]],
                         *["—" if v is None else f"{v:.3f}" for v in r["kde_nll"]], str(r["n"]),
                         f"{r['train_time']['wall_s']:.1f}" if r["train_time"] else "—"])
    print("\n".join(common.table(["scene", "model", *[f"ADE {h:g} s" for h in hz],
                                  *[f"KDE {h:g} s" for h in hz], "n", "train wall s"], rows)))
    summary = {}
    for name in [f"s{s}" for s in STEPS] + ["mlp"]:
        summary[name] = {"ade": [pooled(res, name, "ade", i) for i in range(len(hz))]}
        if name != "mlp":
            summary[name]["kde_nll"] = [pooled(res, name, "kde_nll", i) for i in range(len(hz))]
            summary[name]["min_ade"] = [pooled(res, name, "min_ade", i) for i in range(len(hz))]
    base = summary["s0"]
    verdicts, chosen = {}, None
    for s in STEPS[1:]:
        c = summary[f"s{s}"]
        r = [x / y for x, y in zip(c["ade"], base["ade"])]
        excess = [x - y for x, y in zip(c["kde_nll"], base["kde_nll"])]
        score = common.mean(r)
        slowest = max(common.mean([res[sc][f"s{s}_seed{seed}"]["train_time"]["wall_s"]
                                   for seed in SEEDS]) for sc in SCENES)
        ok = (all(v <= 1.0 for v in r) and all(e <= 0.05 for e in excess) and score <= 0.98
              and slowest <= 60.0)
        verdicts[s] = {"ratios": r, "kde_nll_excess": excess, "mean_ratio": score,
                       "slowest_training_wall_s": slowest, "eligible": ok}
        print(f"S = {s}: point ADE ratios " + " / ".join(f"{v:.4f}" for v in r)
              + f" (mean {score:.4f}, <= 0.98), KDE-NLL excess "
              + " / ".join(f"{e:+.3f}" for e in excess)
              + f", slowest training {slowest:.1f} s (<= 60): {'eligible' if ok else 'not'}")
    for name, v in summary.items():
        print(f"pooled {name}: point ADE " + " / ".join(f"{x:.3f}" for x in v["ade"])
              + ("" if name == "mlp" else ", KDE-NLL " + " / ".join(f"{x:.3f}" for x in v["kde_nll"])
                 + ", minADE20 " + " / ".join(f"{x:.3f}" for x in v["min_ade"])))
    eligible = [s for s, v in verdicts.items() if v["eligible"]]
    if eligible:
        chosen = min(eligible, key=lambda s: verdicts[s]["mean_ratio"])
    common.write_json(f"{out}/choice.json", {"chosen": chosen or 0, "verdicts": verdicts,
                                             "summary": summary, "rows": res, "horizons_s": hz})
    print(f"chosen: min_steps {chosen or '0 (today default stays)'}")


if __name__ == "__main__":
    main()
