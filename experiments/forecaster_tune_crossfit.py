#!/usr/bin/env python3
"""Cross-fitted map features on small recordings (issue 40, "No leak through the map";
docs/forecaster.md): does the mixture forecaster of the no-config path generalise better when a
training window's map features come from a map that never saw its person (`--fold-maps A B`, each
trained by `lhmp train`'s no-config rule on half of the persons) than from the map of all training
persons (in-sample, today's no-config default)? On a recording of half an hour the map at a
person's own extrapolated path is shaped by that person's own future, so the features the network
learns to trust on the training windows may say more than they do at prediction time. No test
split is read (common.tuning refuses one).

Validation: the split of experiments/forecaster_tune_steps.py (the training persons of the five
ETH/UCY scenes configs were chosen on; id % 7 != 0 train, id % 7 == 0 score; seeds 0 and 1; the
no-config path, `lhmp predict` without a config, seed 42). The in-sample models are that study's
`s0` models (today's defaults). The fold maps: `lhmp train` without a config on the training
persons with odd ids (A, for the even-id persons' windows) and with even ids (B); the served map is
the one of all training persons, as in-sample.

The rule, fixed before any of its numbers existed (00:20 UTC, 2026-12-25):
  - per variant the point ADE at 4.8 s and at 12 s pooled over the five scenes (the mean over
    their windows), the mean over the two seeds; r4.8 and r12 the cross-fitted / in-sample ratios;
    the pooled KDE-NLL likewise;
  - cross-fitting is adopted for the no-config path (train-forecaster without --config or
    --fold-maps builds the fold maps itself by the map's no-config rule) if r4.8 <= 1.00,
    r12 <= 1.00, (r4.8 + r12) / 2 <= 0.98 and the KDE-NLL at neither horizon is more than 0.05 nats
    above in-sample's; else nothing changes (--fold-maps stays the user's option).

Chose (2026-12-25): nothing; cross-fitting is not adopted. Pooled point ADE 0.633 / 1.557 m at 4.8
/ 12 s cross-fitted against 0.627 / 1.621 in-sample (ratios 1.010 / 0.960, mean 0.985), KDE-NLL
+0.043 / -0.078 nats, minADE20 0.534 / 1.135 against 0.519 / 1.144: better at 12 s, not at 4.8 s (n
= 119 / 42 windows pooled: few). The in-sample map is not what puts the mixture behind the MLP on
these sides (MLP 0.571 / 1.512 m, experiments/forecaster_tune_steps.py).

    experiments/forecaster_tune_crossfit.py [BUILD_DIR] [OUT_DIR]
(default build, out/forecaster_tune_crossfit; LHMP overrides BUILD_DIR's binary). STEPS_DIR: the
output directory of experiments/forecaster_tune_steps.py whose maps and in-sample models are
reused (default OUT_DIR: trained there where missing). Writes OUT_DIR/choice.json.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

SCENES = ("biwi_eth", "biwi_hotel", "crowds_zara01", "crowds_zara02", "students003")
SEEDS = (0, 1)


def scores(js):
    hs = common.load_json(js)["horizons"]
    return {"n": [h["n"] for h in hs], "horizons_s": [h["horizon_s"] for h in hs],
            "ade": [h["by_point_prediction"]["model"]["ade_mean"] for h in hs],
            "min_ade": [h.get("ade_min_k") for h in hs],
            "kde_nll": [h.get("kde_nll_mean") for h in hs]}


def fit_file(out, scene, src):
    """The fit side (id % 7 != 0) of the scene's training persons as its own file, so that the
    fold maps can split it by `--person-modulus 2`."""
    dst = f"{out}/data/{scene}_fit.txt"
    if not os.path.isfile(dst):
        rows = [line for line in open(src) if len(line.split()) >= 4
                and int(float(line.split()[1])) % common.VALIDATION_MODULUS != 0]
        common.atomic_write(dst, "".join(rows))
    return dst


def run_scene(lhmp, out, steps, scene):
    src = common.training_persons(scene, f"{steps}/data/{scene}.txt")
    data = common.sgan(src)
    fit, val = [*data, *common.persons("train")], [*data, *common.persons("test")]
    nemo = f"{steps}/{scene}.nemo"
    if not os.path.isfile(nemo):
        common.run([lhmp, "train", *fit, "--out", nemo, "--threads", "2", "--quiet"])
    fit_only = common.sgan(fit_file(out, scene, src))
    folds = []
    for name, side in (("a", "train"), ("b", "test")):  # A: odd ids (train of modulus 2), B: even
        path = f"{out}/{scene}_fold_{name}.nemo"
        if not os.path.isfile(path):
            common.run([lhmp, "train", *fit_only, *common.persons(side, 2), "--out", path,
                        "--threads", "2", "--quiet"])
        folds.append(path)
    res = {}
    for seed in SEEDS:
        for variant in ("insample", "crossfit"):
            model = (f"{steps}/{scene}_s0_seed{seed}.lhmpf" if variant == "insample"
                     else f"{out}/{scene}_crossfit_seed{seed}.lhmpf")
            if not os.path.isfile(model):
                common.run([lhmp, "train-forecaster", "--map", nemo,
                            *(["--fold-maps", *folds] if variant == "crossfit" else []), *fit,
                            "--threads", "2", "--seed", str(seed), "--quiet", "--out", model])
            js = f"{out}/{scene}_{variant}_seed{seed}.json"
            if not os.path.isfile(js):
                common.run([lhmp, "predict", "--predictor", "forecaster", "--forecaster", model,
                            "--map", nemo, *val, "--seed", "42", "--threads", "2", "--json", js,
                            "--quiet"])
            res[f"{variant}_seed{seed}"] = scores(js)
    return res


def pooled(res, name, key, idx):
    """The window-weighted mean of KEY at horizon index IDX over SCENES, mean over SEEDS."""
    return common.scene_pooled(res, name, key, idx, SCENES, SEEDS)


def main():
    common.tuning()
    lhmp, out = common.entry("out/forecaster_tune_crossfit", positional=True)
    steps = os.environ.get("STEPS_DIR") or out
    os.makedirs(f"{out}/data", exist_ok=True)
    res = {s: run_scene(lhmp, out, steps, s) for s in SCENES}
    hz = res[SCENES[0]]["insample_seed0"]["horizons_s"]
    rows = [[s, v, *[f"{x:.3f}" for x in r["ade"]], *[f"{x:.3f}" for x in r["kde_nll"]],
             str(r["n"])] for s in SCENES for v, r in res[s].items()]
    print("\n".join(common.table(["scene", "variant", *[f"ADE {h:g} s" for h in hz],
                                  *[f"KDE {h:g} s" for h in hz], "n"], rows)))
    summ = {v: {k: [pooled(res, v, k, i) for i in range(len(hz))]
                for k in ("ade", "kde_nll", "min_ade")} for v in ("insample", "crossfit")}
    r = [x / y for x, y in zip(summ["crossfit"]["ade"], summ["insample"]["ade"])]
    excess = [x - y for x, y in zip(summ["crossfit"]["kde_nll"], summ["insample"]["kde_nll"])]
    ok = all(v <= 1.0 for v in r) and common.mean(r) <= 0.98 and all(e <= 0.05 for e in excess)
    for v, s in summ.items():
        print(f"pooled {v}: point ADE " + " / ".join(f"{x:.3f}" for x in s["ade"]) + ", KDE-NLL "
              + " / ".join(f"{x:.3f}" for x in s["kde_nll"]) + ", minADE20 "
              + " / ".join(f"{x:.3f}" for x in s["min_ade"]))
    print("cross-fitted / in-sample point ADE " + " / ".join(f"{x:.4f}" for x in r)
          + f" (mean {common.mean(r):.4f}), KDE-NLL excess " + " / ".join(f"{e:+.3f}" for e in excess)
          + f": {'adopted' if ok else 'not adopted'}")
    common.write_json(f"{out}/choice.json", {"adopted": ok, "ratios": r, "kde_nll_excess": excess,
                                             "summary": summ, "rows": res, "horizons_s": hz})


if __name__ == "__main__":
    main()
