#!/usr/bin/env python3
"""The unified table of issue 40 (docs/results/predictor.md "Every predictor on the ATC test
split", its short form in docs/results.md § 4): every predictor on the ATC test split at k = 20,
with the shipped settings, on the product's windows and on the peer's (evaluation.window_rule:
peer added to each config): the deterministic CVM (`--predictor cvm` with configs/atc/lhmp.yaml),
both noisy CVMs (configs/atc/lhmp_cvm_noisy.yaml, lhmp_cvm_noisy_cvmnoise.yaml), the sampler
(configs/atc/lhmp.yaml) with the NeMo map of configs/atc/nemo.yaml and with the hourly CLiFF-maps
of configs/atc/cliff_hourly.yaml, the MLP baseline (seed 0) and the mixture forecaster with each
map (CLiFF cross-fitted, NeMo in-sample) and with its map inputs zero (configs/atc/forecaster*.yaml),
the pool of the NeMo mixture's draws and the NeMo sampler's rollouts (configs/atc/lhmp_pool.yaml)
and the NeMo mixture alone with its spreads tempered (configs/atc/lhmp_calibrated.yaml; since
2026-12-25 the ensemble of two models of ten modes, `--modes 10`, seeds 0 and 1, the rest as the
others, with spreads x 0.35 (i / H)^-0.3; x 0.45 for one model before), trained with
`lhmp train-forecaster`'s defaults (since 2026-12-24 with the L1 point head: models of
an earlier default in MODELS are reused as they are).
Each cell: point ADE / point FDE [m] · minADE_20 [m] · the standard KDE-NLL [nats] at 10-60 s
(the deterministic predictors have no minADE or KDE-NLL: left out). Chooses nothing, tunes nothing: every
setting is a shipped config's; the test split is scored once per model.

    experiments/forecaster_table.py [BUILD_DIR] [OUT_DIR] [--write-docs]
(default build, out/forecaster_table; NEMO: a trained ATC NeMo map of configs/atc/nemo.yaml,
else trained into OUT_DIR (about 15 min of CPU); MODELS: a folder with mlp_s0.lhmpf,
mix_nemo_s0.lhmpf, mix_nemo_k10_s0.lhmpf, mix_nemo_k10_s1.lhmpf, mix_cliff_s0.lhmpf, mix_zero_s0.lhmpf and
cliff_{all,even,odd}.yaml to reuse,
else they are trained there (experiments/forecaster_atc.py's commands); THREADS, default 2.)
--write-docs splices the product's table into docs/results/predictor.md (`unified-table`
markers), the peer's into docs/results/forecaster.md (`unified-table-peer`), and writes the
product's to docs/results/generated/forecaster_table.md, which scripts/reproduce_report.py puts
into docs/results.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common, forecaster_atc  # noqa: E402

HORIZONS = [10, 20, 30, 40, 50, 60]
FC = "configs/atc/forecaster.yaml"
SAMPLER = "configs/atc/lhmp.yaml"
POOL = "configs/atc/lhmp_pool.yaml"
CALIBRATED = "configs/atc/lhmp_calibrated.yaml"


def at(res, h):
    """The `lhmp predict` JSON's entry at horizon H [s], or None."""
    return next((e for e in res["horizons"] if abs(e["horizon_s"] - h) < 1e-9), None)


def main():
    write_docs = "--write-docs" in sys.argv
    if write_docs:
        sys.argv.remove("--write-docs")
    lhmp, out = common.entry("out/forecaster_table", positional=True)
    models = common.env("MODELS", out)
    os.makedirs(models, exist_ok=True)
    threads = common.env("THREADS", "2")
    train, test = common.atc_files("train"), common.atc_files("test")

    nemo = os.environ.get("NEMO") or f"{models}/nemo_atc.nemo"
    if not os.path.isfile(nemo):
        common.run([lhmp, "train", "--config", "configs/atc/nemo.yaml", "--data", *train,
                    "--out", nemo, "--quiet"])
    forecaster_atc.cliff_fold_maps(lhmp, train, models)
    cliff = f"{models}/cliff_all.yaml"
    shared = ["--config", FC, "--scale-bounds", "-60", "80", "-40", "20", "--threads", threads]

    def fit(model, *args, seed=0):
        if not os.path.isfile(f"{models}/{model}"):
            common.run([lhmp, "train-forecaster", *args, "--data", *train, *shared, "--seed",
                        str(seed), "--out", f"{models}/{model}", "--quiet"])
        return f"{models}/{model}"

    mlp = fit("mlp_s0.lhmpf", "--kind", "mlp")
    mix_cliff = fit("mix_cliff_s0.lhmpf", "--map", cliff, "--fold-maps", f"{models}/cliff_even.yaml",
                    f"{models}/cliff_odd.yaml")
    mix_nemo = fit("mix_nemo_s0.lhmpf", "--map", nemo)
    mix_zero = fit("mix_zero_s0.lhmpf", "--zero-map-inputs")
    mix_nemo_k10 = fit("mix_nemo_k10_s0.lhmpf", "--map", nemo, "--modes", "10")
    mix_nemo_k10_s1 = fit("mix_nemo_k10_s1.lhmpf", "--map", nemo, "--modes", "10", seed=1)

    # (label, config, lhmp predict arguments, deterministic)
    rows = [
        ("CVM, deterministic (`--predictor cvm`, lhmp.yaml)", SAMPLER, ["--predictor", "cvm"], True),
        ("noisy CVM, calibrated (lhmp_cvm_noisy.yaml)", "configs/atc/lhmp_cvm_noisy.yaml",
         ["--predictor", "cvm"], False),
        ("noisy CVM, cvm-noise σ (lhmp_cvm_noisy_cvmnoise.yaml)",
         "configs/atc/lhmp_cvm_noisy_cvmnoise.yaml", ["--predictor", "cvm"], False),
        ("sampler + NeMo (lhmp.yaml)", SAMPLER, ["--map", nemo], False),
        ("sampler + CLiFF hourly (lhmp.yaml)", SAMPLER, ["--map", cliff], False),
        ("MLP baseline, seed 0", FC, ["--predictor", "forecaster", "--forecaster", mlp], True),
        ("mixture + NeMo (in-sample features, point head)", FC,
         ["--predictor", "forecaster", "--forecaster", mix_nemo, "--map", nemo], False),
        ("mixture + CLiFF (cross-fitted, point head)", FC,
         ["--predictor", "forecaster", "--forecaster", mix_cliff, "--map", cliff], False),
        ("mixture, map inputs zero (point head)", FC,
         ["--predictor", "forecaster", "--forecaster", mix_zero], False),
        ("pool + NeMo (lhmp_pool.yaml: 5 mixture draws, 15 sampler rollouts)", POOL,
         ["--map", nemo, "--forecaster", mix_nemo], False),
        ("mixture + NeMo, K = 10, seeds 0 + 1, spreads × 0.35 (i/H)^−0.3 (lhmp_calibrated.yaml)",
         CALIBRATED, ["--map", nemo, "--forecaster", mix_nemo_k10, "--forecaster",
                      mix_nemo_k10_s1], False),
    ]
    results = {}
    for i, (label, cfg, args, det) in enumerate(rows):
        for rule in ("product", "peer"):
            config = cfg
            if rule == "peer":
                config = f"{out}/cfg{i}_peer.yaml"
                text = open(cfg).read()
                common.atomic_write(config, common.set_key(text, "evaluation.window_rule", "peer"))
            js = f"{out}/row{i}_{rule}.json"
            if not os.path.isfile(js):
                common.run([lhmp, "predict", *args, "--data", *test, "--config", config, "--seed",
                            "42", "--threads", threads, "--json", js, "--per-trajectory",
                            f"{out}/row{i}_{rule}.traj.csv", "--quiet"], quiet=True)
            results[(i, rule)] = common.load_json(js)

    def num(res, h, key):
        v = at(res, h)
        return "–" if v is None or v.get(key) is None else f"{v[key]:.2f}"

    def cell(res, h, det):
        # point ADE / FDE [m] · minADE_20 [m] · KDE-NLL [nats]; the deterministic rows have only
        # the first two.
        c = f"{num(res, h, 'ade_mean')} / {num(res, h, 'fde_mean')}"
        return c if det else c + f" · {num(res, h, 'ade_min_k')} · {num(res, h, 'kde_nll_mean')}"

    def tables(rule):
        res0 = results[(0, rule)]
        ns = " / ".join(str(at(res0, h)["n"]) for h in HORIZONS)
        what = ("product's windows (`window_rule: product`)" if rule == "product"
                else "peer's windows (`window_rule: peer`)")
        body = [[label] + [cell(results[(i, rule)], h, det) for h in HORIZONS]
                for i, (label, _, _, det) in enumerate(rows)]
        return "\n".join(common.table([f"{what}, n = {ns}"] + [f"{h} s" for h in HORIZONS],
                                      body)) + "\n"

    # The window counts of every row must agree (one window per test track, the same rule).
    for rule in ("product", "peer"):
        ns = {tuple(at(results[(i, rule)], h)["n"] for h in HORIZONS)
              for i in range(len(rows))}
        if len(ns) != 1:
            sys.exit(f"forecaster_table: the {rule} windows differ between rows: {sorted(ns)}")
    full = tables("product") + "\n" + tables("peer")
    common.atomic_write(f"{out}/table.md", full)
    print(full)
    if write_docs:
        common.splice("docs/results/predictor.md", tables("product"), "unified-table",
                      "forecaster_table")
        common.splice("docs/results/forecaster.md", tables("peer"), "unified-table-peer",
                      "forecaster_table")
        # docs/results.md is generated (scripts/reproduce_report.py includes this file).
        common.atomic_write("docs/results/generated/forecaster_table.md", tables("product"))


if __name__ == "__main__":
    main()
