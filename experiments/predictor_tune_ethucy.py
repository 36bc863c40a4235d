#!/usr/bin/env python3
"""Tune the MoD-sampling predictor for ETH/UCY on validation persons of the training persons.

Per scene, the training persons of the person split (all_data/<scene>.txt, id % 10 != 0; the test
persons id % 10 == 0 are dropped here and never read again) are written to OUT/data/<scene>.txt;
of those, the persons with id % MODULUS == 0 (default 7) are the validation persons, and a NeMo map
is trained by configs/ethucy/nemo_<scene>.yaml on the others (`--persons train --person-modulus
MODULUS`). The five scenes are tiny (a few dozen validation trajectories each), so the tuning pools
them: objective = sum over the scenes' validation trajectories of the ADE of the point prediction
at 4.8 s over the same sum for the constant velocity (configs/ethucy/lhmp.yaml's cvm section);
every run scores all point predictions at once. Coordinate descent from configs/ethucy/lhmp.yaml
(the ATC-tuned values) over beta, the beta ramp, the velocity window, the speed relaxation and
beta again; a stage keeps a new value only if it lowers the objective by more than TOL (0.005),
since differences below that are noise on these sets. A tuning entry (common.tuning()): no test
person is read; experiments/predictor_ethucy.py and experiments/predictor_goals.py score the
outcome once. Chose (its rounds up to the fourth, STRIDE=0.4, with a follow-up grid; the comments
of configs/ethucy/lhmp.yaml) the shipped velocity window (0.5 steps), no speed relaxation, the speed
decay (speed_decay_time_s 30) and the point prediction geometric_median by the rule above; beta,
cvm_blend_time_s, the group start velocity and location_choice came later from
experiments/predictor_cv_ethucy.py.

With STRIDE=S (seconds, e.g. 0.4) every validation trajectory is predicted from a window every S
seconds along it (`lhmp predict --start-stride S`, the usual every-frame ETH/UCY windows) instead of
once from its start: some thirty times the trajectories, people who stand or turn included; the
objective is the same pooled ratio over the windows.

Usage:
  LHMP=build/apps/lhmp OUT=out/predictor_tune_ethucy experiments/predictor_tune_ethucy.py
  STRIDE=0.4 LHMP=build/apps/lhmp OUT=out/predictor_tune_ethucy_w experiments/predictor_tune_ethucy.py
Writes OUT/tune.json and OUT/tune.md; resumes (maps and runs already there are kept).
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.predictor_tune import LHMP, MODULUS, POINTS, SEED, THREADS, run, write_config  # noqa: E402

ROOT = common.ROOT
OUT = os.environ.get("OUT", os.path.join(ROOT, "out/predictor_tune_ethucy"))
EPOCHS = os.environ.get("EPOCHS", "100")
TOL = float(os.environ.get("TOL", "0.005"))
STRIDE = float(os.environ.get("STRIDE", "0"))
SCENES = common.SCENES
HORIZON = 4.8
CVM_WINDOWS = [0.5, 1.0, 1.5, 3.0]

BASE = {
    "predictor": {
        "dt_s": 0.4, "horizon_s": 12.0, "num_rollouts": 20, "beta": 1.0,
        "velocity_sigma_steps": 3.0, "speed_blending": False,
        "no_information": "constant_velocity", "max_occupancy_redraws": 10,
        "speed_relaxation_time_s": 0.0, "beta_ramp_s": 0.0,
        "speed_decay_time_s": 0.0, "speed_decay_exponent": 0.0, "start_heading_sigma_rad": 0.0,
    },
    "evaluation": {"observe_points": 8, "horizons_s": [4.8, 12.0], "horizon_tolerance_s": 0.01},
    "cvm": {"velocity_sigma_steps": 1.5},
}


def training_persons(scene):
    """OUT/data/<scene>.txt: the rows of the scene's training persons (id % 10 != 0)."""
    return common.training_persons(scene, os.path.join(OUT, "data", scene + ".txt"))


def name_of(cfg):
    p = cfg["predictor"]
    name = (f"b{p['beta']:g}_s{p['velocity_sigma_steps']:g}_br{p['beta_ramp_s']:g}"
            f"_sr{p['speed_relaxation_time_s']:g}_k{p['num_rollouts']}")
    # Keys added later appear in the name only when on, so earlier runs stay cached.
    for key, tag in (("speed_decay_time_s", "sd"), ("speed_decay_exponent", "se"),
                     ("start_heading_sigma_rad", "hn")):
        if p.get(key, 0.0):
            name += f"_{tag}{p[key]:g}"
    return name + (f"_w{STRIDE:g}" if STRIDE > 0 else "")


def predict(scene, name, cfg, predictor="mod"):
    js = os.path.join(OUT, "runs", f"{scene}_{name}.json")
    if not os.path.exists(js):
        cpath = os.path.join(OUT, "runs", f"{scene}_{name}.yaml")
        write_config(cpath, cfg)
        cmd = [LHMP, "predict", "--predictor", predictor, "--data", training_persons(scene),
               "--data-format", "sgan", "--persons", "test", "--person-modulus", str(MODULUS),
               "--config", cpath, "--seed", SEED, "--threads", THREADS, "--quiet", "--json", js]
        if STRIDE > 0:
            cmd += ["--start-stride", f"{STRIDE:g}"]
        if predictor == "mod":
            cmd += ["--map", os.path.join(OUT, f"nemo_{scene}.nemo")]
        run(cmd)
    with open(js) as f:
        return json.load(f)


def at(j, horizon=HORIZON):
    return next(h for h in j["horizons"] if abs(h["horizon_s"] - horizon) < 1e-9)


def score(cfg, cvm):
    """Pooled ADE ratio at 4.8 s of every point prediction; per-scene ratios of each."""
    name = name_of(cfg)
    per = {s: predict(s, name, cfg) for s in SCENES}
    out = {}
    for p in POINTS:
        num = sum(at(per[s])["n"] * at(per[s])["by_point_prediction"][p]["ade_mean"] for s in SCENES)
        den = sum(at(cvm[s])["n"] * at(cvm[s])["ade_mean"] for s in SCENES)
        out[p] = {"pooled": num / den,
                  "scenes": {s: at(per[s])["by_point_prediction"][p]["ade_mean"] /
                             at(cvm[s])["ade_mean"] for s in SCENES}}
    best = min(POINTS, key=lambda p: out[p]["pooled"])
    return name, best, out


def main():
    common.tuning()
    os.makedirs(os.path.join(OUT, "runs"), exist_ok=True)
    os.makedirs(os.path.join(OUT, "data"), exist_ok=True)
    for s in SCENES:
        m = os.path.join(OUT, f"nemo_{s}.nemo")
        if not os.path.exists(m):
            run([LHMP, "train", "--config", os.path.join(ROOT, f"configs/ethucy/nemo_{s}.yaml"),
                 "--data", training_persons(s), "--data-format", "sgan", "--persons", "train",
                 "--person-modulus", str(MODULUS), "--out", m, "--epochs", EPOCHS])
    # The constant velocity's own start-velocity window, chosen first on the same persons (as for
    # ATC): 1.5 steps unless another lowers its pooled 4.8 s ADE by more than 1 %.
    def pooled_cvm(sigma):
        c = json.loads(json.dumps(BASE))
        c["cvm"]["velocity_sigma_steps"] = sigma
        tag = f"cvm_s{sigma:g}" + (f"_w{STRIDE:g}" if STRIDE > 0 else "")
        runs = {s: predict(s, tag, c, "cvm") for s in SCENES}
        return sum(at(runs[s])["n"] * at(runs[s])["ade_mean"] for s in SCENES), runs
    cvm_window = {sg: pooled_cvm(sg)[0] for sg in CVM_WINDOWS}
    best_window = min(cvm_window, key=cvm_window.get)
    if cvm_window[best_window] >= 0.99 * cvm_window[1.5]:
        best_window = 1.5
    BASE["cvm"]["velocity_sigma_steps"] = best_window
    print(f"CVM window {best_window} ({cvm_window})", file=sys.stderr)
    cvm = pooled_cvm(best_window)[1]
    n = {s: at(cvm[s])["n"] for s in SCENES}
    cfg = json.loads(json.dumps(BASE))
    name, point, res = score(cfg, cvm)
    current = res[point]["pooled"]
    trail = [{"stage": "start (ATC values)", "name": name, "point": point, "objective": current}]
    stages = [
        ("beta", [0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0]),
        ("beta_ramp_s", [0.0, 0.8, 1.6, 3.2, 6.4]),
        ("velocity_sigma_steps", [0.5, 1.0, 1.5, 3.0, 6.0]),
        ("speed_relaxation_time_s", [0.0, 1.0, 3.0, 10.0, 30.0]),
        ("beta", [0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0]),
        ("velocity_sigma_steps", [0.5, 1.0, 1.5]),
        # Third round (as on ATC): the rollout speed decays, T(rho_0) = T (rho_0 / 1 m/s)^a.
        ("speed_decay_time_s", [0.0, 10.0, 30.0, 100.0, 300.0]),
        ("speed_decay_exponent", [0.0, 4.0, 8.0, 16.0]),
        ("speed_decay_time_s", [10.0, 30.0, 100.0, 300.0, 1000.0]),
    ]
    if STRIDE > 0:
        # Windows include people who stand or start to turn: the exponent on a finer grid, the
        # relaxation (which speeds standing people up) and beta once more after the decay.
        stages += [
            ("speed_decay_exponent", [0.0, 1.0, 2.0, 4.0, 8.0, 16.0]),
            ("speed_relaxation_time_s", [0.0, 3.0, 10.0, 30.0, 100.0]),
            ("beta", [1.0, 2.0, 4.0, 8.0, 16.0]),
            ("start_heading_sigma_rad", [0.0, 0.05, 0.15]),
            ("speed_decay_time_s", [10.0, 30.0, 100.0, 300.0, 1000.0]),
        ]
    runs = []
    for key, values in stages:
        tried = []
        for v in values:
            c = json.loads(json.dumps(cfg))
            c["predictor"][key] = v
            name, p, r = score(c, cvm)
            tried.append({"value": v, "point": p, "objective": r[p]["pooled"],
                          "scenes": r[p]["scenes"], "all": {q: r[q]["pooled"] for q in POINTS}})
            runs.append({"name": name, **tried[-1]})
        best = min(tried, key=lambda t: t["objective"])
        keep = cfg["predictor"][key]
        if best["objective"] < current - TOL:
            keep, current, point = best["value"], best["objective"], best["point"]
        cfg["predictor"][key] = keep
        trail.append({"stage": key, "value": keep, "objective": current, "point": point,
                      "tried": tried})
        print(f"stage {key}: {keep} (pooled ratio {current:.4f}, {point})", file=sys.stderr)
    name, point, res = score(cfg, cvm)
    summary = {"modulus": MODULUS, "stride_s": STRIDE, "validation_trajectories_4_8s": n,
               "cvm_window": {"chosen": best_window, "pooled_ade_sum": cvm_window},
               "chosen": {"predictor": cfg["predictor"], "point_prediction": point,
                          "pooled_ratio": res[point]["pooled"], "scenes": res[point]["scenes"]},
               "stages": trail, "runs": runs}
    with open(os.path.join(OUT, "tune.json"), "w") as f:
        json.dump(summary, f, indent=2)
    md = [f"ETH/UCY validation: per scene the training persons (id % 10 != 0) with id % {MODULUS} "
          "== 0; NeMo trained on the other training persons" +
          (f"; a window every {STRIDE:g} s along each" if STRIDE > 0 else "") + ". n at 4.8 s: " +
          ", ".join(f"{s} {n[s]}" for s in SCENES) + f" (pooled {sum(n.values())}). CVM window "
          f"{best_window} steps (pooled ADE sums " +
          ", ".join(f"{k:g}: {v:.2f}" for k, v in cvm_window.items()) + ").", "",
          "| stage | value | pooled ADE / CVM at 4.8 s | point prediction | tried |",
          "|---|---|---|---|---|"]
    for t in trail:
        tried = "; ".join(f"{x['value']:g}: {x['objective']:.3f} ({x['point']})"
                          for x in t.get("tried", []))
        md.append(f"| {t['stage']} | {t.get('value', '')} | {t['objective']:.4f} | {t['point']} | "
                  f"{tried} |")
    md += ["", "Chosen: " + json.dumps(cfg["predictor"]) + f", point prediction {point}; per scene "
           "ADE / CVM: " + ", ".join(f"{s} {v:.3f}" for s, v in res[point]["scenes"].items())]
    with open(os.path.join(OUT, "tune.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
