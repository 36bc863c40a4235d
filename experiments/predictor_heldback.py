#!/usr/bin/env python3
"""The held-back check of issue #35 on public stand-ins, exactly its commands, on each
recording's training side only for every choice:

    lhmp train --data TRAIN --out M.nemo            (--map-type nemo)
    lhmp build --type cliff --data TRAIN --out M.lhmp (--map-type cliff)
    lhmp calibrate --data TRAIN --map-type T --out P_T.yaml
    lhmp predict --map M --data TEST --config P_T.yaml --start-stride 4
    lhmp predict --predictor cvm --data TEST --config P_T.yaml --start-stride 4   (calibrated noisy)
    the same with cvm-noise's sigma as they are (on TRAIN, 20 rollouts), and the deterministic CVM
    (cvm.rollouts: 1, sigma 0)

TRAIN / TEST: one sgan file with --persons train|test (ids divisible by 10 are the test side).

    experiments/predictor_heldback.py LHMP OUT_DIR --map-type cliff|nemo SCENE...

Scenes are ETH/UCY names under $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data (crowds_zara03,
students001, uni_examples). Writes OUT_DIR/heldback_<type>.json and a Markdown table on stdout.
Chooses nothing: `lhmp calibrate` chooses on the training side itself; this scores it once.
"""
import argparse
import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402


def run(cmd, log):
    common.run(cmd, log=log)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("lhmp")
    ap.add_argument("out")
    ap.add_argument("--map-type", default="cliff", choices=["cliff", "nemo"])
    ap.add_argument("scenes", nargs="+")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    results = {}
    for scene in a.scenes:
        d = common.sgan(common.ethucy_file(scene))
        train, test = d + ["--persons", "train"], d + ["--persons", "test"]
        o = lambda name: os.path.join(a.out, "%s_%s_%s" % (scene, a.map_type, name))
        m = o("M.nemo" if a.map_type == "nemo" else "M.lhmp")
        if a.map_type == "nemo":
            run([a.lhmp, "train"] + train + ["--out", m, "--threads", "2"], o("train.log"))
        else:
            run([a.lhmp, "build", "--type", "cliff"] + train + ["--out", m, "--threads", "2"],
                o("build.log"))
        p = o("P.yaml")
        run([a.lhmp, "calibrate"] + train + ["--map-type", a.map_type, "--out", p, "--threads",
                                             "2"], o("calibrate.log"))
        cfg = open(p).read()
        # cvm-noise's sigma as they are, on the training side with the config's windows.
        nj = o("cvm_noise.json")
        run([a.lhmp, "cvm-noise"] + train + ["--config", p, "--json", nj], o("cvm_noise.log"))
        raw = json.load(open(nj))["pooled"]

        def with_cvm(text, h, s, k):
            # only the cvm section's keys: rewrite after 'cvm:'
            head, tail = text.split("\ncvm:\n", 1)
            tail = re.sub(r"(?m)^  heading_sigma_rad:.*$", "  heading_sigma_rad: %r" % h, tail)
            tail = re.sub(r"(?m)^  speed_sigma_mps:.*$", "  speed_sigma_mps: %r" % s, tail)
            tail = re.sub(r"(?m)^  rollouts:.*$", "  rollouts: %d" % k, tail)
            return head + "\ncvm:\n" + tail

        head, tail = cfg.split("\ncvm:\n", 1)
        variants = {
            "raw": with_cvm(cfg, raw["heading_rms_rad"], raw["speed_rms_mps"], 20),
            "det": with_cvm(cfg, 0.0, 0.0, 1),
        }
        runs = {}
        args = test + ["--start-stride", "4", "--threads", "2", "--quiet"]
        js = o("mod.json")
        run([a.lhmp, "predict", "--map", m, "--config", p, "--json", js] + args, o("mod.log"))
        runs["mod"] = json.load(open(js))["horizons"]
        js = o("cvm_noisy.json")
        run([a.lhmp, "predict", "--predictor", "cvm", "--config", p, "--json", js] + args,
            o("cvm_noisy.log"))
        runs["cvm_noisy"] = json.load(open(js))["horizons"]
        for name, text in variants.items():
            pv = o("P_%s.yaml" % name)
            with open(pv, "w") as g:
                g.write(text)
            js = o("cvm_%s.json" % name)
            run([a.lhmp, "predict", "--predictor", "cvm", "--config", pv, "--json", js] + args,
                o("cvm_%s.log" % name))
            runs["cvm_" + name] = json.load(open(js))["horizons"]
        results[scene] = runs
    with open(os.path.join(a.out, "heldback_%s.json" % a.map_type), "w") as g:
        json.dump(results, g, indent=2)
    label = {"mod": a.map_type + " (calibrated)", "cvm_noisy": "noisy CVM, calibrated",
             "cvm_raw": "noisy CVM, cvm-noise sigma", "cvm_det": "deterministic CVM"}
    print("| scene | predictor | n | KDE-NLL 4.8 / 12 s | minADE20 4.8 / 12 s [m] | "
          "point ADE 4.8 / 12 s [m] | in 50 % | in 90 % |")
    print("|---|---|---|---|---|---|---|---|")
    for scene, runs in results.items():
        for key in ("mod", "cvm_noisy", "cvm_raw", "cvm_det"):
            hs = runs[key]
            print("| %s | %s | %d | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | "
                  "%.2f / %.2f |" % (
                      scene, label[key], hs[0]["n"], hs[0]["kde_nll_mean"],
                      hs[1]["kde_nll_mean"], hs[0]["ade_min_k"], hs[1]["ade_min_k"],
                      hs[0]["ade_mean"], hs[1]["ade_mean"], hs[0]["kde_coverage_50"],
                      hs[1]["kde_coverage_50"], hs[0]["kde_coverage_90"],
                      hs[1]["kde_coverage_90"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
