#!/usr/bin/env python3
"""Measure the predictor against the goals of issue 14 on the test splits (docs/results/predictor.md).

ATC test split (*_test files), the shipped configs/atc/lhmp.yaml, a NeMo map trained by
configs/atc/nemo.yaml on the *_train files: NeMo vs the deterministic constant velocity (ADE per
horizon, ratio, paired one-sided p) in free space and with walls (configs/atc/map.yaml), and
KDE-NLL vs the noisy constant velocity (configs/atc/lhmp_cvm_noisy.yaml). ETH/UCY: per scene the
held-out persons at 4.8 s with configs/ethucy/lhmp.yaml, NeMo vs constant velocity; and the same
settings, unchanged, on the three ETH/UCY scenes no setting was tuned on (NEMO_HELD, maps of
experiments/nemo_noconfig.py): the carry-over proxy; and the carry-over check proper on a lab's runs
with the lab's own CLiFF-maps (the public THÖR runs, optional files under LAB_DIR, default
$LHMP_DATA_DIR/thor; skipped without them). Beside the goals, not counted: the ETH/UCY test
persons predicted from a window every STRIDE seconds (default 0.4), NeMo and the CLiFF-maps of
CLIFF_ETH (experiments/classical_ethucy.py) against constant velocity, tested over persons. The group
start velocity's neighbours are everyone in the recordings: on ATC the *_train files of the same
hours are passed as --context-data, on ETH/UCY each scene file holds everyone.
Chooses nothing: the settings come from experiments/predictor_tune.py on training persons.

Usage:
  LHMP=build/apps/lhmp NEMO=out/nemo_atc/nemo.nemo NEMO_ETH=out/nemo_ethucy \
    NEMO_HELD=out/noconfig CLIFF_ETH=out/classical_ethucy OUT=out/predictor_goals \
    experiments/predictor_goals.py
Writes OUT/goals.md and OUT/goals.json; the runs' JSON and per-trajectory CSV under OUT/.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

ROOT = common.ROOT
LHMP = common.lhmp_binary()
DATA_DIR = common.data_dir()
OUT = os.environ.get("OUT", os.path.join(ROOT, "out/predictor_goals"))
NEMO = os.environ.get("NEMO", os.path.join(ROOT, "out/nemo_atc/nemo.nemo"))
NEMO_ETH = os.environ.get("NEMO_ETH", os.path.join(ROOT, "out/nemo_ethucy"))
# Carry-over check: NeMo maps of the ETH/UCY scenes nobody tuned on (experiments/nemo_noconfig.py
# writes NEMO_HELD/<scene>.nemo, trained without a config on their train persons).
NEMO_HELD = os.environ.get("NEMO_HELD", os.path.join(ROOT, "out/noconfig"))
HELD_SCENES = common.HELD_SCENES
# Carry-over on a lab's recordings with the lab's own CLiFF-maps: the public THÖR runs that the
# CLiFF-LHMP code predicts (2.5 Hz, `atc` layout; optional files of scripts/get-data under
# LAB_DIR). Skipped when they are absent. Nothing was ever tuned on them.
LAB_DIR = os.environ.get("LAB_DIR", os.path.join(DATA_DIR, "thor"))
LAB_RUNS = [("thor1", "exp-1-run-2.csv", "thor1_cliff.csv"), ("thor3", "exp-3-run-2.csv", "thor3_cliff.csv")]
LAB_SEEDS = [str(k) for k in range(1, 9)]  # the spread over rollout seeds, beside SEED
# Record only: the constant velocity with longer start-velocity windows than the config's.
LAB_CVM_WINDOWS = ["1", "1.5", "3"]
# The usual every-frame ETH/UCY windows (lhmp predict --start-stride), reported beside the goals.
STRIDE = os.environ.get("STRIDE", "0.4")
CLIFF_ETH = os.environ.get("CLIFF_ETH", os.path.join(ROOT, "out/classical_ethucy"))
SEED = os.environ.get("SEED", "42")
THREADS = os.environ.get("THREADS", "0")
CFG = os.path.join(ROOT, "configs/atc/lhmp.yaml")
CFG_NOISY = os.path.join(ROOT, "configs/atc/lhmp_cvm_noisy.yaml")
# CFG_ETH: another ETH/UCY predictor config for a record-only comparison (default the shipped one).
CFG_ETH = os.environ.get("CFG_ETH", os.path.join(ROOT, "configs/ethucy/lhmp.yaml"))
OCC = os.path.join(ROOT, "configs/atc/map.yaml")
SCENES = common.SCENES


def predict(name, args, seed=None):
    js = os.path.join(OUT, name + ".json")
    cmd = [LHMP, "predict", *args, "--seed", seed or SEED, "--threads", THREADS, "--quiet", "--json", js,
           "--per-trajectory", os.path.join(OUT, name + ".traj.csv")]
    common.run(cmd, echo=True, quiet=True)
    with open(js) as f:
        return json.load(f)


def eth_args(scene, *extra):
    """The arguments of lhmp predict on the scene's test persons with CFG_ETH, or None where the
    scene's file is missing."""
    data = common.ethucy_file(scene)
    if not os.path.exists(data):
        return None
    return [*common.sgan(data), "--persons", "test", "--config", CFG_ETH, *extra]


def p_at(pr, horizon_s):
    """The one-sided p of a paired comparison at HORIZON_S (NaN where it has none)."""
    x = common.at_horizon(pr, horizon_s)
    return x[4] if x else float("nan")


def paired_persons(a, b, metric="ade"):
    """Paired test over persons (each person's mean over its windows): windows of one person
    overlap, so they are not independent samples."""
    return common.compare(common.load_persons(os.path.join(OUT, a + ".traj.csv"), metric),
                          common.load_persons(os.path.join(OUT, b + ".traj.csv"), metric))


def paired(a, b, metric="ade"):
    return common.compare(common.load_traj(os.path.join(OUT, a + ".traj.csv"), metric),
                          common.load_traj(os.path.join(OUT, b + ".traj.csv"), metric))


def main():
    os.makedirs(OUT, exist_ok=True)
    test = common.atc_files("test")
    if not test:
        sys.exit(f"no *_test.csv.gz under {common.atc_dir()}")
    # Everyone else in the mall at the time: the group start velocity's neighbours (the test files
    # hold a tenth of each hour's people).
    train = common.atc_files("train")
    context = ["--context-data", *train] if train else []
    runs = {}
    with open(CFG) as f:
        text = f.read()
    sections = [ln for ln in text.splitlines() if ln and not ln.startswith((" ", "#"))]
    if sections[-1] != "cvm:":
        sys.exit(f"{CFG}: expected the cvm: section last (the decayed baseline's keys go there)")
    keys = {}
    for ln in text.splitlines():
        for k in ("speed_decay_time_s", "speed_decay_exponent"):
            if ln.strip().startswith(k + ":"):
                keys[k] = ln.split(":", 1)[1].split("#")[0].strip()
    decay_cfg = os.path.join(OUT, "lhmp_cvm_decay.yaml")
    with open(decay_cfg, "w") as f:
        f.write(text.rstrip("\n") + "\n" + "".join(f"  {k}: {v}\n" for k, v in keys.items()))
    for walls in (False, True):
        sfx = "_walls" if walls else ""
        occ = ["--occupancy", OCC] if walls else []
        runs["cvm" + sfx] = predict("cvm" + sfx, ["--predictor", "cvm", "--data", *test,
                                                  "--config", CFG, *occ])
        runs["cvm_noisy" + sfx] = predict("cvm_noisy" + sfx, ["--predictor", "cvm", "--data",
                                                              *test, "--config", CFG_NOISY, *occ])
        runs["nemo" + sfx] = predict("nemo" + sfx, ["--map", NEMO, "--data", *test, *context,
                                                    "--config", CFG, *occ])
        # The constant velocity with the MoD predictor's speed decay: how much of the gain is the
        # speed model and how much the map (not a goal; reported beside them).
        runs["cvm_decay" + sfx] = predict("cvm_decay" + sfx, ["--predictor", "cvm", "--data",
                                                              *test, "--config", decay_cfg, *occ])
    md = ["# Issue 14 goals on the test splits", "",
          f"ATC: {runs['nemo']['evaluated']} test trajectories, NeMo map `{NEMO}`, point prediction "
          f"`{runs['nemo']['point_prediction']}`, k = {runs['nemo']['config']['predictor']['num_rollouts']}; "
          f"predict_s {runs['nemo']['predict_s']:.2f} s ({runs['nemo']['rollouts_per_s']:.0f} "
          f"rollouts/s, load average {os.getloadavg()[0]:.1f} when summarised).", ""]
    summary = {"atc": {}, "ethucy": {}}
    for walls in (False, True):
        sfx = "_walls" if walls else ""
        nemo, cvm, noisy = runs["nemo" + sfx], runs["cvm" + sfx], runs["cvm_noisy" + sfx]
        p_ade = paired("nemo" + sfx, "cvm" + sfx)
        md += [f"## ATC, {'with walls' if walls else 'free space'}", "",
               "| horizon [s] | n | ADE NeMo [m] | ADE CVM [m] | ratio | p (NeMo < CVM) | "
               "FDE NeMo / CVM | minADE NeMo | KDE-NLL NeMo | KDE-NLL noisy CVM | "
               "KDE-NLL CVM | ADE CVM + speed decay [m] | NeMo / (CVM + decay) |",
               "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        rows = []
        decay = runs["cvm_decay" + sfx]
        for hn, hc, hz, hd in zip(nemo["horizons"], cvm["horizons"], noisy["horizons"],
                                  decay["horizons"]):
            p = p_at(p_ade, hn["horizon_s"])
            ratio = hn["ade_mean"] / hc["ade_mean"]
            rows.append({"horizon_s": hn["horizon_s"], "n": hn["n"], "ade": hn["ade_mean"],
                         "ade_cvm": hc["ade_mean"], "ratio": ratio, "p": p,
                         "kde_nll": hn["kde_nll_mean"], "kde_nll_noisy_cvm": hz["kde_nll_mean"],
                         "ade_cvm_decay": hd["ade_mean"]})
            md.append(f"| {hn['horizon_s']:g} | {hn['n']} | {hn['ade_mean']:.2f} | "
                      f"{hc['ade_mean']:.2f} | {ratio:.3f} | {p:.2g} | {hn['fde_mean']:.2f} / "
                      f"{hc['fde_mean']:.2f} | {hn['ade_min_k']:.2f} | {hn['kde_nll_mean']:.2f} | "
                      f"{hz['kde_nll_mean']:.2f} | {hc['kde_nll_mean']:.2f} | "
                      f"{hd['ade_mean']:.2f} | {hn['ade_mean'] / hd['ade_mean']:.3f} |")
        summary["atc"]["walls" if walls else "free"] = rows
        md.append("")
        md.append("All point predictions (ADE ratio to CVM): " + "; ".join(
            f"{p}: " + " ".join(f"{h['by_point_prediction'][p]['ade_mean'] / c['ade_mean']:.3f}"
                                for h, c in zip(nemo["horizons"], cvm["horizons"]))
            for p in nemo["horizons"][0]["by_point_prediction"]))
        md.append("")

    # Curves over the horizon: ADE, FDE, minADE (best of k) and KDE-NLL of NeMo, the deterministic
    # and the noisy constant velocity, free space and with walls.
    curves = []
    for metric in ("ade", "fde", "min_ade", "kde_nll"):
        for walls in (False, True):
            sfx = "_walls" if walls else ""
            png = os.path.join(OUT, f"atc_{metric}{sfx}.png")
            names = ["nemo" + sfx, "cvm" + sfx, "cvm_noisy" + sfx]
            cmd = [LHMP, "predict-plot", "--json", *[os.path.join(OUT, n + ".json") for n in names],
                   "--labels", "NeMo", "constant velocity", "noisy constant velocity",
                   "--metric", metric, "--png", png, "--title",
                   f"ATC test, {'with walls' if walls else 'free space'}: {metric}"]
            if common.run(cmd, echo=True, quiet=True, check=False) == 0:
                curves.append(png)
    md += ["Curves: " + ", ".join(f"`{os.path.relpath(c, OUT)}`" for c in curves), ""]
    md += ["## ETH/UCY at 4.8 s (held-out persons, configs/ethucy/lhmp.yaml)", "",
           "| scene | n | ADE NeMo | ADE CVM | ratio | p | FDE NeMo / CVM |", "|---|---|---|---|---|---|---|"]
    for s in SCENES:
        m = os.path.join(NEMO_ETH, f"nemo_{s}.nemo")
        args = eth_args(s)
        if not os.path.exists(m) or not args:
            md.append(f"| {s} | map or data missing | | | | | |")
            continue
        c = predict(f"eth_{s}_cvm", ["--predictor", "cvm", *args])
        n = predict(f"eth_{s}_nemo", ["--map", m, *args])
        hn, hc = n["horizons"][0], c["horizons"][0]
        p = p_at(paired(f"eth_{s}_nemo", f"eth_{s}_cvm"), hn["horizon_s"])
        ratio = hn["ade_mean"] / hc["ade_mean"]
        summary["ethucy"][s] = {"n": hn["n"], "ade": hn["ade_mean"], "ade_cvm": hc["ade_mean"],
                                "ratio": ratio, "p": p}
        md.append(f"| {s} | {hn['n']} | {hn['ade_mean']:.3f} | {hc['ade_mean']:.3f} | "
                  f"{ratio:.3f} | {p:.2g} | {hn['fde_mean']:.3f} / {hc['fde_mean']:.3f} |")
    md.append("")
    # The same test persons, predicted from a window every STRIDE seconds (not a goal: more
    # predictions per person, people who stand or turn included; p over persons).
    md += [f"## ETH/UCY with a window every {STRIDE} s (`--start-stride {STRIDE}`; not a goal)", "",
           "Test persons as above, predicted from every window that reaches the horizon; ratio of "
           "the mean ADE over windows; p: one-sided paired t-test over persons (each person's mean "
           "over its windows). CLiFF: the maps of `experiments/classical_ethucy.py` "
           "(configs/ethucy/cliff.yaml).", "",
           "| scene | horizon [s] | windows | persons | CVM ADE | NeMo / CVM (p) | CLiFF / CVM (p) |",
           "|---|---|---|---|---|---|---|"]
    windows = {}
    for s in SCENES:
        maps = [("nemo", os.path.join(NEMO_ETH, f"nemo_{s}.nemo")),
                ("cliff", os.path.join(CLIFF_ETH, f"{s}_cliff.lhmp"))]
        args = eth_args(s, "--start-stride", STRIDE)
        if not args or not any(os.path.exists(m) for _, m in maps):
            md.append(f"| {s} | maps or data missing | | | | | |")
            continue
        c = predict(f"ethw_{s}_cvm", ["--predictor", "cvm", *args])
        res = {}
        for kind, m in maps:
            if os.path.exists(m):
                res[kind] = (predict(f"ethw_{s}_{kind}", ["--map", m, *args]),
                             paired_persons(f"ethw_{s}_{kind}", f"ethw_{s}_cvm"))
        for i, hc in enumerate(c["horizons"]):
            if not hc["n"]:
                continue
            key = f"{hc['horizon_s']:g}"
            cells, row = [], {"windows": hc["n"], "ade_cvm": hc["ade_mean"]}
            persons = 0
            for kind in ("nemo", "cliff"):
                if kind not in res:
                    cells.append("—")
                    continue
                j, pr = res[kind]
                at = common.at_horizon(pr, hc["horizon_s"])
                p = at[4] if at else float("nan")
                persons = at[0] if at else persons
                ratio = j["horizons"][i]["ade_mean"] / hc["ade_mean"]
                row[kind] = {"ratio": ratio, "p": p}
                cells.append(f"{ratio:.3f} ({p:.2g})")
            row["persons"] = persons
            windows.setdefault(s, {})[key] = row
            md.append(f"| {s} | {key} | {hc['n']} | {persons} | {hc['ade_mean']:.3f} | "
                      f"{cells[0]} | {cells[1]} |")
    summary["ethucy_windows"] = windows
    md.append("")
    # Carry-over: the shipped ETH/UCY settings, unchanged, on scenes no setting was tuned on, with
    # the NeMo and the CLiFF-map that `lhmp train` / `lhmp build` make without a config.
    md += ["## Carry-over: ETH/UCY scenes nobody tuned on (configs/ethucy/lhmp.yaml unchanged)", "",
           "Maps trained or built without a config on each scene's train persons "
           "(`experiments/nemo_noconfig.py`: `SCENE.nemo`, `SCENE.cliff.lhmp`), test persons "
           "(id % 10 == 0); every horizon of the config.", "",
           "| scene | map | horizon [s] | n | ADE map | ADE CVM | ratio | p |",
           "|---|---|---|---|---|---|---|---|"]
    held = {}
    for s in HELD_SCENES:
        maps = [(kind, os.path.join(NEMO_HELD, f"{s}.{ext}"))
                for kind, ext in (("nemo", "nemo"), ("cliff", "cliff.lhmp"))]
        args = eth_args(s)
        if not args or not any(os.path.exists(m) for _, m in maps):
            md.append(f"| {s} | maps or data missing | | | | | | |")
            continue
        c = predict(f"held_{s}_cvm", ["--predictor", "cvm", *args])
        for kind, m in maps:
            if not os.path.exists(m):
                continue
            n = predict(f"held_{s}_{kind}", ["--map", m, *args])
            pr = paired(f"held_{s}_{kind}", f"held_{s}_cvm")
            for hn, hc in zip(n["horizons"], c["horizons"]):
                if not hn["n"]:
                    continue
                p = p_at(pr, hn["horizon_s"])
                ratio = hn["ade_mean"] / hc["ade_mean"]
                held.setdefault(kind, {}).setdefault(s, []).append(
                    {"horizon_s": hn["horizon_s"], "n": hn["n"], "ratio": ratio, "p": p})
                md.append(f"| {s} | {'NeMo' if kind == 'nemo' else 'CLiFF'} | {hn['horizon_s']:g} | "
                          f"{hn['n']} | {hn['ade_mean']:.3f} | {hc['ade_mean']:.3f} | {ratio:.3f} | "
                          f"{p:.2g} |")
    summary["carry_over"] = held
    md.append("")
    lab = lab_carry_over(md)
    summary["carry_over_lab"] = lab
    # Goals.
    f_rows, w_rows = summary["atc"]["free"], summary["atc"]["walls"]
    goals = [
        ("60 s ADE ≤ 0.70 × CVM, free space", f_rows[-1]["ratio"] <= 0.70, f"{f_rows[-1]['ratio']:.3f}"),
        ("60 s ADE ≤ 0.75 × CVM, with walls", w_rows[-1]["ratio"] <= 0.75, f"{w_rows[-1]['ratio']:.3f}"),
    ]
    for label, rows in (("free space", f_rows), ("with walls", w_rows)):
        worst = max(r["ratio"] for r in rows)
        worst_p = max(r["p"] for r in rows)
        goals.append((f"ADE ≤ 0.85 × CVM at every horizon 10–60 s, p < 0.001, {label}",
                      worst <= 0.85 and worst_p < 0.001, f"worst ratio {worst:.3f}, worst p {worst_p:.2g}"))
        below = all(r["kde_nll"] < r["kde_nll_noisy_cvm"] for r in rows)
        goals.append((f"KDE-NLL below the noisy CVM at every horizon, {label}", below,
                      " ".join(f"{r['kde_nll']:.2f}/{r['kde_nll_noisy_cvm']:.2f}" for r in rows)))
    eth = summary["ethucy"]
    at_or_below = sum(1 for v in eth.values() if v["ratio"] <= 1.0)
    goals.append(("ETH/UCY 4.8 s: NeMo ≤ CVM on ≥ 4 of 5 scenes", at_or_below >= 4 and len(eth) == 5,
                  f"{at_or_below} of {len(eth)}"))
    for kind, label in (("nemo", "NeMo"), ("cliff", "CLiFF")):
        rows = held.get(kind, {})
        if rows:
            worst = max(r["ratio"] for scene in rows.values() for r in scene)
            goals.append((f"carry-over proxy ({label} maps): ≤ 0.90 × CVM at every horizon on the "
                           "untuned ETH/UCY scenes", worst <= 0.90 and len(rows) == len(HELD_SCENES),
                           f"worst ratio {worst:.3f} over {len(rows)} scenes"))
    if lab:
        worst = max(r["ratio"] for rows in lab.values() for r in rows)
        worst_seeds = max(r["ratio_seeds_max"] for rows in lab.values() for r in rows)
        goals.append(("carry-over: ≤ 0.90 × CVM at every horizon on a lab's runs with its own "
                      "CLiFF-maps (THÖR)", worst <= 0.90 and len(lab) == len(LAB_RUNS),
                      f"worst ratio {worst:.3f} over {len(lab)} runs (seeds {LAB_SEEDS[0]}–"
                      f"{LAB_SEEDS[-1]}: at most {worst_seeds:.3f})"))
    md += ["## Goals", "", "| goal | met | value |", "|---|---|---|"]
    md += [f"| {g} | {'yes' if ok else 'no'} | {v} |" for g, ok, v in goals]
    summary["goals"] = [{"goal": g, "met": ok, "value": v} for g, ok, v in goals]
    with open(os.path.join(OUT, "goals.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    # The short block docs/results.md carries (scripts/reproduce_report.py includes it verbatim).
    short = ["### Issue 14 goals (`experiments/predictor_goals.py`)", "",
             f"Shipped `configs/atc/lhmp.yaml` (point prediction `{runs['nemo']['point_prediction']}`, "
             f"k = {runs['nemo']['config']['predictor']['num_rollouts']}), NeMo vs the deterministic "
             "constant velocity (ADE ratio, paired one-sided p) and KDE-NLL vs the noisy one "
             "(`configs/atc/lhmp_cvm_noisy.yaml`); details in "
             "[results/predictor.md](results/predictor.md).", "",
             "| horizon [s] | n | free: ADE ratio (p) | free: KDE-NLL NeMo / noisy CVM | "
             "walls: ADE ratio (p) | walls: KDE-NLL NeMo / noisy CVM |", "|---|---|---|---|---|---|"]
    for rf, rw in zip(f_rows, w_rows):
        short.append(f"| {rf['horizon_s']:g} | {rf['n']} | {rf['ratio']:.3f} ({rf['p']:.2g}) | "
                     f"{rf['kde_nll']:.2f} / {rf['kde_nll_noisy_cvm']:.2f} | {rw['ratio']:.3f} "
                     f"({rw['p']:.2g}) | {rw['kde_nll']:.2f} / {rw['kde_nll_noisy_cvm']:.2f} |")
    short += ["", "ETH/UCY 4.8 s, ADE NeMo / CVM (n): " + ", ".join(
        f"{s} {v['ade']:.3f} / {v['ade_cvm']:.3f} ({v['n']})" for s, v in eth.items())]
    if windows:
        short += ["", f"The same persons with a window every {STRIDE} s (not a goal), 4.8 s, "
                  "NeMo / CVM and CLiFF / CVM (windows): " + ", ".join(
                      f"{s} {w['4.8']['nemo']['ratio']:.3f} / {w['4.8']['cliff']['ratio']:.3f} "
                      f"({w['4.8']['windows']})" for s, w in windows.items()
                      if "4.8" in w and "nemo" in w["4.8"] and "cliff" in w["4.8"])]
    short += ["",
        "| goal | met | value |", "|---|---|---|"]
    short += [f"| {g} | {'yes' if ok else 'no'} | {v} |" for g, ok, v in goals]
    tmp = os.path.join(OUT, "goals_short.md.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(short) + "\n")
    os.replace(tmp, os.path.join(OUT, "goals_short.md"))
    with open(os.path.join(OUT, "goals.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print("\n".join(md))


def cvm_window_config(sigma):
    """CFG_ETH with the cvm: section's velocity_sigma_steps set to sigma (written under OUT)."""
    with open(CFG_ETH) as f:
        lines = f.read().splitlines()
    out, in_cvm, done = [], False, False
    for ln in lines:
        if ln and not ln.startswith((" ", "#")):
            in_cvm = ln.startswith("cvm:")
        if in_cvm and ln.strip().startswith("velocity_sigma_steps:"):
            ln, done = f"  velocity_sigma_steps: {sigma}", True
        out.append(ln)
    if not done:
        sys.exit(f"{CFG_ETH}: no cvm.velocity_sigma_steps to vary")
    path = os.path.join(OUT, f"lab_cvm_window_{sigma}.yaml")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")
    return path


def lab_carry_over(md):
    """The shipped ETH/UCY settings, unchanged, on the lab runs with the lab's maps: per run and
    horizon the ratio to the config's constant velocity (paired p over trajectories), its largest
    value over LAB_SEEDS, best of k, and (record) the ratio to constant velocity with longer
    windows. Returns {} when the files are absent."""
    runs = [(name, os.path.join(LAB_DIR, d), os.path.join(LAB_DIR, m)) for name, d, m in LAB_RUNS]
    md += ["## Carry-over: a lab's runs with its own CLiFF-maps (THÖR; configs/ethucy/lhmp.yaml "
           "unchanged)", ""]
    if not all(os.path.exists(d) and os.path.exists(m) for _, d, m in runs):
        md += [f"Not run: the optional THÖR files are not under {LAB_DIR} (scripts/get-data "
               "installs them where its source has them).", ""]
        return {}
    md += ["The public THÖR runs and the CLiFF-maps the CLiFF-LHMP code predicts them with "
           "(2.5 Hz, `--data-format atc`, every person of the run). Ratio = MoD point prediction / "
           "the config's constant velocity (ADE), p one-sided paired over trajectories; seeds: the "
           f"largest ratio over seeds {LAB_SEEDS[0]}–{LAB_SEEDS[-1]}; min-k: best of k / CVM. "
           "Record only: the ratio to constant velocity with start-velocity windows of "
           + ", ".join(LAB_CVM_WINDOWS) + " steps.", "",
           "| run | horizon [s] | n | ADE map | ADE CVM | ratio | p | seeds: max | min-k | "
           + " | ".join(f"vs CVM {w}" for w in LAB_CVM_WINDOWS) + " |",
           "|---|---|---|---|---|---|---|---|---|" + "---|" * len(LAB_CVM_WINDOWS)]
    out = {}
    wcfg = {w: cvm_window_config(w) for w in LAB_CVM_WINDOWS}
    for name, data, mp in runs:
        args = ["--data", data, "--data-format", "atc", "--config", CFG_ETH]
        c = predict(f"lab_{name}_cvm", ["--predictor", "cvm", *args])
        cw = {w: predict(f"lab_{name}_cvm_w{w}", ["--predictor", "cvm", "--data", data,
                                                   "--data-format", "atc", "--config", wcfg[w]])
              for w in LAB_CVM_WINDOWS}
        m = predict(f"lab_{name}_cliff", ["--map", mp, *args])
        seeds = [predict(f"lab_{name}_cliff_s{k}", ["--map", mp, *args], seed=k) for k in LAB_SEEDS]
        pr = paired(f"lab_{name}_cliff", f"lab_{name}_cvm")
        for i, (hm, hc) in enumerate(zip(m["horizons"], c["horizons"])):
            if not hm["n"]:
                continue
            p = p_at(pr, hm["horizon_s"])
            ratio = hm["ade_mean"] / hc["ade_mean"]
            smax = max(r["horizons"][i]["ade_mean"] for r in seeds) / hc["ade_mean"]
            vs = {w: hm["ade_mean"] / cw[w]["horizons"][i]["ade_mean"] for w in LAB_CVM_WINDOWS}
            out.setdefault(name, []).append(
                {"horizon_s": hm["horizon_s"], "n": hm["n"], "ade": hm["ade_mean"],
                 "ade_cvm": hc["ade_mean"], "ratio": ratio, "p": p, "ratio_seeds_max": smax,
                 "ratio_min_k": hm["ade_min_k"] / hc["ade_mean"], "ratio_vs_cvm_windows": vs})
            md.append(f"| {name} | {hm['horizon_s']:g} | {hm['n']} | {hm['ade_mean']:.3f} | "
                      f"{hc['ade_mean']:.3f} | {ratio:.3f} | {p:.2g} | {smax:.3f} | "
                      f"{hm['ade_min_k'] / hc['ade_mean']:.3f} | "
                      + " | ".join(f"{vs[w]:.3f}" for w in LAB_CVM_WINDOWS) + " |")
    md.append("")
    return out


if __name__ == "__main__":
    main()
