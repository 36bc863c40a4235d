#!/usr/bin/env python3
"""The held-back check of issue #35 on public stand-ins, exactly its commands, on each
recording's training side only for every choice:

    lhmp train --data TRAIN --out M.nemo            (map type nemo)
    lhmp build --type cliff --data TRAIN --out M.lhmp (map type cliff)
    lhmp calibrate --data TRAIN --map-type T --out P_T.yaml   (its step 7 may choose the learned
                                                   forecaster or a pool: what P_T.yaml serves)
    lhmp predict --map M --data TEST --config P_T.yaml --start-stride 4
    lhmp predict --predictor cvm --data TEST --config P_T.yaml --start-stride 4   (calibrated noisy;
                                                   where P_T.yaml serves the forecaster alone, with
                                                   the point rule calibrate scored the CVMs with)
    the same with cvm-noise's sigma as they are (on TRAIN, 20 rollouts), and the deterministic CVM
    (cvm.rollouts: 1, sigma 0)

The constant velocities run on the first map type's config (P_nemo.yaml where nemo is run, as the
issue names it). Recordings and their TRAIN / TEST sides:

    SCENE               an ETH/UCY sgan file (crowds_zara03, students001, uni_examples under
                        $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data) with --persons train|test
                        (ids divisible by 10 are the test side)
    thor1, thor3        the public THOR runs ($LHMP_DATA_DIR/thor/exp-N-run-2.csv), split by time
                        blocks: --time-blocks 30 --block-modulus 5 --block-side train|test
    atc_blocks          the ATC day's train and test files pooled, --time-blocks 600
                        --block-modulus 5 --block-side train|test (docs/formats.md, "Time blocks")

    experiments/predictor_heldback.py LHMP OUT_DIR [--map-type cliff|nemo|both] RECORDING...

Writes OUT_DIR/heldback_<type>.json (every run's horizons, calibrate's wall time and choice, the goal rows)
and Markdown tables on stdout: every predictor, then the goals at 4.8 and 12 s (10 and 60 s at
1 Hz; NeMo against the better of the two noisy CVMs, against the deterministic CVM, and NeMo vs
CLiFF mean ADE on the windows of every recording pooled, paired). A recording whose outputs exist in OUT_DIR is not
rerun (delete them to rerun). Chooses nothing: `lhmp calibrate` chooses on the training side
itself; this scores it once.
"""
import argparse
import json
import os
import re
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

THOR = {"thor1": "exp-1-run-2.csv", "thor3": "exp-3-run-2.csv"}
THOR_BLOCKS = ["--time-blocks", "30", "--block-modulus", "5", "--block-side"]
ATC_BLOCKS = ["--time-blocks", "600", "--block-modulus", "5", "--block-side"]


def sides(name):
    """(TRAIN arguments, TEST arguments, the test side's start stride or None) of a recording."""
    if name in THOR:
        d = ["--data", os.path.join(common.data_dir(), "thor", THOR[name])]
        return d + THOR_BLOCKS + ["train"], d + THOR_BLOCKS + ["test"], "4"
    if name == "atc_blocks":
        d = ["--data"] + common.atc_files("")
        return d + ATC_BLOCKS + ["train"], d + ATC_BLOCKS + ["test"], None
    d = common.sgan(common.ethucy_file(name))
    return d + ["--persons", "train"], d + ["--persons", "test"], "4"


def with_cvm(text, h, s, k):
    """TEXT with the cvm section's sigma and rollouts replaced (only after 'cvm:')."""
    head, tail = text.split("\ncvm:\n", 1)
    tail = re.sub(r"(?m)^  heading_sigma_rad:.*$", "  heading_sigma_rad: %r" % h, tail)
    tail = re.sub(r"(?m)^  speed_sigma_mps:.*$", "  speed_sigma_mps: %r" % s, tail)
    tail = re.sub(r"(?m)^  rollouts:.*$", "  rollouts: %d" % k, tail)
    return head + "\ncvm:\n" + tail


def sampler_point_rule(text):
    """TEXT with `evaluation.point_prediction: model` (what calibrate writes where it chose the
    forecaster alone: its own point forecast) put back to the rule calibrate scored the constant
    velocities with (its comment line `evaluation.point_prediction = RULE`), so that the CVM rows
    stay the calibrated CVM's; any other config as it is."""
    if not re.search(r"(?m)^  point_prediction: model$", text):
        return text
    rule = re.search(r"(?m)^#   evaluation\.point_prediction = (\w+)", text)
    if not rule:
        sys.exit("predictor_heldback: the config names point_prediction: model and no calibrated "
                 "rule in its comments")
    return re.sub(r"(?m)^  point_prediction: model$", "  point_prediction: " + rule.group(1), text)


def chosen_predictor(config):
    """What `lhmp calibrate` chose (its step 7): the sampler (mod), the forecaster, or a pool with
    its share and point rule, and a spread scale other than 1."""
    kind = config["predictor"].get("type", "mod")
    f = config.get("forecaster", {})
    scale = f.get("spread_scale", 1.0)
    tail = ", spreads x %g" % scale if kind != "mod" and scale != 1.0 else ""
    if kind != "pool":
        return kind + (" (%s)" % tail[2:] if tail else "")
    return "pool %g (%s%s)" % (f["pool_share"], f["pool_point"], tail)


def at(hs, h):
    return next(x for x in hs if abs(x["horizon_s"] - h) < 1e-6)


def horizons(res):
    """The first and the last horizon of a recording's runs (4.8 and 12 s at 2.5 Hz, 10 and 60 s
    at 1 Hz: the protocols `lhmp calibrate` writes)."""
    hs = [x["horizon_s"] for x in next(iter(res["runs"].values()))]
    return hs[0], hs[-1]


def recording(lhmp, out, name, types):
    """Runs every step of one recording; returns {runs, calibrate_s}."""
    train, test, stride = sides(name)
    o = lambda n: os.path.join(out, "%s_%s" % (name, n))
    done = o("result.json")
    if os.path.exists(done):
        return common.load_json(done)
    args = test + ["--threads", "2", "--quiet"] + (["--start-stride", stride] if stride else [])
    runs, cal_s, configs, chosen = {}, {}, {}, {}
    for t in types:
        m = o("M.nemo" if t == "nemo" else "M.lhmp")
        if t == "nemo":
            common.run([lhmp, "train"] + train + ["--out", m, "--threads", "2"], log=o("train.log"))
        else:
            common.run([lhmp, "build", "--type", "cliff"] + train + ["--out", m, "--threads", "2"],
                       log=o("build.log"))
        p = o("P_%s.yaml" % t)
        t0 = time.time()
        cj = o("calibrate_%s.json" % t)
        common.run([lhmp, "calibrate"] + train + ["--map-type", t, "--out", p, "--threads", "2",
                                                  "--json", cj],
                   log=o("calibrate_%s.log" % t))
        cal_s[t] = round(time.time() - t0, 1)
        configs[t] = p
        chosen[t] = chosen_predictor(json.load(open(cj))["config"])
        js = o("%s.json" % t)
        common.run([lhmp, "predict", "--map", m, "--config", p, "--json", js, "--per-trajectory",
                    o("%s.csv" % t)] + args, log=o("%s.log" % t))
        runs[t] = json.load(open(js))["horizons"]
    p = configs[types[0]]
    cfg = sampler_point_rule(open(p).read())
    # cvm-noise's sigma as they are, on the training side with the config's windows.
    nj = o("cvm_noise.json")
    common.run([lhmp, "cvm-noise"] + train + ["--config", p, "--json", nj], log=o("cvm_noise.log"))
    raw = json.load(open(nj))["pooled"]
    variants = {"cvm_noisy": cfg,
                "cvm_raw": with_cvm(cfg, raw["heading_rms_rad"], raw["speed_rms_mps"], 20),
                "cvm_det": with_cvm(cfg, 0.0, 0.0, 1)}
    for key, text in variants.items():
        pv = o("P_%s.yaml" % key)
        common.atomic_write(pv, text)
        js = o("%s.json" % key)
        common.run([lhmp, "predict", "--predictor", "cvm", "--config", pv, "--json", js,
                    "--per-trajectory", o("%s.csv" % key)] + args, log=o("%s.log" % key))
        runs[key] = json.load(open(js))["horizons"]
    res = {"runs": runs, "calibrate_s": cal_s, "chosen": chosen, "cvm_config": types[0],
           "cvm_noise_sigma": [raw["heading_rms_rad"], raw["speed_rms_mps"]]}
    common.write_json(done, res)
    return res


def goals(name, res):
    """The goal rows of one recording at its first and last horizon (None without NeMo)."""
    runs = res["runs"]
    if "nemo" not in runs:
        return None
    row = {}
    for h in horizons(res):
        nemo = at(runs["nemo"], h)
        noisy = [at(runs[k], h) for k in ("cvm_noisy", "cvm_raw")]
        better = min(noisy, key=lambda x: x["kde_nll_mean"])  # the better distribution
        det = at(runs["cvm_det"], h)
        row[str(h)] = {
            "horizon_s": h,
            "n": nemo["n"],
            "kde_nll_nemo": nemo["kde_nll_mean"],
            "kde_nll_better_cvm": better["kde_nll_mean"],
            "kde_nll_gap": better["kde_nll_mean"] - nemo["kde_nll_mean"],
            # against the lower minADE of the two noisy CVMs (the stricter reading)
            "min_ade_ratio": nemo["ade_min_k"] / min(x["ade_min_k"] for x in noisy),
            "ade_ratio_det": nemo["ade_mean"] / det["ade_mean"],
        }
    return row


def pooled_nemo_vs_cliff(out, names):
    """Per horizon, NeMo vs CLiFF mean ADE on the windows both scored, every recording pooled."""
    a, b = {}, {}
    for name in names:
        pa, pb = (os.path.join(out, "%s_%s.csv" % (name, t)) for t in ("nemo", "cliff"))
        if not (os.path.exists(pa) and os.path.exists(pb)):
            continue
        a.update({(name + ":" + k[0], k[1]): v for k, v in common.load_traj(pa).items()})
        b.update({(name + ":" + k[0], k[1]): v for k, v in common.load_traj(pb).items()})
    out = {}
    for h, (n, m, lo, hi, p) in common.compare(a, b).items():
        keys = [k for k in a if k[1] == h and k in b]
        out[h] = {"n": n, "ade_nemo": common.mean([a[k] for k in keys]),
                  "ade_cliff": common.mean([b[k] for k in keys]), "diff": m, "ci95": [lo, hi],
                  "p_nemo_better": p}
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("lhmp")
    ap.add_argument("out")
    ap.add_argument("--map-type", default="cliff", choices=["cliff", "nemo", "both"])
    ap.add_argument("recordings", nargs="+")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    types = ["nemo", "cliff"] if a.map_type == "both" else [a.map_type]
    results = {r: recording(a.lhmp, a.out, r, types) for r in a.recordings}
    summary = {"recordings": results,
               "goals": {r: goals(r, res) for r, res in results.items()},
               "nemo_vs_cliff_pooled": pooled_nemo_vs_cliff(a.out, a.recordings)
               if a.map_type == "both" else None}
    common.write_json(os.path.join(a.out, "heldback_%s.json" % a.map_type), summary)
    label = {"nemo": "nemo (calibrated)", "cliff": "cliff (calibrated)",
             "cvm_noisy": "noisy CVM, calibrated", "cvm_raw": "noisy CVM, cvm-noise sigma",
             "cvm_det": "deterministic CVM"}
    print("What lhmp calibrate chose (the config's predictor.type; the rows named nemo / cliff "
          "below are what each config serves with its map):\n")
    print("| recording | " + " | ".join(types) + " |")
    print("|---|" + "---|" * len(types))
    for r, res in results.items():
        print("| %s | %s |" % (r, " | ".join(res.get("chosen", {}).get(t, "?") for t in types)))
    print()
    print("At 4.8 / 12 s (a 1 Hz recording such as ATC: its first and last horizon, 10 / 60 s).\n")
    print("| recording | predictor | n | KDE-NLL 4.8 / 12 s | minADE20 4.8 / 12 s [m] | "
          "point ADE 4.8 / 12 s [m] | in 50 % | in 90 % |")
    print("|---|---|---|---|---|---|---|---|")
    for r, res in results.items():
        for key in types + ["cvm_noisy", "cvm_raw", "cvm_det"]:
            h0, h1 = (at(res["runs"][key], h) for h in horizons(res))
            print("| %s | %s | %d | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | "
                  "%.2f / %.2f |" % (
                      r, label[key], h0["n"], h0["kde_nll_mean"], h1["kde_nll_mean"],
                      h0["ade_min_k"], h1["ade_min_k"], h0["ade_mean"], h1["ade_mean"],
                      h0["kde_coverage_50"], h1["kde_coverage_50"], h0["kde_coverage_90"],
                      h1["kde_coverage_90"]))
    if any(summary["goals"].values()):
        print("\n| recording | n (4.8 / 12 s) | KDE-NLL below the better noisy CVM (goal >= 1.0) | "
              "minADE20 / the lower noisy CVM's (<= 0.85) | point ADE / deterministic CVM "
              "(<= 0.88 / 0.75) | calibrate [s] |")
        print("|---|---|---|---|---|---|")
        for r, g in summary["goals"].items():
            if not g:
                continue
            x, y = g.values()
            cal = " / ".join("%s %.0f" % kv for kv in results[r]["calibrate_s"].items())
            print("| %s | %d / %d | %+.2f / %+.2f | %.2f / %.2f | %.2f / %.2f | %s |" % (
                r, x["n"], y["n"], x["kde_nll_gap"], y["kde_nll_gap"], x["min_ade_ratio"],
                y["min_ade_ratio"], x["ade_ratio_det"], y["ade_ratio_det"], cal))
    if summary["nemo_vs_cliff_pooled"]:
        print("\n| horizon | n | ADE NeMo / CLiFF [m] | NeMo - CLiFF, 95 % CI | p (NeMo better) |")
        print("|---|---|---|---|---|")
        for h, v in summary["nemo_vs_cliff_pooled"].items():
            print("| %s s | %d | %.3f / %.3f | %+.3f [%+.3f, %+.3f] | %.2g |" % (
                h, v["n"], v["ade_nemo"], v["ade_cliff"], v["diff"], v["ci95"][0], v["ci95"][1],
                v["p_nemo_better"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
