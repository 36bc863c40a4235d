#!/usr/bin/env python3
"""Long-term prediction on the ATC test split (docs/results.md section 4, paper Table 3;
docs/results/predictor.md): ADE/FDE per horizon for constant velocity and every available MoD.

A: configs/atc/lhmp.yaml (constant-velocity continuation where a map has no information); B: A with
the walkable-area mask; C: the published stop at the map's edge (and configs/atc/lhmp_published.yaml);
D: scored as the CLiFF-LHMP reference code scores (configs/atc/lhmp_published_code.yaml; with the
truncation alone: *_truncate), NeMo as the NeMo authors ran it (sampled hourly onto the full-day
CLiFF-map's locations, "nemo_hourly"). Maps that are not there are skipped. Then the curves, the
tables (experiments/predictor_table.py) and the paired comparisons (experiments/predictor_paired.py).
Chooses nothing: the shipped predictor configs were tuned on validation persons of the train
files (experiments/predictor_tune.py).

    experiments/predictor_atc.py
    LHMP=build/apps/lhmp OUT=out/predictor NEMO=results/nemo_atc/nemo.nemo \\
      CLIFF_HOURLY=out/classical/atc_cliff_hourly.yaml ONLINE=out/classical/atc_online_cliff.yaml \\
      STEF=out/classical/atc_stef.stef experiments/predictor_atc.py
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments import predictor_paired, predictor_table  # noqa: E402

CFG = "configs/atc/lhmp.yaml"
AUTHORS_ONLINE = "configs/atc/authors_online_cliff_hourly.yaml"
CURVES = ["cvm", "cvm_occupancy", "nemo", "nemo_occupancy", "cliff_full_day_occupancy",
          "cliff_hourly", "online_cliff", "stef", "cliff_full_day", "authors_online_hourly"]
PAIRS = [("nemo", "cvm"), ("nemo", "cliff_hourly"), ("nemo_occupancy", "cvm_occupancy"),
         ("nemo_occupancy", "cliff_full_day_occupancy"), ("nemo_occupancy", "cliff_hourly_stop"),
         ("cliff_full_day_occupancy", "cvm_occupancy"), ("nemo_hourly_code", "cliff_hourly_code"),
         ("nemo_hourly_code", "cliff_full_day_code"), ("nemo_hourly_code", "cvm_code"),
         ("cliff_hourly_code", "cvm_code"), ("nemo_hourly_truncate", "cliff_hourly_truncate")]


def derived(src, dst, key, value):
    """DST: the config SRC with KEY set to VALUE (common.set_key)."""
    with open(src) as f:
        common.atomic_write(dst, common.set_key(f.read(), key, value))
    return dst


def main():
    lhmp, out = common.entry("out/predictor")
    seed = common.env("SEED", "42")
    maps = {"NeMo": common.env("NEMO", "results/nemo_atc/nemo.nemo"),
            "hourly CLiFF": common.env("CLIFF_HOURLY", "out/classical/atc_cliff_hourly.yaml"),
            "online CLiFF": common.env("ONLINE", "out/classical/atc_online_cliff.yaml"),
            "STeF": common.env("STEF", "out/classical/atc_stef.stef")}
    full_day = common.authors_full_day_map()
    test, train = common.atc_files("test"), common.atc_files("train")
    # The published stop-at-the-edge behaviour with our nearest-location lookup (works for every map).
    stop_cfg = derived(CFG, f"{out}/lhmp_stop.yaml", "predictor.no_information", "stop")

    def predict(name, cfg, *args):
        # The group start velocity of configs/atc/lhmp.yaml (and the stop variant) looks at everyone
        # in the mall: the training split of the same hours as context (the baseline never uses it).
        context = ["--context-data", *train] if cfg in (CFG, stop_cfg) and "cvm" not in args else []
        print(f"== {name}", flush=True)
        common.run([lhmp, "predict", "--data", *test, *context, "--config", cfg, "--seed", seed,
                    "--quiet", "--json", f"{out}/{name}.json", "--per-trajectory",
                    f"{out}/{name}.traj.csv", *args])

    def have(label):
        if os.path.exists(maps[label]):
            return True
        print(f"-- skipping {label}: {maps[label]} not found")
        return False

    predict("cvm", CFG, "--predictor", "cvm")
    predict("cvm_occupancy", CFG, "--predictor", "cvm", "--occupancy", "configs/atc/map.yaml")
    # The authors' full-day CLiFF-map (built from the whole day, test persons included: not held out).
    predict("cliff_full_day", CFG, "--map", full_day, "--png", f"{out}/cliff_full_day.png")
    predict("cliff_full_day_stop", stop_cfg, "--map", full_day)
    predict("cliff_full_day_published", "configs/atc/lhmp_published.yaml", "--map", full_day)
    predict("cliff_full_day_occupancy", CFG, "--map", full_day, "--occupancy", "configs/atc/map.yaml",
            "--png", f"{out}/cliff_full_day_occupancy.png")
    # The authors' hourly online CLiFF-maps (also built from the whole day's train files).
    predict("authors_online_hourly", CFG, "--map", AUTHORS_ONLINE)
    predict("authors_online_hourly_stop", stop_cfg, "--map", AUTHORS_ONLINE)
    # Maps built by this project from the *_train files only.
    if have("NeMo"):
        predict("nemo", CFG, "--map", maps["NeMo"], "--png", f"{out}/nemo.png")
        predict("nemo_occupancy", CFG, "--map", maps["NeMo"], "--occupancy", "configs/atc/map.yaml")
    for label, name in (("hourly CLiFF", "cliff_hourly"), ("online CLiFF", "online_cliff"),
                        ("STeF", "stef")):
        if have(label):
            predict(name, CFG, "--map", maps[label])
            predict(f"{name}_stop", stop_cfg, "--map", maps[label])

    # Scored as the CLiFF-LHMP reference code scores (configs/atc/lhmp_published_code.yaml: stop at
    # the map's edge, largest p within r_s, stopped rollouts left out of the horizons they did not
    # reach, idle trajectories skipped), and with the truncation alone (*_truncate, idle filter
    # off). NeMo as the NeMo authors ran it: sampled at H:30 local time of each hour onto the
    # locations of the full-day CLiFF-map (their generate_MoD_files.py), one map per hour.
    code = "configs/atc/lhmp_published_code.yaml"
    variants = {"code": code, "truncate": derived(code, f"{out}/lhmp_truncate.yaml",
                                                  "evaluation.idle_window_points", 0)}
    nearest = {v: derived(c, f"{out}/lhmp_{v}_nearest.yaml", "predictor.location_choice", "nearest")
               for v, c in variants.items()}  # STeF: no p
    manifest = f"{out}/nemo_hourly/nemo_hourly.yaml"
    if have("NeMo"):
        os.makedirs(f"{out}/nemo_hourly", exist_ok=True)
        text = "type: sequence\ntime_base: hour_of_day\nutc_offset_h: 9\nmaps:\n"
        for h in range(9, 21):
            t = 1351004400 + h * 3600 + 1800  # 2012-10-24 H:30 in Japan (UTC+9)
            common.run([lhmp, "export", "--map", maps["NeMo"], "--locations-from", full_day,
                        "--format", "lhmp-discrete", "--time", t, "--out",
                        f"{out}/nemo_hourly/nemo_{h}.txt"], quiet=True)
            text += f"  - {{start: {h}, end: {h + 1}, file: nemo_{h}.txt, format: lhmp-discrete}}\n"
        common.atomic_write(manifest, text)
        predict("nemo_hourly", CFG, "--map", manifest)
    for v, cfg in variants.items():
        predict(f"cvm_{v}", cfg, "--predictor", "cvm")
        predict(f"cliff_full_day_{v}", cfg, "--map", full_day)
        predict(f"authors_online_hourly_{v}", cfg, "--map", AUTHORS_ONLINE)
        if os.path.exists(manifest):
            predict(f"nemo_hourly_{v}", cfg, "--map", manifest)
        for label, name in (("hourly CLiFF", "cliff_hourly"), ("online CLiFF", "online_cliff")):
            if have(label):
                predict(f"{name}_{v}", cfg, "--map", maps[label])
        if have("STeF"):
            predict(f"stef_{v}", nearest[v], "--map", maps["STeF"])

    # Curves of the main comparison (constant-velocity continuation) and the table.
    curves = [n for n in CURVES if os.path.exists(f"{out}/{n}.json")]
    for m in ("ade", "fde"):
        common.run([lhmp, "predict-plot", "--json", *[f"{out}/{n}.json" for n in curves], "--labels",
                    *curves, "--metric", m, "--title",
                    f"ATC test split: {m.upper()} of the most likely of k = 5 rollouts", "--png",
                    f"{out}/atc_{m}_curves.png"])
    runs = sorted(os.path.join(out, f) for f in os.listdir(out) if f.endswith(".json"))
    text = predictor_table.markdown(runs)
    common.atomic_write(f"{out}/table.md", text)
    sys.stdout.write(text)
    # Paired comparisons on the same trajectories (mean difference, 95 % CI, one-sided p).
    paired = []
    for a, b in PAIRS:
        if os.path.exists(f"{out}/{a}.traj.csv") and os.path.exists(f"{out}/{b}.traj.csv"):
            for m in ("ade", "fde"):
                paired += [f"#### {a} vs {b} ({m})",
                           *predictor_paired.markdown(f"{out}/{a}.traj.csv", f"{out}/{b}.traj.csv", m)]
    common.atomic_write(f"{out}/paired.md", "\n".join(paired) + "\n" if paired else "")


if __name__ == "__main__":
    main()
