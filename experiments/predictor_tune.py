#!/usr/bin/env python3
"""Tune the MoD-sampling predictor on validation persons of the ATC *training* recordings.

The validation persons are those of the *_train files whose id is divisible by MODULUS (default 7;
ATC ids end in 0 far more often than in other digits, so 10 would not split evenly). A NeMo map is
trained by configs/atc/nemo.yaml on the other persons of the same files (`--persons train
--person-modulus MODULUS`), so no validation person is in the map and no test file is read.

Coordinate descent from the start values in BASE below, fixed in this script (beta 1, velocity
window sigma 1.5 steps, speed not blended, k = 20, nearest location within 1 m, constant velocity
without information, 4 observed points, horizons 10..60 s); they are not read from
configs/atc/lhmp.yaml, which holds the tuning's outcome (a rerun starts where the first one did).
The order: heading blending beta, then the velocity window sigma, then speed handling, then beta
again, then k, then the coverage threshold predictor.min_coverage (the map must carry its
coverage: trained by this version of lhmp train). Every run scores all point predictions at once
(`by_point_prediction` in the JSON), so the point prediction is chosen in every run; k is the
smallest within K_TOLERANCE (0.01) of the best objective and within KDE_TOLERANCE (0.5 nats) of
the best mean KDE-NLL among those, since time grows with k. A tuning entry (common.tuning()): no
test file is read; experiments/predictor_goals.py scores the outcome once on the test split.
Objective: the mean over the horizons of ADE(point prediction) / ADE(constant velocity), in
free space and with walls (their mean), against the constant velocity with its own best
start-velocity window (`cvm.velocity_sigma_steps`, chosen first). The noisy constant-velocity floor is estimated by
`lhmp cvm-noise` on the training persons and its scale chosen on the validation persons by KDE-NLL.
Chose every predictor and evaluation key of the shipped configs/atc/lhmp.yaml (k 40, beta 2 with
beta_ramp_s 3, velocity window 3 steps, start_heading_sigma_rad 0.15, speed_decay_time_s 960 with
speed_decay_exponent 16, point prediction geometric_median with weight_temperature 1,
kde_bandwidth_growth_mps 0.2) by the stage rules above, stage by stage over its three rounds.

Usage:
  experiments/predictor_tune.py                      # everything; resumes (runs already there are kept)
  LHMP=build/apps/lhmp OUT=out/predictor_tune NEMO=out/predictor_tune/nemo_val.nemo \
    experiments/predictor_tune.py
Data: ${LHMP_DATA_DIR:-datasets}/atc/trajectories_20121024_1hz/*_train.csv.gz and the ATC mask
(configs/atc/map.yaml). Writes OUT/tune.json (every run) and OUT/tune.md (the tables).
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

ROOT = common.ROOT
LHMP = common.lhmp_binary()
OUT = os.environ.get("OUT", os.path.join(ROOT, "out/predictor_tune"))
MODULUS = int(os.environ.get("MODULUS", str(common.VALIDATION_MODULUS)))
SEED = os.environ.get("SEED", "42")
THREADS = os.environ.get("THREADS", "0")
NEMO = os.environ.get("NEMO", os.path.join(OUT, "nemo_val.nemo"))
WALLS = os.environ.get("WALLS", "1") != "0"
TRAIN = common.atc_files("train")
# REDO_OLD=1 reruns every cached run that lacks a point prediction of this version; the default
# keeps them (the first round's runs then compare the five older point predictions only).
REDO_OLD = os.environ.get("REDO_OLD", "0") != "0"
POINTS = ["sampled_density", "executed_density", "mean", "medoid", "weighted_mean",
          "geometric_median"]

BASE = {
    "predictor": {
        "dt_s": 1.0, "horizon_s": 60.0, "num_rollouts": 20, "beta": 1.0,
        "velocity_sigma_steps": 1.5, "speed_blending": False,
        "no_information": "constant_velocity", "location_choice": "nearest",
        "search_radius_m": 1.0, "sqrt_radius": False, "max_occupancy_redraws": 10,
    },
    "evaluation": {
        "observe_points": 4, "horizons_s": [10, 20, 30, 40, 50, 60], "horizon_tolerance_s": 0.1,
    },
}


write_config = common.write_yaml


def run(cmd):
    common.run(cmd, echo=True, quiet=True)


def predict(name, cfg, predictor="mod", walls=False):
    """Runs lhmp predict on the validation persons (cached by name); returns the JSON."""
    tag = name + ("_walls" if walls else "")
    js = os.path.join(OUT, "runs", tag + ".json")
    if os.path.exists(js) and REDO_OLD:  # a run of an older lhmp without every point prediction
        with open(js) as f:
            h = json.load(f)["horizons"][0]
        if not all(p in h.get("by_point_prediction", {}) for p in POINTS):
            os.remove(js)
    if not os.path.exists(js):
        cpath = os.path.join(OUT, "runs", tag + ".yaml")
        write_config(cpath, cfg)
        cmd = [LHMP, "predict", "--predictor", predictor, "--data", *TRAIN, "--persons", "test",
               "--person-modulus", str(MODULUS), "--config", cpath, "--seed", SEED,
               "--threads", THREADS, "--quiet", "--json", js]
        if predictor == "mod":
            cmd += ["--map", NEMO]
        if walls:
            cmd += ["--occupancy", os.path.join(ROOT, "configs/atc/map.yaml")]
        run(cmd)
    with open(js) as f:
        return json.load(f)


# Run names: the first round's keys always, later keys only where they differ from off.
EXTRA = [("predictor", "min_coverage", "c", 0.0), ("predictor", "speed_relaxation_time_s", "sr", 0.0),
         ("predictor", "beta_ramp_s", "br", 0.0), ("predictor", "start_heading_sigma_rad", "nh", 0.0),
         ("predictor", "start_speed_sigma_mps", "ns", 0.0),
         ("predictor", "speed_decay_time_s", "sd", 0.0),
         ("predictor", "speed_decay_exponent", "se", 0.0),
         ("evaluation", "weight_temperature", "wt", 1.0),
         ("evaluation", "kde_bandwidth_growth_mps", "kg", 0.0)]


def run_name(c):
    p = c["predictor"]
    name = (f"mod_b{p['beta']:g}_s{p['velocity_sigma_steps']:g}"
            f"_sb{int(p['speed_blending'])}_k{p['num_rollouts']}")
    for section, key, tag, off in EXTRA:
        v = c.get(section, {}).get(key, off)
        if v != off:
            name += f"_{tag}{v:g}"
    return name


def ratios(j, cvm, point):
    return [h["by_point_prediction"][point]["ade_mean"] / c["ade_mean"]
            for h, c in zip(j["horizons"], cvm["horizons"])]


def score(cfg, name, cvm_free, cvm_walls, results):
    """Objective of one setting: best point prediction by the mean ADE ratio (free + walls)."""
    free = predict(name, cfg)
    walls = predict(name, cfg, walls=True) if WALLS else None
    best = None
    for p in POINTS:
        if any(p not in j["horizons"][0]["by_point_prediction"] for j in (free, walls) if j):
            continue  # a kept run of an older lhmp (REDO_OLD=0)
        r_free = ratios(free, cvm_free, p)
        r_walls = ratios(walls, cvm_walls, p) if walls else r_free
        obj = 0.5 * (sum(r_free) / len(r_free) + sum(r_walls) / len(r_walls))
        results.append({"name": name, "point_prediction": p, "objective": obj,
                        "ratio_free": r_free, "ratio_walls": r_walls if walls else None,
                        "predictor": dict(cfg["predictor"]),
                        "predict_s": free["predict_s"]})
        if best is None or obj < best[0]:
            best = (obj, p)
    print(f"  {name}: best {best[1]} objective {best[0]:.4f}", file=sys.stderr, flush=True)
    return best


CVM_SCALES = [0.5, 0.75, 1.0, 1.5]
NOISE_KEYS = ("start_heading_sigma_rad", "start_speed_sigma_mps")


def mean_nll(j):
    nll = [h["kde_nll_mean"] for h in j["horizons"]]
    return sum(nll) / len(nll)


def cvm_noise():
    """The noisy CVM's sigma from lhmp cvm-noise on the training persons (cached)."""
    noise_json = os.path.join(OUT, "cvm_noise.json")
    if not os.path.exists(noise_json):
        write_config(os.path.join(OUT, "base.yaml"), BASE)
        run([LHMP, "cvm-noise", "--data", *TRAIN, "--persons", "train", "--person-modulus",
             str(MODULUS), "--config", os.path.join(OUT, "base.yaml"), "--json", noise_json])
    with open(noise_json) as f:
        return json.load(f)["suggested"]


def noisy_cfg(noise, scale, cfg, growth):
    c = json.loads(json.dumps(BASE))
    c["cvm"] = {"heading_sigma_rad": round(scale * noise["heading_sigma_rad"], 4),
                "speed_sigma_mps": round(scale * noise["speed_sigma_mps"], 4),
                "rollouts": cfg["predictor"]["num_rollouts"],
                "velocity_sigma_steps": BASE["predictor"]["velocity_sigma_steps"]}
    if growth:
        c.setdefault("evaluation", {})["kde_bandwidth_growth_mps"] = growth
    return c


def main():
    common.tuning()
    if not TRAIN:
        sys.exit(f"no *_train.csv.gz under {common.atc_dir()}")
    os.makedirs(os.path.join(OUT, "runs"), exist_ok=True)
    if not os.path.exists(NEMO):
        run([LHMP, "train", "--config", os.path.join(ROOT, "configs/atc/nemo.yaml"), "--data",
             *TRAIN, "--persons", "train", "--person-modulus", str(MODULUS), "--out", NEMO])
    # The constant-velocity baseline's own start-velocity window: 1.5 steps (the earlier default)
    # unless another is better by more than 1 % of the mean ADE over the horizons (free + walls).
    cvm_sigma = []
    for sigma in [0.5, 1.0, 1.5, 2.0, 3.0, 6.0]:
        c = json.loads(json.dumps(BASE))
        c["predictor"]["velocity_sigma_steps"] = sigma
        runs = [predict(f"cvm_s{sigma:g}", c, "cvm")]
        if WALLS:
            runs.append(predict(f"cvm_s{sigma:g}", c, "cvm", walls=True))
        ade = sum(sum(h["ade_mean"] for h in j["horizons"]) / len(j["horizons"]) for j in runs)
        cvm_sigma.append({"velocity_sigma_steps": sigma, "mean_ade": ade / len(runs)})
    default = next(r for r in cvm_sigma if r["velocity_sigma_steps"] == 1.5)
    best = min(cvm_sigma, key=lambda r: r["mean_ade"])
    if best["mean_ade"] >= 0.99 * default["mean_ade"]:
        best = default
    print(f"CVM window: {best['velocity_sigma_steps']} steps ({cvm_sigma})", file=sys.stderr)
    BASE["predictor"]["velocity_sigma_steps"] = best["velocity_sigma_steps"]
    BASE["cvm"] = {"velocity_sigma_steps": best["velocity_sigma_steps"]}
    cvm_free = predict("cvm", BASE, "cvm")
    cvm_walls = predict("cvm", BASE, "cvm", walls=True) if WALLS else cvm_free
    results = []

    # Coordinate descent; each stage keeps the best value of one key.
    cfg = json.loads(json.dumps(BASE))
    stages = [
        ("beta", [0.0, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0]),
        ("velocity_sigma_steps", [0.5, 1.0, 1.5, 3.0, 6.0]),
        ("speed_blending", [False, True]),
        ("beta", [0.0, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0]),
        ("num_rollouts", [5, 10, 20, 40]),
        # Coverage (docs/predictor.md): steps where the map saw too few training people have no
        # information (constant velocity there); 0 = off. Needs a NeMo model with its coverage.
        ("min_coverage", [0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.4]),
    ]
    # k costs time linearly: the smallest k within K_TOLERANCE of the best ADE objective and within
    # KDE_TOLERANCE nats of the best mean KDE-NLL (free space) among those is kept.
    k_tolerance = float(os.environ.get("K_TOLERANCE", "0.01"))
    noise_tolerance = float(os.environ.get("NOISE_TOLERANCE", "0.005"))
    kde_tolerance = float(os.environ.get("KDE_TOLERANCE", "0.5"))
    # Issue 14, second round: speed relaxation toward the map, a beta ramp, per-rollout start
    # noise, the temperature of the density weights (evaluation.weight_temperature), then beta and
    # the velocity window again.
    stages += [
        ("evaluation.kde_bandwidth_growth_mps", [0.0, 0.02, 0.05, 0.1, 0.2]),
        ("speed_relaxation_time_s", [0.0, 5.0, 20.0, 60.0]),
        ("beta_ramp_s", [0.0, 3.0, 10.0]),
        ("start_heading_sigma_rad", [0.0, 0.05, 0.15]),
        ("start_speed_sigma_mps", [0.0, 0.1]),
        ("evaluation.weight_temperature", [0.5, 1.0, 2.0]),
        ("beta", [0.5, 1.0, 2.0]),
        ("velocity_sigma_steps", [1.5, 3.0, 6.0]),
    ]
    # Third round: the rollout speed decays (predictor.speed_decay_time_s; the persons still
    # walking after a minute are slower and wander more than their start speed says), with a
    # decay time that grows with the start speed (speed_decay_exponent: slow walkers stop far
    # more often), then the weight temperature, beta and the start heading noise again.
    stages += [
        ("speed_decay_time_s", [0.0, 60.0, 120.0, 240.0, 480.0]),
        ("speed_decay_exponent", [0.0, 2.0, 4.0, 8.0, 12.0]),
        ("speed_decay_time_s", [60.0, 120.0, 240.0, 480.0, 960.0]),
        ("speed_decay_exponent", [4.0, 8.0, 12.0, 16.0]),
        ("evaluation.weight_temperature", [1.0, 2.0, 4.0]),
        ("beta", [0.5, 1.0, 2.0]),
        ("start_heading_sigma_rad", [0.0, 0.05, 0.15]),
        # The decay time and exponent together set a soft start-speed threshold below which
        # rollouts stop; both were at the edge of their grids, so one more pass over each.
        ("speed_decay_time_s", [480.0, 960.0, 1920.0, 3840.0]),
        ("speed_decay_exponent", [12.0, 16.0, 24.0, 32.0]),
        ("beta", [1.0, 2.0, 4.0]),
    ]
    trail = []
    noise = cvm_noise()
    for key, values in stages:
        best, tried = None, []
        if key == "evaluation.kde_bandwidth_growth_mps":
            # A rule of the metric, not of a method: the growth b of the bandwidth floor
            # f(H) = 0.1 m + b H that gives the lowest validation KDE-NLL summed over NeMo (the
            # current setting) and the noisy CVM (its best sigma scale at that b), free space.
            for v in values:
                c = json.loads(json.dumps(cfg))
                c.setdefault("evaluation", {})[key.split(".")[1]] = v
                nll = mean_nll(predict(run_name(c), c))
                cvm = min(mean_nll(predict(f"cvm_noisy_x{sc:g}" + (f"_kg{v:g}" if v else ""),
                                           noisy_cfg(noise, sc, cfg, v), "cvm"))
                          for sc in CVM_SCALES)
                tried.append((nll + cvm, "kde", v, nll, cvm))
            best = min(tried, key=lambda t: t[0])
            cfg.setdefault("evaluation", {})["kde_bandwidth_growth_mps"] = best[2]
            trail.append({"key": key, "value": best[2], "objective": None, "point": None,
                          "tried": [{"value": t[2], "mean_kde_nll": t[3],
                                     "mean_kde_nll_noisy_cvm": t[4]} for t in tried]})
            print(f"stage {key}: {best[2]} ({tried})", file=sys.stderr)
            continue
        for v in values:
            c = json.loads(json.dumps(cfg))
            section, k_ = key.split(".") if "." in key else ("predictor", key)
            c.setdefault(section, {})[k_] = v
            name = run_name(c)
            obj, point = score(c, name, cvm_free, cvm_walls, results)
            nll = [h["kde_nll_mean"] for h in predict(name, c)["horizons"]]
            tried.append((obj, point, v, sum(nll) / len(nll)))
            if best is None or obj < best[0] - 1e-9:
                best = (obj, point, v)
        if key == "num_rollouts":
            close = [t for t in tried if t[0] <= best[0] + k_tolerance]
            best_nll = min(t[3] for t in close)
            best = min((t for t in close if t[3] <= best_nll + kde_tolerance), key=lambda t: t[2])
        if key in NOISE_KEYS:
            # Start noise widens the fan for the KDE at a small ADE cost: the lowest mean KDE-NLL
            # among the values within NOISE_TOLERANCE of the best objective.
            close = [t for t in tried if t[0] <= best[0] + noise_tolerance]
            best = min(close, key=lambda t: t[3])
        section, k_ = key.split(".") if "." in key else ("predictor", key)
        cfg.setdefault(section, {})[k_] = best[2]
        trail.append({"key": key, "value": best[2], "objective": best[0], "point": best[1],
                      "tried": [{"value": t[2], "objective": t[0], "point": t[1],
                                 "mean_kde_nll": t[3]} for t in tried]})
        print(f"stage {key}: {best[2]} (objective {best[0]:.4f}, {best[1]})", file=sys.stderr)

    last = next(t for t in reversed(trail) if t["objective"] is not None)
    chosen_obj, chosen_point = last["objective"], last["point"]
    # Noisy constant velocity: sigma from the training persons, scale chosen on validation (with
    # the chosen KDE bandwidth rule).
    growth = cfg.get("evaluation", {}).get("kde_bandwidth_growth_mps", 0.0)
    cvm_runs = []
    for scale in CVM_SCALES:
        c = noisy_cfg(noise, scale, cfg, growth)
        j = predict(f"cvm_noisy_x{scale:g}" + (f"_kg{growth:g}" if growth else ""), c, "cvm")
        nll = [h["kde_nll_mean"] for h in j["horizons"]]
        cvm_runs.append({"scale": scale, "cvm": c["cvm"], "kde_nll": nll,
                         "mean_kde_nll": sum(nll) / len(nll)})
    best_cvm = min(cvm_runs, key=lambda r: r["mean_kde_nll"])

    cfg.setdefault("evaluation", {})["point_prediction"] = chosen_point
    final = predict(run_name(cfg), cfg)
    summary = {"modulus": MODULUS, "nemo": NEMO, "validation_trajectories": final["evaluated"],
               "chosen": {"predictor": cfg["predictor"], "evaluation": cfg["evaluation"],
                          "point_prediction": chosen_point, "objective": chosen_obj,
                          "kde_nll": [h["kde_nll_mean"] for h in final["horizons"]],
                          "ratio_free": ratios(final, cvm_free, chosen_point)},
               "stages": trail, "cvm_window": cvm_sigma, "cvm_noise": noise, "cvm_runs": cvm_runs,
               "cvm_chosen": best_cvm, "runs": results}
    with open(os.path.join(OUT, "tune.json"), "w") as f:
        json.dump(summary, f, indent=2)
    with open(os.path.join(OUT, "tune.md"), "w") as f:
        hz = [h["horizon_s"] for h in cvm_free["horizons"]]
        f.write(f"Validation: {final['evaluated']} trajectories (ids divisible by {MODULUS} in the "
                f"*_train files); NeMo trained on the others.\n\n")
        f.write("| run | point prediction | objective | ADE/CVM free " +
                " ".join(f"{h:g}s" for h in hz) + " | ADE/CVM walls |\n|---|---|---|---|---|\n")
        for r in results:
            rw = " ".join(f"{x:.3f}" for x in r["ratio_walls"]) if r["ratio_walls"] else ""
            f.write(f"| {r['name']} | {r['point_prediction']} | {r['objective']:.4f} | " +
                    " ".join(f"{x:.3f}" for x in r["ratio_free"]) + f" | {rw} |\n")
        f.write("\nStages:\n\n")
        for t in trail:
            if t["objective"] is None:
                f.write(f"- {t['key']} = {t['value']} (mean KDE-NLL NeMo / noisy CVM: " +
                        ", ".join(f"{x['value']:g}: {x['mean_kde_nll']:.3f} / "
                                  f"{x['mean_kde_nll_noisy_cvm']:.3f}" for x in t["tried"]) + ")\n")
                continue
            f.write(f"- {t['key']} = {t['value']} (objective {t['objective']:.4f}, "
                    f"{t['point']}; tried " +
                    ", ".join(f"{x['value']:g}: {x['objective']:.4f} {x['point']} "
                              f"KDE-NLL {x['mean_kde_nll']:.2f}" for x in t["tried"]) + ")\n")
        f.write("\nChosen, free space: ADE/CVM " +
                " ".join(f"{x:.3f}" for x in summary["chosen"]["ratio_free"]) + "; KDE-NLL " +
                " ".join(f"{x:.2f}" for x in summary["chosen"]["kde_nll"]) + "\n")
        f.write(f"\nNoisy CVM (sigma from cvm-noise on the training persons: {noise}):\n\n")
        for r in cvm_runs:
            f.write(f"- scale {r['scale']:g}: {r['cvm']}, mean KDE-NLL {r['mean_kde_nll']:.3f} "
                    "(" + " ".join(f"{x:.2f}" for x in r["kde_nll"]) + ")\n")
    print(json.dumps({"chosen": summary["chosen"], "cvm": best_cvm["cvm"]}, indent=2))


if __name__ == "__main__":
    main()
