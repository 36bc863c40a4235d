#!/usr/bin/env python3
"""The spread of futures on ATC, calibrated on validation persons (issue #35 "Calibration" and
"Distribution"): the forecaster's share of the k = 20 rollouts (`forecaster.pool_share`, or the
forecaster alone) and a temperature on its spreads (`forecaster.spread_scale`), for the pool of
configs/atc/lhmp_pool.yaml.

Validation persons only, as experiments/predictor_tune_pool.py: ids divisible by 7 of the *_train
files, one window per trajectory, free space, no --context-data, k = 20, seeds 42, 1 and 2. The
NeMo map (NEMO) is configs/atc/nemo.yaml trained on the other persons of the same files, the
forecaster (FORECASTER) `lhmp train-forecaster` with its defaults on those persons with that map;
no test file is read. Baselines on the same windows: --predictor cvm with configs/atc/lhmp.yaml
(deterministic), configs/atc/lhmp_cvm_noisy.yaml (calibrated) and
configs/atc/lhmp_cvm_noisy_cvmnoise.yaml (cvm-noise's σ).

The rule, fixed before any of its numbers was seen:
  candidates: the sampler alone (lhmp.yaml); pools with forecaster.pool_share s in 0.25, 0.5, 0.75
    and the forecaster alone (s = 1), each with forecaster.spread_scale c in 1, 0.85, 0.7, 0.55,
    the point forecast the forecaster's own (pool_point: model);
  the issue's ATC distribution goals, as conditions on the validation windows (mean over the three
    seeds), one cell per horizon 10..60 s:
    (a) KDE-NLL at least 1.5 nats below the lower of the two noisy CVMs';
    (b) minADE20 at most 0.80 x the lower of the two noisy CVMs';
    (c) the 50 % region holds 40-60 % of the truths and the 90 % region 80-95 %;
  chosen: among the candidates meeting every cell, the lowest J (`lhmp calibrate`'s objective
    against the deterministic and the calibrated noisy CVM); if none meets every cell, the one
    with the fewest unmet cells (of 6 + 6 + 12), ties by J.
Amended at 21:05 UTC on 2026-12-24, after the candidates above had been run with the default
(Gaussian) forecaster and before any run of the following: the same pools and the forecaster alone
with a second forecaster, FORECASTER2 (`lhmp train-forecaster --density correlated`, otherwise the
same training; experiments/forecaster_tune_correlated.py's model), at the same four scales, are
candidates too, under the same conditions and the same choice (the correlated density's marginals
are wider than the Gaussian's on validation, which a spread scale may undo).

Amended at 00:52 UTC on 2026-12-25, before any run of it: FORECASTER2 may instead be the model of
Laplace modes (`lhmp train-forecaster --density laplace`, otherwise FORECASTER's training; heavier
tails than the Gaussian's, for the 90 % regions the scale narrows), named by FORECASTER2_LABEL
(`laplace`; default `correlated`), at the same four scales and shares, under the same conditions and
the same choice. If a Laplace variant is chosen, configs/atc/lhmp_calibrated.yaml takes its share
and scale and says its model is trained with --density laplace.

Chose (2026-12-24): configs/atc/lhmp_calibrated.yaml, the Gaussian forecaster alone with
forecaster.spread_scale 0.55: 3 unmet cells, all at 10 s (KDE-NLL 1.02 nats below the better
noisy CVM, minADE20 0.88x, the 90 % region 0.74), J 1.017; its 50 % regions hold 45-56 % of the
truths, its 90 % ones 74-83 %. Next: scale 0.7 (5 cells), the pools (6-8 cells, the sampler alone 9; share 0.25 at
scale 1, configs/atc/lhmp_pool.yaml, J 0.922, 8), the correlated forecaster (at least 7).
Rerun with the forecaster of K = 6 modes, the default since 2026-12-24 (evening; without
FORECASTER2): the same choice, 3 unmet cells, all at 10 s (KDE-NLL 1.31 below, minADE20 0.81x,
the 90 % region 0.78), J 0.891; pools 6-7 cells, the forecaster alone at 1 / 0.85 / 0.7: 7 / 7 / 5.

Laplace modes (K = 6, the amendment of 2026-12-25): 3-8 unmet cells; at scale 0.55 the same three
10 s cells (KDE-NLL 1.25 nats below, minADE20 0.81x, the 90 % region 0.79) at J 0.914 against the
Gaussian's 0.891: the Gaussian config stays.

Amended at 00:54 UTC on 2026-12-25, after the Laplace run and before any run of this: FORECASTER2
may be the model of ten modes (`lhmp train-forecaster --modes 10`, otherwise FORECASTER's training;
experiments/forecaster_tune_modes_k10.py's model), FORECASTER2_LABEL `k10`, under the same
conditions and choice among all candidates (the Gaussian K = 6 ones included). If a K = 10 variant
is chosen, configs/atc/lhmp_calibrated.yaml takes its share and scale and says its model is
trained with --modes 10 (lhmp train-forecaster's default stays K = 6).
Chose (2026-12-25, the K = 10 run): the K = 10 forecaster alone at scale 0.55, now
configs/atc/lhmp_calibrated.yaml's model: 2 unmet cells (KDE-NLL 1.41 nats below the better noisy
CVM at 10 s, the 50 % region 0.62 at 60 s), J 0.842; its KDE-NLL 1.41-2.65 nats below, minADE20
0.50-0.76x, 50 % regions 53-62 %, 90 % regions 80-89 %. The Gaussian K = 6 one at 0.55: 3 cells, J
0.891; K = 10 at 1 / 0.85 / 0.7: 7 / 7 / 6; its pools 6-8.

Amended at 01:53 UTC on 2026-12-25, before any run of this: with FORECASTER2_LABEL k10 (and
EXPONENTS=1), the K = 10 forecaster alone is also a candidate with a per-horizon temperature
(`forecaster.spread_exponent` beta: step i of H served with spread_scale x (i / H)^-beta, so that
spread_scale holds at 60 s and beta > 0 widens the nearer steps), at spread_scale c in 0.45, 0.5,
0.55 and beta in 0, 0.1, 0.2, 0.3 (the c = 0.55, beta = 0 one is the candidate above), under the
same conditions and the same choice among all candidates. If one of these is chosen,
configs/atc/lhmp_calibrated.yaml takes its c and beta.
Chose (2026-12-25, the exponent run): the K = 10 forecaster alone at scale 0.45, beta 0: 2 unmet
cells (KDE-NLL 1.25 nats below the better noisy CVM and the 90 % region 0.77, both at 10 s), J 0.830
against 0.842 at 0.55 (2 cells too); six candidates left 2 cells. beta > 0 widens the 10 s
spread as meant (scale 0.5, beta 0.2: 10 s KDE-NLL 1.54 below, 90 % region 0.83) but costs the 10 s
minADE20 (0.84x) and, at 0.3, the 50 % regions. configs/atc/lhmp_calibrated.yaml's scale is 0.45.

Amended at 04:37 UTC on 2026-12-25, before any run of this: with FORECASTER2_LABEL k10 and
ENSEMBLE2 a second K = 10 model (the same training as FORECASTER2 with --seed 1), the two-member
ensemble (`lhmp predict --forecaster FORECASTER2 --forecaster ENSEMBLE2`: each rollout a draw of a
uniformly picked member, the point the members' mean) alone is also a candidate at spread_scale c
in 0.45, 0.5, 0.55 (beta 0), under the same conditions and the same choice among all candidates
(seed disagreement widens the density where one model is overconfident, as at 10 s). If one is
chosen, configs/atc/lhmp_calibrated.yaml takes its c and says it is served with two K = 10 models
of seeds 0 and 1.
Chose (2026-12-25, the ensemble run): nothing new; the K = 10 forecaster alone at 0.45 stays (2
cells). The ensembles have the lowest J (0.797 / 0.803 / 0.811 at 0.45 / 0.5 / 0.55; KDE-NLL 1.34
/ 1.40 / 1.46 below the better noisy CVM at 10 s, minADE20 0.70-0.73x there) but leave 3 / 4 / 4
cells: seed disagreement widens the 50 % regions past 0.60 (0.61-0.63 at 60 s, and at 20-30 s for
0.5 and 0.55), and the 10 s KDE-NLL cell stays open at every scale.

Amended at 04:40 UTC on 2026-12-25, after the ensemble run above and before any run of this: the
ensemble is wider than one model where the seeds disagree, too wide for the 50 % regions at 60 s
and still too narrow at 10 s, which a per-horizon temperature addresses. With ENSEMBLE2 and
EXPONENTS=1, the two-member ensemble alone is also a candidate at spread_scale c in 0.35, 0.4,
0.45 with beta in 0.1, 0.2, 0.3, under the same conditions and the same choice among all
candidates. If one is chosen, configs/atc/lhmp_calibrated.yaml takes its c and beta and says it is
served with two K = 10 models of seeds 0 and 1.
Chose (2026-12-25, the second ensemble run): the two-seed K = 10 ensemble alone at scale 0.35,
beta 0.3, the only candidate of all to meet every cell (KDE-NLL 1.50 / 2.08 / 2.33 / 2.31 / 2.52 /
2.66 nats below the better noisy CVM, minADE20 0.78 / 0.61 / 0.52 / 0.49 / 0.47 / 0.47x, 50 %
regions 0.57 / 0.59 / 0.58 / 0.55 / 0.55 / 0.57, 90 % 0.82 / 0.85 / 0.84 / 0.83 / 0.85 / 0.88), J
0.818; next, 1 cell each (the 10 s KDE-NLL): 0.35 with beta 0.2 (J 0.803) and 0.4 with 0.2
(0.811). configs/atc/lhmp_calibrated.yaml: spread_scale 0.35, spread_exponent 0.3, two models.

Usage:
  LHMP=build/apps/lhmp OUT=out/predictor_tune_spread NEMO=PATH.nemo FORECASTER=PATH.lhmpf \
    [FORECASTER2=SECOND.lhmpf [FORECASTER2_LABEL=correlated|laplace|k10 [EXPONENTS=1]
    [ENSEMBLE2=K10_SEED1.lhmpf]]] \
    experiments/predictor_tune_spread.py
Writes OUT/spread.json (every candidate's scores and unmet cells) and OUT/spread.md (the table).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

common.tuning()
LHMP, OUT = common.entry("out/predictor_tune_spread")
NEMO = common.env("NEMO", os.path.join(OUT, "nemo_val.nemo"))
FORECASTER = common.env("FORECASTER", os.path.join(OUT, "forecaster_val.lhmpf"))
FORECASTER2 = os.environ.get("FORECASTER2")  # a second density's model (optional)
FORECASTER2_LABEL = os.environ.get("FORECASTER2_LABEL", "correlated")
ENSEMBLE2 = os.environ.get("ENSEMBLE2")  # the amendment of 04:37 UTC, 2026-12-25
ENSEMBLE_SCALES = [0.45, 0.5, 0.55]
ENSEMBLE_EXPONENT_SCALES = [0.35, 0.4, 0.45]  # the amendment of 04:40 UTC, 2026-12-25
ENSEMBLE_EXPONENTS = [0.1, 0.2, 0.3]
SEEDS = ["42", "1", "2"]
TRAIN = common.atc_files("train")
FIT = common.persons("train", common.VALIDATION_MODULUS)
VAL = common.persons("test", common.VALIDATION_MODULUS)
SHARES = [0.25, 0.5, 0.75, 1.0]
SCALES = [1.0, 0.85, 0.7, 0.55]
EXPONENT_SCALES = [0.45, 0.5, 0.55]  # the amendment of 01:53 UTC, 2026-12-25
EXPONENTS = [0.0, 0.1, 0.2, 0.3]
KEYS = ("ade_mean", "ade_min_k", "kde_nll_mean", "kde_coverage_50", "kde_coverage_90")


def config(name, share=None, scale=1.0, model=None, exponent=0.0):
    with open(os.path.join(common.ROOT, "configs/atc/lhmp.yaml")) as f:
        text = f.read()
    type_ = "mod" if share is None else "forecaster" if share >= 1 else "pool"
    text = common.set_key(text, "predictor.type", type_)
    if type_ == "forecaster":  # its own point forecast, as the pools' pool_point: model
        text = common.set_key(text, "evaluation.point_prediction", "model")
    text = text.rstrip("\n") + "\nforecaster:\n  model: " + os.path.abspath(model or FORECASTER) + "\n"
    if type_ == "pool":
        text += f"  pool_share: {share}\n  pool_point: model\n"
    if scale != 1.0:
        text += f"  spread_scale: {scale}\n"
    if exponent != 0.0:
        text += f"  spread_exponent: {exponent}\n"
    path = os.path.join(OUT, "runs", name + ".yaml")
    common.atomic_write(path, text)
    return path


def predict(name, cfg, seed, extra):
    return common.cached_predict(LHMP, os.path.join(OUT, "runs", f"{name}_s{seed}.json"),
                                 [*extra, "--data", *TRAIN, *VAL, "--config", cfg, "--seed", seed])


def unmet(h, better):
    cells = []
    for x, b in zip(h, better):
        hz = f"{x['horizon_s']:g} s"
        if not x["kde_nll_mean"] <= b["kde_nll_mean"] - 1.5:
            cells.append(f"KDE-NLL {hz}")
        if not x["ade_min_k"] <= 0.80 * b["ade_min_k"]:
            cells.append(f"minADE {hz}")
        if not 0.40 <= x["kde_coverage_50"] <= 0.60:
            cells.append(f"50 % {hz}")
        if not 0.80 <= x["kde_coverage_90"] <= 0.95:
            cells.append(f"90 % {hz}")
    return cells


def main():
    os.makedirs(os.path.join(OUT, "runs"), exist_ok=True)
    common.atc_pool_models(LHMP, TRAIN, FIT, NEMO, FORECASTER)
    cvm = predict("cvm", "configs/atc/lhmp.yaml", "42", ["--predictor", "cvm"])
    noisy = predict("noisy", "configs/atc/lhmp_cvm_noisy.yaml", "42", ["--predictor", "cvm"])
    noisy2 = predict("noisy_cvmnoise", "configs/atc/lhmp_cvm_noisy_cvmnoise.yaml", "42",
                     ["--predictor", "cvm"])
    better = [{"kde_nll_mean": min(a["kde_nll_mean"], b["kde_nll_mean"]),
               "ade_min_k": min(a["ade_min_k"], b["ade_min_k"])} for a, b in zip(noisy, noisy2)]
    variants = [("sampler alone", config("sampler"))]
    for s in SHARES:
        for c in SCALES:
            label = ("forecaster alone" if s >= 1 else f"pool {s:g}") + f", scale {c:g}"
            variants.append((label, config(f"share_{s:g}_scale_{c:g}", s, c)))
    if FORECASTER2:
        for s in SHARES:
            for c in SCALES:
                label = (f"{FORECASTER2_LABEL} forecaster alone" if s >= 1
                         else f"pool {s:g} {FORECASTER2_LABEL}") + f", scale {c:g}"
                prefix = "corr" if FORECASTER2_LABEL == "correlated" else FORECASTER2_LABEL
                variants.append((label, config(f"{prefix}_share_{s:g}_scale_{c:g}", s, c,
                                               FORECASTER2)))
    if FORECASTER2 and FORECASTER2_LABEL == "k10" and os.environ.get("EXPONENTS") == "1":
        for c in EXPONENT_SCALES:
            for beta in EXPONENTS:
                if c == 0.55 and beta == 0:
                    continue  # the K = 10 forecaster alone at 0.55 above
                variants.append((f"k10 forecaster alone, scale {c:g}, exponent {beta:g}",
                                 config(f"k10_share_1_scale_{c:g}_exp_{beta:g}", 1.0, c,
                                        FORECASTER2, beta)))
    members = {}
    if FORECASTER2 and FORECASTER2_LABEL == "k10" and ENSEMBLE2:
        for c in ENSEMBLE_SCALES:
            cfg = config(f"k10_ensemble2_scale_{c:g}", 1.0, c, FORECASTER2)
            members[cfg] = ["--forecaster", FORECASTER2, "--forecaster", ENSEMBLE2]
            variants.append((f"k10 ensemble of seeds 0, 1, scale {c:g}", cfg))
        for c in ENSEMBLE_EXPONENT_SCALES if os.environ.get("EXPONENTS") == "1" else ():
            for beta in ENSEMBLE_EXPONENTS:
                cfg = config(f"k10_ensemble2_scale_{c:g}_exp_{beta:g}", 1.0, c, FORECASTER2, beta)
                members[cfg] = ["--forecaster", FORECASTER2, "--forecaster", ENSEMBLE2]
                variants.append((f"k10 ensemble of seeds 0, 1, scale {c:g}, exponent {beta:g}", cfg))
    results = []
    for label, cfg in variants:
        name = os.path.splitext(os.path.basename(cfg))[0]
        runs = [predict(name, cfg, s, ["--map", NEMO, *members.get(cfg, [])]) for s in SEEDS]
        per_h = [{"horizon_s": runs[0][i]["horizon_s"],
                  **{k: common.mean([h[i][k] for h in runs]) for k in KEYS}}
                 for i in range(len(runs[0]))]
        results.append({"variant": label, "config": cfg,
                        "J": common.mean([common.calibrate_j(h, cvm, noisy) for h in runs]),
                        "horizons": per_h, "unmet": unmet(per_h, better)})
    best = min(results, key=lambda r: (len(r["unmet"]), r["J"]))
    common.write_json(os.path.join(OUT, "spread.json"),
                      {"cvm": cvm, "noisy": noisy, "noisy_cvmnoise": noisy2, "results": results,
                       "chosen": best["variant"]})
    rows = [[r["variant"], f"{r['J']:.4f}", str(len(r["unmet"])),
             " / ".join(f"{b['kde_nll_mean'] - x['kde_nll_mean']:.2f}"
                        for x, b in zip(r["horizons"], better)),
             " / ".join(f"{x['ade_min_k'] / b['ade_min_k']:.2f}"
                        for x, b in zip(r["horizons"], better)),
             " / ".join(f"{x['kde_coverage_50']:.2f}" for x in r["horizons"]),
             " / ".join(f"{x['kde_coverage_90']:.2f}" for x in r["horizons"])]
            for r in results]
    common.atomic_write(os.path.join(OUT, "spread.md"),
                        "\n".join(common.table(
                            ["variant", "J (3 seeds)", "unmet cells",
                             "KDE-NLL below the better noisy CVM (10..60 s)",
                             "minADE / better noisy CVM", "in 50 %", "in 90 %"], rows)) +
                        f"\n\nchosen: {best['variant']} (unmet: {', '.join(best['unmet']) or 'none'})\n")
    print(f"{common.prog()}: chosen {best['variant']}, J {best['J']:.4f}, "
          f"{len(best['unmet'])} unmet cells")


if __name__ == "__main__":
    main()
