#!/usr/bin/env python3
"""The noisy constant-velocity baseline of ATC given its best shot (issue #35), on validation
persons of the *training* recordings only (ids divisible by 7 of the *_train files; the *_test
files are never read):

1. its start velocity (columns or displacements) and window sigma (0.3, 0.75, 1.5, 3 steps) by the
   deterministic constant velocity's own validation point ADE (mean over 10..60 s);
2. its noise: `lhmp cvm-noise` on the other training persons with that start velocity, pooled RMS,
   scaled by 0.5, 0.75, 1 or 1.5, chosen by its own validation KDE-NLL (standard metric, k = 20).

    experiments/predictor_cvm_baseline_atc.py LHMP OUT_DIR

Needs $LHMP_DATA_DIR/atc. Writes OUT_DIR/cvm_baseline.json and prints the choices; the chosen values
are what configs/atc/lhmp_cvm_noisy.yaml ships. Chose its start velocity, window and noise scale by
the rule of each step: the lowest mean over the horizons. A tuning entry (common.tuning()): no test
file is read.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

BASE = """predictor:
  dt_s: 1.0
  horizon_s: 60.0
  num_rollouts: 20
  no_information: constant_velocity
evaluation:
  observe_points: 4
  horizons_s: [10, 20, 30, 40, 50, 60]
  horizon_tolerance_s: 0.1
  point_prediction: weighted_mean
cvm:
  heading_sigma_rad: {h}
  speed_sigma_mps: {s}
  rollouts: {k}
  velocity_sigma_steps: {w}
  start_velocity: {sv}
"""


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    lhmp, out = sys.argv[1], sys.argv[2]
    common.tuning()
    os.makedirs(out, exist_ok=True)
    train = common.atc_files("train")
    if not train:
        print("no ATC *_train files under %s" % common.atc_dir())
        return 77
    args = ["--data"] + train + ["--person-modulus", "7", "--quiet"]

    def config(name, **kw):
        path = os.path.join(out, name + ".yaml")
        with open(path, "w") as f:
            f.write(BASE.format(**kw))
        return path

    def predict(name, **kw):
        cfg = config(name, **kw)
        js = os.path.join(out, name + ".json")
        common.run([lhmp, "predict", "--predictor", "cvm", "--config", cfg, "--json", js,
                     "--persons", "test", "--threads", "2"] + args, quiet=True)
        return json.load(open(js))["horizons"]

    mean = lambda hs, key: sum(h[key] for h in hs) / len(hs)
    report = {"window": [], "scale": []}
    best = None
    for sv in ("columns", "displacements"):
        for w in (0.3, 0.75, 1.5, 3.0):
            hs = predict("det_%s_%g" % (sv, w), h=0, s=0, k=1, w=w, sv=sv)
            ade = mean(hs, "ade_mean")
            report["window"].append({"start_velocity": sv, "velocity_sigma_steps": w,
                                     "mean_ade": ade, "ade": [h["ade_mean"] for h in hs]})
            print("deterministic cvm %-13s window %-4g: mean validation ADE %.4f m" % (sv, w, ade))
            if best is None or ade < best[0]:
                best = (ade, sv, w)
    _, sv, w = best
    print("chosen: start_velocity %s, velocity_sigma_steps %g" % (sv, w))
    noise_cfg = config("noise", h=0, s=0, k=1, w=w, sv=sv)
    nj = os.path.join(out, "cvm_noise.json")
    common.run([lhmp, "cvm-noise", "--config", noise_cfg, "--json", nj, "--persons", "train"]
                + args, quiet=True)
    pooled = json.load(open(nj))["pooled"]
    h0, s0 = pooled["heading_rms_rad"], pooled["speed_rms_mps"]
    print("cvm-noise on the other training persons: %.4f rad, %.4f m/s" % (h0, s0))
    best = None
    for scale in (0.5, 0.75, 1.0, 1.5):
        hs = predict("noisy_%g" % scale, h=scale * h0, s=scale * s0, k=20, w=w, sv=sv)
        nll = mean(hs, "kde_nll_mean")
        report["scale"].append({"scale": scale, "heading_sigma_rad": scale * h0,
                                "speed_sigma_mps": scale * s0, "mean_kde_nll": nll,
                                "kde_nll": [h["kde_nll_mean"] for h in hs],
                                "min_ade": [h["ade_min_k"] for h in hs],
                                "coverage_50": [h["kde_coverage_50"] for h in hs],
                                "coverage_90": [h["kde_coverage_90"] for h in hs]})
        print("noisy cvm scale %-4g: mean validation KDE-NLL %.4f" % (scale, nll))
        if best is None or nll < best[0]:
            best = (nll, scale)
    report["chosen"] = {"start_velocity": sv, "velocity_sigma_steps": w, "scale": best[1],
                        "heading_sigma_rad": best[1] * h0, "speed_sigma_mps": best[1] * s0,
                        "cvm_noise": {"heading_rms_rad": h0, "speed_rms_mps": s0}}
    print("chosen: %s" % json.dumps(report["chosen"]))
    with open(os.path.join(out, "cvm_baseline.json"), "w") as f:
        json.dump(report, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
