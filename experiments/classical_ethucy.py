#!/usr/bin/env python3
"""CLiFF-map, Online CLiFF-map and STeF-map on the five ETH/UCY scenes (docs/results.md section 2,
paper Table 2; docs/results/classical.md): each built by its shipped config
(configs/ethucy/cliff.yaml, online_cliff.yaml, stef.yaml) on the training persons of the person
split and scored by NLL on its test persons (common.is_test_person). Chooses nothing.

    experiments/classical_ethucy.py [BUILD_DIR] [OUT_DIR]     (default build, out/classical_ethucy)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.classical_atc import build_maps  # noqa: E402

SUFFIXES = ["cliff.lhmp", "online.yaml", "stef.stef"]


def main():
    lhmp, out = common.entry("out/classical_ethucy", positional=True)
    for s in common.SCENES:
        data = common.sgan(common.ethucy_file(s))
        build_maps(lhmp, [f"configs/ethucy/{c}.yaml" for c in ("cliff", "online_cliff", "stef")],
                   [*data, "--persons", "train"], [f"{out}/{s}_{x}" for x in SUFFIXES])
        for suffix in SUFFIXES:
            m = f"{s}_{suffix}"
            common.nll(lhmp, f"{out}/{m}", [*data, "--persons", "test"], f"{out}/nll_{m}.json",
                       f"{out}/nll_{m}.csv")


if __name__ == "__main__":
    main()
