#!/usr/bin/env python3
"""NeMo (configs/ethucy/nemo_<scene>.yaml) against the CLiFF-map of configs/ethucy/cliff.yaml on the
five ETH/UCY scenes (docs/results.md section 2; docs/results/nemo.md), under two splits of each
whole scene (all_data/<scene>.txt):
  person:      ids divisible by 10 test, the others train (docs/formats.md, "The person split")
  time blocks: 30 s blocks, every 5th block test (--time-blocks 30 --block-modulus 5)
Per scene and split: train + build on the training side, eval-nll on the test side (not-found
samples scored at the floor), lhmp compare-nll for the paired one-sided test (d = CLiFF − NeMo).
Chooses nothing. `compare` below is the protocol experiments/nemo_noconfig.py and
experiments/nemo_vs_cliff_atc_blocks.py run too.

    experiments/nemo_vs_cliff_ethucy.py [scene ...]        (OUT default results/nemo_vs_cliff_ethucy)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

SIDES = {"person": (["--persons", "train"], ["--persons", "test"]),
         "blocks": (["--time-blocks", "30", "--block-modulus", "5", "--block-side", "train"],
                    ["--time-blocks", "30", "--block-modulus", "5", "--block-side", "test"])}


def compare(lhmp, base, data, sides, nemo=(), cliff=(), cliff_suffix=".cliff.lhmp", score=()):
    """BASE.nemo (lhmp train with NEMO's arguments) and BASE<CLIFF_SUFFIX> (lhmp build --type
    cliff with CLIFF's) on DATA's training side, both scored on its test side (with SCORE's
    arguments) into BASE.{nemo,cliff}.{json,csv}, and BASE.compare.json (d = CLiFF − NeMo)."""
    train, test = sides
    common.run([lhmp, "build", "--quiet", "--type", "cliff", *cliff, *data, *train,
                "--out", base + cliff_suffix])
    common.run([lhmp, "train", *nemo, *data, *train, "--out", base + ".nemo", "--resume"],
               drop="epoch ")
    for m, path in (("nemo", base + ".nemo"), ("cliff", base + cliff_suffix)):
        common.nll(lhmp, path, [*data, *test, *score], f"{base}.{m}.json", f"{base}.{m}.csv",
                   quiet=True)
    common.compare_nll(lhmp, base + ".nemo.csv", base + ".cliff.csv", base + ".compare.json",
                       quiet=True)
    return [common.load_json(f"{base}.{x}.json") for x in ("nemo", "cliff", "compare")]


def row(n, c, k):
    """The table cells after the scene: test n, NeMo, CLiFF (not found), d [95 % CI], p."""
    return [n["n"], f"{n['nll_mean']:.3f}", f"{c['nll_mean']:.3f} ({c['not_found']})",
            f"{k['diff_mean']:+.3f} [{k['ci95_low']:+.3f}, {k['ci95_high']:+.3f}]",
            f"{k['p_value']:.2g}"]


HEADER = ["test n", "NeMo", "CLiFF (not found)", "d = CLiFF − NeMo [95 % CI]", "one-sided p"]


def main():
    lhmp, out = common.entry("results/nemo_vs_cliff_ethucy")
    scenes = common.args_or(sys.argv[1:], common.SCENES)
    res = {}
    for s in scenes:
        for split, sides in SIDES.items():
            res[split, s] = compare(lhmp, f"{out}/{s}_{split}", common.sgan(common.ethucy_file(s)),
                                    sides, nemo=["--quiet", "--config", f"configs/ethucy/nemo_{s}.yaml"],
                                    cliff=["--config", "configs/ethucy/cliff.yaml"])
    print("\n".join(common.table(["split", "scene", *HEADER],
                                 [[split, s, *row(*res[split, s])] for split in SIDES for s in scenes])))


if __name__ == "__main__":
    main()
