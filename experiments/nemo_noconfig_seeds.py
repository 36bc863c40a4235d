#!/usr/bin/env python3
"""Seed check of no-config sweep candidates, and what an ensemble of the seeds would score.

experiments/nemo_noconfig_sweep.py trains every candidate once, with the config's seed 42. This trains
a candidate's fold configs again with seeds 1..S (a different random tenth of the persons picks the
kept epoch, a different start and shuffle) on the same folds (the training persons of eight ETH/UCY
scenes, (id + k) % 7 == 0 held out; no test person read) and prints per scene:
  - the mean validation NLL of the S single models;
  - the NLL of their equal-weight ensemble, -log(mean_r p_r(v)) per sample: the mixture of the
    S models' mixtures, computed from `lhmp eval-nll --per-sample` (as the map type
    training.ensemble_members answers).

    experiments/nemo_noconfig_seeds.py CANDIDATE [--out out/noconfig_sweep5] [--seeds 5] [--lhmp L]
                                   [--curve]

--curve also prints the eight-scene mean of the ensemble of the first K seeds for K = 1 .. S (the
ensemble size of the no-config rule, training.ensemble_members, was chosen from it: the smallest K
whose mean is within 0.01 of the lowest of the curve; rule written before the curve was printed).
`lhmp train` with training.ensemble_members = K and seed 1 trains exactly these K models, and its
map's per-sample NLL equals the mixture computed here (to 1e-15 on biwi_hotel fold 0).

Chose the no-config rule's `ensemble_members: 5` (nemo::autoConfig, short recordings) from
`ema099 --curve` by the rule above. A tuning entry (common.tuning()): no test person is read.

CANDIDATE: "noconfig" (the configs OUT/noconfig/<scene>_f<k>.nemo.config.yaml the binary's rule
derived) or a sweep candidate whose OUT/<CANDIDATE>/<scene>_f<k>.yaml exist. Writes
OUT/seeds_<CANDIDATE>/.
"""
import argparse
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.nemo_noconfig_sweep import SCENES, g, side, train_args  # noqa: E402


def sh(cmd):
    common.run(cmd, quiet=True)


def fold_args(out, scene, k, s):
    return [*train_args(out, scene, k), *side(s)]


def candidate_config(out, candidate, scene, k):
    """The config the sweep trained for `candidate` on fold k (noconfig: the rule's derivation)."""
    return common.read_yaml(os.path.join(out, "noconfig", f"{scene}_f{k}.nemo.config.yaml")
                            if candidate == "noconfig"
                            else os.path.join(out, candidate, f"{scene}_f{k}.yaml"))


def seed_model(lhmp, out, candidate, scene, k, seed, threads="2"):
    """OUT/seeds_<candidate>/<scene>_f<k>_s<seed>: the candidate's fold config trained with `seed`
    (once; later calls reuse it). Returns that path without extension (.nemo, .nemo.log.json)."""
    m = os.path.join(out, f"seeds_{candidate}", f"{scene}_f{k}_s{seed}")
    if not os.path.exists(m + ".nemo"):
        os.makedirs(os.path.dirname(m), exist_ok=True)
        c = candidate_config(out, candidate, scene, k)
        c["training"]["seed"] = seed
        common.write_yaml(m + ".yaml", c, g)
        sh([lhmp, "train", "--quiet", *fold_args(out, scene, k, "train"), "--config", m + ".yaml",
            "--out", m + ".nemo", "--threads", threads])
    return m


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("candidate")
    ap.add_argument("--out", default="out/noconfig_sweep5")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--folds", type=int, default=3)
    ap.add_argument("--lhmp", default=os.environ.get("LHMP", "build/apps/lhmp"))
    ap.add_argument("--curve", action="store_true")
    a = ap.parse_args()
    common.tuning()
    single, ens = {}, {}
    curve = {K: [] for K in range(1, a.seeds + 1)}  # K -> per-scene ensemble means
    for s in SCENES:
        sv, ev = [], []
        cv = {K: [] for K in curve}
        for k in range(a.folds):
            runs = []
            for seed in range(1, a.seeds + 1):
                m = seed_model(a.lhmp, a.out, a.candidate, s, k, seed)
                if not os.path.exists(m + ".csv"):
                    sh([a.lhmp, "eval-nll", "--quiet", "--map", m + ".nemo",
                        *fold_args(a.out, s, k, "test"), "--json", m + ".json", "--per-sample",
                        m + ".csv"])
                runs.append([float(r["nll"]) for r in csv.DictReader(open(m + ".csv"))])
            n = len(runs[0])
            sv.append(sum(sum(r) for r in runs) / (n * len(runs)))
            tot = 0.0
            for i in range(n):
                ll = [-r[i] for r in runs]
                mx = max(ll)
                tot -= mx + math.log(sum(math.exp(x - mx) for x in ll) / len(ll))
            ev.append(tot / n)
            for K in cv:
                t = 0.0
                for i in range(n):
                    ll = [-r[i] for r in runs[:K]]
                    mx = max(ll)
                    t -= mx + math.log(sum(math.exp(x - mx) for x in ll) / K)
                cv[K].append(t / n)
        for K in curve:
            curve[K].append(sum(cv[K]) / len(cv[K]))
        single[s], ens[s] = sum(sv) / len(sv), sum(ev) / len(ev)
        print(f"{a.candidate} {s}: single {single[s]:.3f}, ensemble of {a.seeds} {ens[s]:.3f}",
              flush=True)
    print(f"{a.candidate}: mean over the eight scenes, single models {sum(single.values()) / 8:.3f}, "
          f"ensembles {sum(ens.values()) / 8:.3f}")
    if a.curve:
        means = {K: sum(v) / len(v) for K, v in curve.items()}
        best = min(means.values())
        chosen = min(K for K, m in means.items() if m <= best + 0.01)
        for K, m in means.items():
            print(f"{a.candidate}: ensemble of seeds 1..{K}: mean {m:.3f}"
                  + (" (chosen: smallest K within 0.01 of the lowest)" if K == chosen else ""))


if __name__ == "__main__":
    main()
