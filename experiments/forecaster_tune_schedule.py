#!/usr/bin/env python3
"""The mixture forecaster's learning-rate schedule and depth, chosen on validation (issue 40's
point-ADE goals; docs/forecaster.md "learning-rate schedule"). Every model so far trained at a
constant Adam step of 1e-3, the MLP peer's; a learning rate that decays to nearly 0 by the last
step (`lhmp train-forecaster --lr-schedule cosine`) ends the training in a minimum instead of
around one, and a third hidden layer (`--hidden-layers 3`, about 1.2x the compute) gives the
network more depth to combine the map's answers with the track. No test split is read
(common.tuning refuses one).

Validation, two sides:
  - ATC: the split, map and scoring of experiments/forecaster_tune_modes.py (ATC *_train files,
    id % 7 != 0 fit, id % 7 == 0 scored; the NeMo validation map; configs/atc/lhmp.yaml's grid,
    the ATC bounds, today's defaults otherwise, seeds 0 and 1, 2 threads; scored with
    configs/atc/forecaster.yaml, seed 42);
  - small recordings: the training persons of the five ETH/UCY scenes of
    experiments/forecaster_tune_steps.py (id % 7 != 0 fit, id % 7 == 0 scored, the no-config
    path, seeds 0 and 1), pooled over their windows.
Reported beside them, chosen on nothing: the built-in MLP (`--kind mlp`, the peer's constant
rate; seed 0 on ATC, seeds 0 and 1 on the small sides).

The rule, fixed before any of its numbers existed (01:38 UTC, 2026-12-25):
  - candidates: `cosine` (--lr-schedule cosine) and `cosine3` (--lr-schedule cosine
    --hidden-layers 3), against today's constant rate with 2 hidden layers;
  - per model the point ADE, KDE-NLL and minADE20 per horizon, the mean over the two seeds;
    ratios to today's;
  - eligible: on ATC the KDE-NLL at no horizon more than 0.05 nats above today's, the mean
    point-ADE ratio over 10 and 20 s at most 1.00 and the validation fit's training at most
    1.3x today's wall time (mean of the seeds; the 3-minute goal on the whole split); on the
    small sides the pooled point-ADE ratio at 4.8 s and at 12 s each at most 1.01 and the pooled
    KDE-NLL at neither more than 0.10 nats above today's;
  - chosen: the eligible candidate with the lowest mean ATC point-ADE ratio over 30-60 s, if that
    is at most 0.99; it becomes the mixture's default (`lhmp train-forecaster --map` and Python
    where not given, `lhmp calibrate`'s step 7); the MLP keeps the peer's constant rate. If none,
    nothing changes and both are options.

Chose (2026-12-25): nothing; the constant rate and 2 hidden layers stay, --lr-schedule cosine and
--hidden-layers options. Neither candidate is eligible. ATC validation, 10-60 s, mean of seeds 0
and 1: cosine point ADE 1.010-1.020x today's and KDE-NLL 0.05-0.12 nats worse; cosine3 0.994-
1.002x (30-60 s 0.999) and KDE-NLL 0.05-0.27 worse. On the small sides both are far worse at 4.8 s
(pooled 0.873 and 0.889 m against 0.627: the decay stops training after a few hundred steps). The
decayed rate fits the training windows more closely and generalises less: a constant rate's noise
is a regulariser here. Today's mixture / the MLP (seed 0) on ATC validation: 0.976-0.988x.

    experiments/forecaster_tune_schedule.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_schedule; LHMP overrides BUILD_DIR's binary). NEMO_MAP: the
ATC validation NeMo map (trained into OUT_DIR where not given). Models, maps and scores already
in OUT_DIR are kept (the small sides' maps and today's models are those of
experiments/forecaster_tune_steps.py's run, file names `SCENE.nemo`, `SCENE_s0_seedS.lhmpf`,
`SCENE_mlp_seedS.lhmpf`, copied in where present). Writes OUT_DIR/choice.json.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

SCENES = ("biwi_eth", "biwi_hotel", "crowds_zara01", "crowds_zara02", "students003")
SEEDS = (0, 1)
CANDIDATES = {"s0": [], "cosine": ["--lr-schedule", "cosine"],
              "cosine3": ["--lr-schedule", "cosine", "--hidden-layers", "3"]}


def scores(js):
    hs = common.load_json(js)["horizons"]
    return {"horizons_s": [h["horizon_s"] for h in hs], "n": [h["n"] for h in hs],
            "ade": [h["by_point_prediction"]["model"]["ade_mean"]
                    if "model" in h.get("by_point_prediction", {}) else h["ade_mean"] for h in hs],
            "min_ade": [h.get("ade_min_k") for h in hs],
            "kde_nll": [h.get("kde_nll_mean") for h in hs]}


def train_and_score(lhmp, out, name, train_args, predict_args, seed):
    model, timing, js = (f"{out}/{name}.lhmpf", f"{out}/{name}.train_time.json",
                         f"{out}/{name}.json")
    if not os.path.isfile(model):
        common.write_json(timing, common.timed_run(
            [lhmp, "train-forecaster", *train_args, "--threads", "2", "--seed", str(seed),
             "--quiet", "--out", model]))
    if not os.path.isfile(js):
        common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", model,
                    *predict_args, "--seed", "42", "--threads", "2", "--json", js, "--quiet"])
    r = scores(js)
    r["train_time"] = common.load_json(timing) if os.path.isfile(timing) else None
    return r


def seed_mean(res, name, key, seeds=SEEDS):
    return [common.mean(v) for v in zip(*[res[f"{name}_seed{s}"][key] for s in seeds])]


def pooled(res, name, key, idx):
    """The window-weighted mean of KEY at horizon index IDX over SCENES, mean over SEEDS."""
    return common.scene_pooled(res, name, key, idx, SCENES, SEEDS)


def run_candidates(lhmp, out, candidates, mlp_small=False, with_map=True):
    """Train (where missing) and score every candidate of CANDIDATES-like dict on both sides, seeds
    SEEDS: (atc, small) as the studies read them; with mlp_small the MLP on the small sides too;
    without with_map no --map is given (candidates with --zero-map-inputs)."""
    _, fit_side, val_side, nemo = common.atc_validation_sides(lhmp, out)
    atc_map = ["--map", nemo] if with_map else []
    shared = ["--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60", "80", "-40", "20"]
    atc, small = {}, {s: {} for s in SCENES}
    for cand, extra in candidates.items():
        for seed in SEEDS:
            atc[f"{cand}_seed{seed}"] = train_and_score(
                lhmp, out, f"atc_{cand}_seed{seed}", [*atc_map, *extra, *fit_side, *shared],
                [*atc_map, *val_side, "--config", "configs/atc/forecaster.yaml"], seed)
    for scene in SCENES:
        data = common.sgan(common.training_persons(scene, f"{out}/data/{scene}.txt"))
        fit, val = [*data, *common.persons("train")], [*data, *common.persons("test")]
        m = ["--map", f"{out}/{scene}.nemo"] if with_map else []
        for cand, extra in candidates.items():
            for seed in SEEDS:
                small[scene][f"{cand}_seed{seed}"] = train_and_score(
                    lhmp, out, f"{scene}_{cand}_seed{seed}", [*m, *extra, *fit], [*m, *val], seed)
        for seed in SEEDS if mlp_small else ():
            small[scene][f"mlp_seed{seed}"] = train_and_score(
                lhmp, out, f"{scene}_mlp_seed{seed}", ["--kind", "mlp", *fit], val, seed)
    return atc, small


def print_atc(atc, candidates):
    """The ATC validation table of point ADE, minADE20 and KDE-NLL (mean over the seeds)."""
    hz = atc[f"{next(iter(candidates))}_seed{SEEDS[0]}"]["horizons_s"]
    rows = [[f"{c} {label}", *[f"{v:.3f}" for v in seed_mean(atc, c, key)]]
            for c in candidates for key, label in (("ade", "point ADE"), ("min_ade", "minADE20"),
                                                   ("kde_nll", "KDE-NLL"))]
    print("ATC validation (mean over seeds 0, 1)")
    print("\n".join(common.table(["model / horizon", *[f"{h:g} s" for h in hz]], rows)))
    return hz


def verdict(atc, small_sum, cand, base_wall):
    """The rule's eligibility of candidate CAND against today's ("s0"): ATC ratios and KDE-NLL
    excess (means of the seeds), training wall time, the small sides' pooled ratios (printed)."""
    r = [x / y for x, y in zip(seed_mean(atc, cand, "ade"), seed_mean(atc, "s0", "ade"))]
    excess = [x - y for x, y in zip(seed_mean(atc, cand, "kde_nll"), seed_mean(atc, "s0", "kde_nll"))]
    wall = common.mean([atc[f"{cand}_seed{s}"]["train_time"]["wall_s"] for s in SEEDS
                        if atc[f"{cand}_seed{s}"]["train_time"]])
    sr = [x / y for x, y in zip(small_sum[cand]["ade"], small_sum["s0"]["ade"])]
    sx = [x - y for x, y in zip(small_sum[cand]["kde_nll"], small_sum["s0"]["kde_nll"])]
    short, long_ = common.mean(r[:2]), common.mean(r[2:])
    ok = (max(excess) <= 0.05 and short <= 1.00 and wall <= 1.3 * base_wall
          and all(v <= 1.01 for v in sr) and all(v <= 0.10 for v in sx))
    print(f"{cand}: ATC point ADE ratios " + " / ".join(f"{v:.4f}" for v in r)
          + f" (10-20 s {short:.4f} <= 1.00; 30-60 s {long_:.4f}), KDE-NLL excess "
          + " / ".join(f"{e:+.3f}" for e in excess)
          + f" (<= 0.05), training {wall:.1f} s against {base_wall:.1f} (<= 1.3x); small sides "
          + " / ".join(f"{x:.3f}" for x in small_sum[cand]["ade"]) + " m, ratios "
          + " / ".join(f"{v:.4f}" for v in sr) + " (<= 1.01), KDE-NLL "
          + " / ".join(f"{e:+.3f}" for e in sx) + f" (<= 0.10): {'eligible' if ok else 'not'}")
    return {"atc_ratios": r, "atc_kde_nll_excess": excess, "atc_mean_ratio_10_20": short,
            "atc_mean_ratio_30_60": long_, "train_wall_s": wall, "baseline_train_wall_s": base_wall,
            "small_ratios": sr, "small_kde_nll_excess": sx, "eligible": ok}


def choose(verdicts):
    """The eligible candidate with the lowest mean ATC ratio over 30-60 s, if at most 0.99."""
    eligible = [c for c, v in verdicts.items() if v["eligible"]]
    best = min(eligible, key=lambda c: verdicts[c]["atc_mean_ratio_30_60"]) if eligible else None
    return best if best and verdicts[best]["atc_mean_ratio_30_60"] <= 0.99 else None


def judge(atc, small, candidates):
    """Every candidate but the first (today's, "s0") against it by `verdict`, and the `choose`n
    one: (small sides pooled point ADE and KDE-NLL per candidate, verdicts, chosen or None)."""
    base_wall = common.mean([atc[f"s0_seed{s}"]["train_time"]["wall_s"] for s in SEEDS
                             if atc[f"s0_seed{s}"]["train_time"]])
    small_sum = {c: {k: [pooled(small, c, k, i) for i in range(2)] for k in ("ade", "kde_nll")}
                 for c in candidates}
    verdicts = {c: verdict(atc, small_sum, c, base_wall) for c in list(candidates)[1:]}
    return small_sum, verdicts, choose(verdicts)


def run_and_judge(lhmp, out, candidates, mlp_small=False):
    """The later studies' common start on these sides: every candidate trained and scored
    (run_candidates), the ATC table printed (print_atc) and judged against today's (judge):
    (atc, small, horizons, small sides pooled, verdicts, chosen or None)."""
    atc, small = run_candidates(lhmp, out, candidates, mlp_small=mlp_small)
    hz = print_atc(atc, candidates)
    return (atc, small, hz, *judge(atc, small, candidates))


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_schedule", positional=True)
    atc, small = run_candidates(lhmp, out, CANDIDATES, mlp_small=True)
    _, fit_side, val_side, _ = common.atc_validation_sides(lhmp, out)
    atc["mlp_seed0"] = train_and_score(
        lhmp, out, "atc_mlp_seed0",
        ["--kind", "mlp", *fit_side, "--config", "configs/atc/lhmp.yaml", "--scale-bounds", "-60",
         "80", "-40", "20"], [*val_side, "--config", "configs/atc/forecaster.yaml"], 0)
    hz = atc["s0_seed0"]["horizons_s"]
    rows = []
    for name in [*CANDIDATES, "mlp"]:
        seeds = (0,) if name == "mlp" else SEEDS
        for key, label in (("ade", "point ADE"), ("min_ade", "minADE20"), ("kde_nll", "KDE-NLL")):
            if name == "mlp" and key != "ade":
                continue
            rows.append([f"{name} {label}", *[f"{v:.3f}" for v in seed_mean(atc, name, key, seeds)]])
    print("ATC validation (mean over seeds 0, 1; the MLP seed 0)")
    print("\n".join(common.table(["model / horizon", *[f"{h:g} s" for h in hz]], rows)))
    base_ade = seed_mean(atc, "s0", "ade")
    base_wall = common.mean([atc[f"s0_seed{s}"]["train_time"]["wall_s"] for s in SEEDS
                             if atc[f"s0_seed{s}"]["train_time"]])
    small_sum = {name: {key: [pooled(small, name, key, i) for i in range(2)]
                        for key in ("ade", "kde_nll", "min_ade") if name != "mlp" or key == "ade"}
                 for name in [*CANDIDATES, "mlp"]}
    for name, v in small_sum.items():
        print(f"small sides pooled {name}: point ADE " + " / ".join(f"{x:.3f}" for x in v["ade"])
              + ("" if name == "mlp" else ", KDE-NLL " + " / ".join(f"{x:.3f}" for x in v["kde_nll"])
                 + ", minADE20 " + " / ".join(f"{x:.3f}" for x in v["min_ade"])))
    verdicts = {cand: verdict(atc, small_sum, cand, base_wall) for cand in list(CANDIDATES)[1:]}
    chosen = choose(verdicts)
    mlp = atc["mlp_seed0"]["ade"]
    print("mixture / MLP on ATC validation (point ADE, chosen on nothing): today "
          + " / ".join(f"{x / y:.4f}" for x, y in zip(base_ade, mlp)) + "; "
          + "; ".join(f"{c} " + " / ".join(f"{x / y:.4f}" for x, y in
                                            zip(seed_mean(atc, c, "ade"), mlp))
                      for c in list(CANDIDATES)[1:]))
    common.write_json(f"{out}/choice.json", {"chosen": chosen, "verdicts": verdicts,
                                             "atc": atc, "small": small, "small_pooled": small_sum,
                                             "horizons_s": hz})
    print(f"chosen: {chosen or 'nothing (the constant rate and 2 hidden layers stay)'}")


if __name__ == "__main__":
    main()
