#!/usr/bin/python3
"""The learned forecasters on the public stand-ins for the held-back recordings (issue 40's goal
"point ADE, held-back recordings"; docs/results/forecaster.md): exactly the no-config path a user
runs, per recording on its training side only, scored once on its test side.

Recordings and their sides (the splits the other held-back entries use; none is new):
  crowds_zara03, students001, uni_examples: the ETH/UCY scenes no config was chosen on
      (common.HELD_SCENES), one sgan file, --persons train | test (the person split, as
      experiments/nemo_noconfig.py and experiments/predictor_heldback.py);
  thor1, thor3: the public THÖR runs (exp-1-run-2.csv, exp-3-run-2.csv; docs/data.md), the
      time-block split of experiments/nemo_vs_cliff_ethucy.py (30 s blocks, every 5th test).
Per recording (TRAIN / TEST: those data arguments; every command without --config):
  lhmp train --data TRAIN --out M.nemo
  lhmp train-forecaster --data TRAIN --map M.nemo --out mix_s0.lhmpf        (the default kind)
      the same with --seed 1, 2; and --zero-map-inputs (no map), seeds 0-2 (the map matters);
      a record: --fold-maps A B (cross-fitted features; A, B: lhmp train without a config on
      the training side's odd-id / even-id persons), seeds 0-2
  lhmp train-forecaster --kind mlp --data TRAIN --out mlp_s0.lhmpf          (the built-in MLP)
  experiments/forecaster_peer.py on TRAIN (the PyTorch peer, seed 0, dt, observed points and
      horizon from the no-config models, the bounds the MLP's: the training data's extent)
  lhmp predict --predictor forecaster --forecaster F.lhmpf [--map M.nemo] --data TEST
      (the product's windows), the same with the derived protocol plus
      evaluation.window_rule: peer and point_prediction: model (the peer's windows; the no-config
      forecaster's own point forecast), and with --start-stride 4 (more windows,
      a record beside the goal), the deterministic CVM the same three ways
All with --threads 2, predict with --seed 42. Point ADE at 4.8 and 12 s, ratios to the peer and
the built-in MLP, the paired one-sided t-test over persons (common.load_persons, common.compare),
minADE20, the standard KDE-NLL and the exact NLL at k = 20, per recording and pooled.
Chooses nothing: the forecaster's no-config settings are the product's, and nothing here is
tuned; the test sides are scored once.

    experiments/forecaster_heldback.py [recording ...]    (OUT default out/forecaster_heldback;
        LHMP the binary). Models and predictions already in OUT are kept (a rerun resumes).
Writes OUT/summary.json and OUT/tables.md (also on stdout). The peer needs python3-torch
(/usr/bin/python3, as experiments/forecaster_peer.py).
"""
import csv
import io
import json
import math
import os
import resource
import sys
import time
from contextlib import redirect_stderr, redirect_stdout

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.nemo_vs_cliff_ethucy import SIDES  # noqa: E402

HORIZONS = (4.8, 12.0)
SEEDS = ("0", "1", "2")
THREADS = "2"
BLOCK_S, BLOCK_MODULUS = 30.0, 5  # SIDES["blocks"], for the peer's copy of the THÖR sides


def recordings():
    """name -> (data arguments, train selection, test selection, kind)."""
    rec = {}
    for s in common.HELD_SCENES:
        rec[s] = (common.sgan(common.ethucy_file(s)), ["--persons", "train"],
                  ["--persons", "test"], "sgan")
    for name, f in (("thor1", "exp-1-run-2.csv"), ("thor3", "exp-3-run-2.csv")):
        rec[name] = (["--data", os.path.join(common.data_dir(), "thor", f), "--data-format", "atc"],
                     *SIDES["blocks"], "atc")
    return rec


def timed(cmd, log, times, key):
    """common.run of CMD into LOG; its wall and CPU seconds into TIMES[KEY]."""
    r0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.time()
    common.run(cmd, log=log)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    times[key] = {"wall_s": round(time.time() - t0, 2),
                  "cpu_s": round(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime, 2)}


def model_header(path):
    with open(path, "rb") as f:
        f.readline(), f.readline()
        return json.loads(f.readline().decode())


# --- the peer: the selected sides in the atc layout, experiments/forecaster_peer.py on them ------

def side_rows(kind, data, test):
    """(t, person, x, y) of one side, as lhmp reads it: sgan t = frame * 0.04 s, the person split
    by common.is_test_person; atc the time blocks of SIDES["blocks"]."""
    path = data[1]
    with open(path) as f:
        for line in f:
            c = line.replace(",", " ").split()
            if len(c) < 4:
                continue
            if kind == "sgan":
                t, pid, x, y = float(c[0]) * 0.04, int(float(c[1])), float(c[2]), float(c[3])
                keep = common.is_test_person(pid) == test
            else:
                t, pid, x, y = float(c[0]), int(float(c[1])), float(c[2]), float(c[3])
                keep = (math.floor(t / BLOCK_S) % BLOCK_MODULUS == 0) == test
            if keep:
                yield t, pid, x, y


def write_side(path, rows):
    if not os.path.exists(path):
        common.atomic_write(path, "".join(f"{t!r},{p},{x!r},{y!r},0,0\n" for t, p, x, y in rows))
    return path


def peer(train_csv, test_csv, head, seed, out_json, out_traj, times):
    """experiments/forecaster_peer.py trained on TRAIN_CSV, scored on TEST_CSV (its windows), run
    in this process so that its network can be scored per track too: OUT_JSON its own result,
    OUT_TRAJ per track and horizon (the columns of lhmp predict --per-trajectory it has)."""
    if os.path.exists(out_json) and os.path.exists(out_traj):
        return common.load_json(out_json)
    import numpy as np
    import torch
    from experiments import forecaster_peer as fp

    dt, obs = head["dt_s"], head["observe_points"]
    bounds = head["bounds"]
    nets, base = [], torch.nn.Sequential

    class Kept(base):  # the script's network, kept for the per-track scores
        def __init__(self, *mods):
            super().__init__(*mods)
            nets.append(self)

    argv = ["forecaster_peer.py", "--train", train_csv, "--test", test_csv, "--dt", repr(dt),
            "--obs", str(obs), "--horizon", repr(head["horizon_steps"] * dt),
            "--horizons", *[repr(h) for h in HORIZONS], "--bounds", *[repr(b) for b in bounds],
            "--seed", seed, "--threads", THREADS, "--json", out_json + ".tmp"]
    old, sys.argv, torch.nn.Sequential = sys.argv, argv, Kept
    r0, t0 = resource.getrusage(resource.RUSAGE_SELF), time.time()
    try:
        with open(out_json + ".log", "w") as log, redirect_stdout(io.StringIO()), \
                redirect_stderr(log):
            fp.main()
    finally:
        sys.argv, torch.nn.Sequential = old, base
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    times["peer_s" + seed] = {"wall_s": round(time.time() - t0, 2),
                              "cpu_s": round(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime, 2)}
    net = nets[-1]
    H = head["horizon_steps"]
    ids = sorted({int(r[1]) for r in csv.reader(open(test_csv)) if r})
    rows = ["person_id,trajectory_index,horizon_s,covered,ade"]
    with torch.no_grad():
        for i, (pid, tr) in enumerate(zip(ids, fp.read_tracks([test_csv]))):
            g, x, y = fp.resample(tr, dt)
            if len(g) < obs + 1:
                continue
            out = net(torch.tensor([fp.features(g, x, y, 0, obs, bounds)],
                                   dtype=torch.float32))[0].numpy().reshape(H, 2)
            last = obs - 1
            for h in HORIZONS:
                k = int(round(h / dt))
                if last + k >= len(g):
                    rows.append(f"{pid},{i},{h:g},0,")
                    continue
                d = np.hypot(x[last] + out[:k, 0] - x[last + 1:last + 1 + k],
                             y[last] + out[:k, 1] - y[last + 1:last + 1 + k])
                rows.append(f"{pid},{i},{h:g},1,{float(d.mean())!r}")
    common.atomic_write(out_traj, "\n".join(rows) + "\n")
    os.replace(out_json + ".tmp", out_json)
    return common.load_json(out_json)


# --- one recording -------------------------------------------------------------------------------

def run_recording(lhmp, out, name, spec):
    data, train_sel, test_sel, kind = spec
    d = os.path.join(out, name)
    os.makedirs(d, exist_ok=True)
    p = lambda f: os.path.join(d, f)  # noqa: E731
    train, test = data + train_sel, data + test_sel
    times = common.load_json(p("times.json")) or {}

    def save_times():
        common.write_json(p("times.json"), times)

    if not os.path.exists(p("M.nemo")):
        timed([lhmp, "train", *train, "--out", p("M.nemo"), "--threads", THREADS, "--resume"],
              p("M.nemo.log"), times, "nemo")
        save_times()
    models = {}  # name -> (model file, --map arguments)
    for s in SEEDS:
        models[f"mix_s{s}"] = (["--map", p("M.nemo")] + (["--seed", s] if s != "0" else []),
                               ["--map", p("M.nemo")])
        models[f"zero_s{s}"] = (["--zero-map-inputs"] + (["--seed", s] if s != "0" else []), [])
    models["mlp_s0"] = (["--kind", "mlp"], [])
    # A record beside the no-config path: cross-fitted map features (--fold-maps), two no-config
    # NeMo maps of the training side without its even-id / its odd-id persons.
    fold_src = (common.sgan(common.training_persons(name, p("train_persons.txt")))
                if kind == "sgan" else train)
    folds = []
    for f, side in (("A", "train"), ("B", "test")):
        m = p(f"fold{f}.nemo")
        if not os.path.exists(m):
            timed([lhmp, "train", *fold_src, "--persons", side, "--person-modulus", "2", "--out", m,
                   "--threads", THREADS, "--resume"], p(f"fold{f}.nemo.log"), times, "nemo_" + f)
            save_times()
        folds.append(m)
    for s in SEEDS:
        models[f"mixcf_s{s}"] = (["--map", p("M.nemo"), "--fold-maps", *folds]
                                 + (["--seed", s] if s != "0" else []), ["--map", p("M.nemo")])
    for m, (args, _) in models.items():
        if not os.path.exists(p(m + ".lhmpf")):
            timed([lhmp, "train-forecaster", *train, *args, "--threads", THREADS,
                   "--out", p(m + ".lhmpf")], p(m + ".log"), times, m)
            save_times()
    # The derived protocol as predict prints it (the deterministic CVM's run), + the peer's rule.
    runs = {}

    def predict(run, pred_args, extra=()):
        js, traj = p(run + ".json"), p(run + ".traj.csv")
        if not os.path.exists(js):
            common.run([lhmp, "predict", *pred_args, *test, *extra, "--seed", "42", "--threads",
                        THREADS, "--json", js + ".part", "--per-trajectory", traj],
                       log=p(run + ".log"))
            os.replace(js + ".part", js)
        runs[run] = js

    predict("cvm", ["--predictor", "cvm"])
    cfg = common.load_json(p("cvm.json"))["config"]
    cfg["evaluation"]["window_rule"] = "peer"
    # The no-config forecaster's point rule (lhmp predict without a config serves the forecaster's
    # own point forecast, not the derived geometric median; the deterministic CVM's is the same).
    cfg["evaluation"]["point_prediction"] = "model"
    if not os.path.exists(p("peer_rule.yaml")):
        common.write_yaml(p("peer_rule.yaml"), cfg, number=repr)
    rules = {"": [], "_peer": ["--config", p("peer_rule.yaml")], "_stride4": ["--start-stride", "4"]}
    for suffix, extra in rules.items():
        if suffix:
            predict("cvm" + suffix, ["--predictor", "cvm"], extra)
        for m, (_, maps) in models.items():
            predict(m + suffix, ["--predictor", "forecaster", "--forecaster", p(m + ".lhmpf"),
                                 *maps], extra)
    # The PyTorch peer on the same sides.
    head = model_header(p("mlp_s0.lhmpf"))
    tr_csv = write_side(p("peer_train.csv"), side_rows(kind, data, False))
    te_csv = write_side(p("peer_test.csv"), side_rows(kind, data, True))
    res = peer(tr_csv, te_csv, head, "0", p("torch_peer.json"), p("torch_peer.traj.csv"), times)
    save_times()
    return {"runs": runs, "peer": res, "times": times, "bounds": head["bounds"],
            "dir": d}


# --- the tables ----------------------------------------------------------------------------------

def persons(rec, path, metric="ade"):
    """{(recording, person, horizon): the person's mean} (keys pooled across recordings)."""
    return {(rec, str(int(float(pid))), float(h)): v
            for (pid, h), v in common.load_persons(path, metric).items()}


def peer_persons(rec, path):
    sums = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["covered"] == "1":
                t = sums.setdefault((rec, r["person_id"], float(r["horizon_s"])), [0.0, 0])
                t[0] += float(r["ade"])
                t[1] += 1
    return {k: v[0] / v[1] for k, v in sums.items()}


def mean_at(d, h, keys=None):
    vals = [v for k, v in d.items() if k[2] == h and (keys is None or k in keys)]
    return (sum(vals) / len(vals), len(vals)) if vals else (float("nan"), 0)


def paired(a, b, h):
    """n, mean A − B, p (one-sided, A < B) over the persons both hold at H."""
    keys = [k for k in a if k[2] == h and k in b]
    r = common.compare({(k[0] + "/" + k[1], "0"): a[k] for k in keys},
                       {(k[0] + "/" + k[1], "0"): b[k] for k in keys}).get("0")
    return r if r else (len(keys), float("nan"), None, None, float("nan"))


def window_means(path, h):
    """(mean, n) of the metrics' columns over the covered windows at H."""
    js = common.load_json(path)
    for e in js["horizons"]:
        if abs(e["horizon_s"] - h) < 1e-9:
            return e
    return None


def avg_seeds(ds):
    """The per-person mean over seeds (the keys every seed holds)."""
    keys = set(ds[0]).intersection(*ds[1:])
    return {k: sum(d[k] for d in ds) / len(ds) for k in keys}


def f3(x):
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3f}"


def fp_(p):
    return "—" if p is None or math.isnan(p) else f"{p:.2g}"


def fd(d):
    """A paired difference and its p ("—" under two persons)."""
    return "— (n < 2)" if math.isnan(d[1]) else f"{d[1]:+.3f} ({fp_(d[4])})"


def tables(results):
    recs = list(results)
    groups = [(r, [r]) for r in recs] + ([("pooled", recs)] if len(recs) > 1 else [])
    per = {}
    for r in recs:
        runs = results[r]["runs"]
        per[r] = {k: persons(r, v.replace(".json", ".traj.csv")) for k, v in runs.items()}
        for metric in ("ade_min_k", "kde_nll"):
            for k, v in runs.items():
                if k.startswith(("mix", "zero")):
                    per[r][k + ":" + metric] = persons(r, v.replace(".json", ".traj.csv"), metric)
        per[r]["torch"] = peer_persons(r, os.path.join(results[r]["dir"], "torch_peer.traj.csv"))

    def pool(key, group):
        out = {}
        for r in group:
            out.update(per[r][key])
        return out

    md, summary = [], {}
    # 1. The goal: the default forecaster against the PyTorch peer on the peer's windows.
    md += ["### The goal: the no-config forecaster against the PyTorch peer (the peer's windows)", "",
           "Point ADE [m] over persons (each person's windows averaged); ratio = forecaster / peer; "
           "p: paired one-sided t-test over persons, forecaster < peer (and < built-in MLP). Goal: "
           "≤ 1.00× at 4.8 s and ≤ 0.95× at 12 s.", ""]
    head = ["recording", "n 4.8 / 12 s", "forecaster 4.8 / 12 s", "PyTorch peer", "built-in MLP",
            "forecaster / peer", "p (< peer)", "forecaster / MLP", "p (< MLP)", "goal met"]
    rows = []
    for g, group in groups:
        mix, tp, mlp = pool("mix_s0_peer", group), pool("torch", group), pool("mlp_s0_peer", group)
        cells = {"n": [], "mix": [], "peer": [], "mlp": [], "rp": [], "pp": [], "rm": [], "pm": []}
        met = []
        for h in HORIZONS:
            keys = {k for k in mix if k[2] == h and k in tp and k in mlp}
            a, n = mean_at(mix, h, keys)
            b, _ = mean_at(tp, h, keys)
            c, _ = mean_at(mlp, h, keys)
            pr, pm = paired(mix, tp, h), paired(mix, mlp, h)
            cells["n"].append(str(n))
            cells["mix"].append(f3(a))
            cells["peer"].append(f3(b))
            cells["mlp"].append(f3(c))
            cells["rp"].append(f3(a / b if b else float("nan")))
            cells["pp"].append(fp_(pr[4]))
            cells["rm"].append(f3(a / c if c else float("nan")))
            cells["pm"].append(fp_(pm[4]))
            met.append(bool(b) and a / b <= (1.00 if h == HORIZONS[0] else 0.95))
            summary.setdefault(g, {})[f"goal_{h:g}"] = {
                "n": n, "forecaster": a, "peer": b, "mlp": c, "ratio_peer": a / b if b else None,
                "p_peer": pr[4], "ratio_mlp": a / c if c else None, "p_mlp": pm[4]}
        rows.append([g, *(" / ".join(cells[k]) for k in ("n", "mix", "peer", "mlp", "rp", "pp",
                                                         "rm", "pm")),
                     " / ".join("yes" if m else "no" for m in met)])
    md += common.table(head, rows) + [""]

    # 2. The product's windows (no config): every learned row and the CVM, the distribution.
    md += ["### The product's windows (`lhmp predict` without a config)", "",
           "Mean over persons (one window per test track); p: paired one-sided over persons, forecaster "
           "< MLP. KDE-NLL: the standard one at k = 20; exact NLL: `model_nll_mean`. The MLP and "
           "the CVM are deterministic (no minADE / KDE-NLL).", ""]
    head = ["recording", "n 4.8 / 12 s", "forecaster", "built-in MLP", "CVM", "forecaster / MLP",
            "p (< MLP)", "minADE₂₀", "KDE-NLL", "exact NLL"]
    rows = []
    for g, group in groups:
        mix, mlp, cvm = pool("mix_s0", group), pool("mlp_s0", group), pool("cvm", group)
        mk, kn = pool("mix_s0:ade_min_k", group), pool("mix_s0:kde_nll", group)
        c = {k: [] for k in ("n", "a", "m", "v", "r", "p", "mk", "kn", "ex")}
        for h in HORIZONS:
            keys = {k for k in mix if k[2] == h and k in mlp}
            a, n = mean_at(mix, h, keys)
            b, _ = mean_at(mlp, h, keys)
            v, _ = mean_at(cvm, h, keys)
            pm = paired(mix, mlp, h)
            ex = [window_means(results[r]["runs"]["mix_s0"], h) for r in group]
            ex_n = sum(e["n"] for e in ex)
            exact = (sum(e["model_nll_mean"] * e["n"] for e in ex) / ex_n) if ex_n else float("nan")
            c["n"].append(str(n))
            c["a"].append(f3(a))
            c["m"].append(f3(b))
            c["v"].append(f3(v))
            c["r"].append(f3(a / b if b else float("nan")))
            c["p"].append(fp_(pm[4]))
            c["mk"].append(f3(mean_at(mk, h)[0]))
            c["kn"].append(f"{mean_at(kn, h)[0]:.2f}")
            c["ex"].append(f"{exact:.2f}")
            summary.setdefault(g, {})[f"product_{h:g}"] = {
                "n": n, "forecaster": a, "mlp": b, "cvm": v, "p_mlp": pm[4],
                "min_ade_20": mean_at(mk, h)[0], "kde_nll": mean_at(kn, h)[0], "exact_nll": exact}
        rows.append([g, *(" / ".join(c[k]) for k in c)])
    md += common.table(head, rows) + [""]

    # 3. The map matters: seeds 0-2 with the map against their zero-map retraining.
    md += ["### The map matters: the forecaster against its zero-map retraining (seeds 0–2)", "",
           "Point ADE [m], product's windows; d = with map − map inputs zero, paired over persons "
           "on the same windows (one-sided p of d < 0); per seed, and the seed mean (each person's "
           "error averaged over the three seeds first).", ""]
    head = ["recording", "horizon", "with map s0 / s1 / s2", "zero map s0 / s1 / s2",
            "d s0 (p)", "d s1 (p)", "d s2 (p)", "d seed mean (p)", "ratio seed mean"]
    rows = []
    for g, group in groups:
        mixes = [pool(f"mix_s{s}", group) for s in SEEDS]
        zeros = [pool(f"zero_s{s}", group) for s in SEEDS]
        ma, za = avg_seeds(mixes), avg_seeds(zeros)
        for h in HORIZONS:
            ds = [paired(m, z, h) for m, z in zip(mixes, zeros)]
            dm = paired(ma, za, h)
            keys = {k for k in ma if k[2] == h and k in za}
            ra = mean_at(ma, h, keys)[0] / mean_at(za, h, keys)[0]
            rows.append([g, f"{h:g} s", " / ".join(f3(mean_at(m, h)[0]) for m in mixes),
                         " / ".join(f3(mean_at(z, h)[0]) for z in zeros),
                         *(fd(d) for d in ds), fd(dm), f3(ra)])
            summary.setdefault(g, {})[f"map_matters_{h:g}"] = {
                "d_per_seed": [d[1] for d in ds], "p_per_seed": [d[4] for d in ds],
                "d_seed_mean": dm[1], "p_seed_mean": dm[4], "ratio_seed_mean": ra, "n": dm[0]}
    md += common.table(head, rows) + [""]

    # 4. Record: cross-fitted map features.
    md += ["### Record: cross-fitted map features (`--fold-maps`, seeds 0–2)", "",
           "Point ADE [m], product's windows; each person's error averaged over seeds 0–2; d paired "
           "over persons, one-sided p of d < 0. In-sample: the no-config path (the map saw the "
           "training persons); cross-fitted: each training window's features from a NeMo map "
           "(no config) trained without its person's id parity.", ""]
    head = ["recording", "in-sample 4.8 / 12 s", "cross-fitted", "zero map",
            "d cross-fitted − zero (p)", "d cross-fitted − in-sample (p)"]
    rows = []
    for g, group in groups:
        cfs = [pool(f"mixcf_s{s}", group) for s in SEEDS]
        ca = avg_seeds(cfs)
        ma = avg_seeds([pool(f"mix_s{s}", group) for s in SEEDS])
        za = avg_seeds([pool(f"zero_s{s}", group) for s in SEEDS])
        c = {k: [] for k in ("m", "c", "z", "dz", "dm")}
        for h in HORIZONS:
            keys = {k for k in ca if k[2] == h and k in ma and k in za}
            dz, dm = paired(ca, za, h), paired(ca, ma, h)
            c["m"].append(f3(mean_at(ma, h, keys)[0]))
            c["c"].append(f3(mean_at(ca, h, keys)[0]))
            c["z"].append(f3(mean_at(za, h, keys)[0]))
            c["dz"].append(fd(dz))
            c["dm"].append(fd(dm))
            summary.setdefault(g, {})[f"cross_fitted_{h:g}"] = {
                "per_seed": [mean_at(x, h)[0] for x in cfs],
                "in_sample": mean_at(ma, h, keys)[0], "cross_fitted": mean_at(ca, h, keys)[0],
                "zero": mean_at(za, h, keys)[0], "d_zero": dz[1], "p_zero": dz[4],
                "d_in_sample": dm[1], "p_in_sample": dm[4]}
        rows.append([g, *(" / ".join(c[k]) for k in c)])
    md += common.table(head, rows) + [""]

    # 5. Record: a window every 4 s (--start-stride 4), the forecaster against the MLP.
    md += ["### Record: a window every 4 s (`--start-stride 4`)", "",
           "Point ADE [m], mean over persons; p paired one-sided over persons.", ""]
    head = ["recording", "persons 4.8 / 12 s", "forecaster", "built-in MLP", "CVM",
            "forecaster / MLP", "p (< MLP)", "zero map s0", "with map − zero (p)"]
    rows = []
    for g, group in groups:
        mix, mlp = pool("mix_s0_stride4", group), pool("mlp_s0_stride4", group)
        cvm, zero = pool("cvm_stride4", group), pool("zero_s0_stride4", group)
        c = {k: [] for k in ("n", "a", "m", "v", "r", "p", "z", "dz")}
        for h in HORIZONS:
            keys = {k for k in mix if k[2] == h and k in mlp}
            a, n = mean_at(mix, h, keys)
            b, _ = mean_at(mlp, h, keys)
            pm, pz = paired(mix, mlp, h), paired(mix, zero, h)
            c["n"].append(str(n))
            c["a"].append(f3(a))
            c["m"].append(f3(b))
            c["v"].append(f3(mean_at(cvm, h, keys)[0]))
            c["r"].append(f3(a / b if b else float("nan")))
            c["p"].append(fp_(pm[4]))
            c["z"].append(f3(mean_at(zero, h, keys)[0]))
            c["dz"].append(fd(pz))
        rows.append([g, *(" / ".join(c[k]) for k in c)])
    md += common.table(head, rows) + [""]
    return md, summary


def main():
    lhmp, out = common.entry("out/forecaster_heldback")
    rec = recordings()
    names = common.args_or(sys.argv[1:], list(rec))
    for n in names:
        if n not in rec:
            sys.exit(f"forecaster_heldback: unknown recording '{n}'; known: {', '.join(rec)}")
    results = {}
    for n in names:
        results[n] = run_recording(lhmp, out, n, rec[n])
        # the peer's own JSON against its per-track scores (the same windows, the same numbers)
        own = {e["horizon_s"]: e for e in results[n]["peer"]["horizons"]}
        ts = peer_persons(n, os.path.join(results[n]["dir"], "torch_peer.traj.csv"))
        for h in HORIZONS:
            a, k = mean_at(ts, h)
            if k != own[h]["n"] or (k and abs(a - own[h]["ade"]) > 1e-6):
                sys.exit(f"forecaster_heldback: {n}: the peer's per-track scores ({k}, {a}) "
                         f"disagree with its own ({own[h]['n']}, {own[h]['ade']}) at {h} s")
    md, summary = tables(results)
    common.write_json(os.path.join(out, "summary.json"),
                      {"recordings": {n: {"times": r["times"], "bounds": r["bounds"],
                                          "peer": r["peer"]} for n, r in results.items()},
                       "tables": summary})
    common.atomic_write(os.path.join(out, "tables.md"), "\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
