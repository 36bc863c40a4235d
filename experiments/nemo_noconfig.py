#!/usr/bin/env python3
"""`lhmp train` and `lhmp build --type cliff` without a config (every setting from the data or the
shipped defaults) on recordings held back, scored on held-out people of each (docs/results.md
section 2; docs/results/nemo.md): the ETH/UCY scenes crowds_zara03, students001 and uni_examples,
ids divisible by 10 test, with the protocol of experiments/nemo_vs_cliff_ethucy.py. Chooses
nothing: the no-config rule was chosen by experiments/nemo_noconfig_sweep.py on validation persons
carved out of the training persons only (of these three and the other five scenes); no test
person chose it.

    experiments/nemo_noconfig.py [scene ...]     (OUT default results/nemo_noconfig)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402
from experiments.nemo_vs_cliff_ethucy import HEADER, SIDES, compare, row  # noqa: E402


def main():
    lhmp, out = common.entry("results/nemo_noconfig")
    scenes = common.args_or(sys.argv[1:], common.HELD_SCENES)
    rows = [[s, *row(*compare(lhmp, f"{out}/{s}", common.sgan(common.ethucy_file(s)),
                              SIDES["person"]))] for s in scenes]
    print("\n".join(common.table(["scene", *HEADER[:1], "NeMo, no config",
                                  "CLiFF, no config (not found)", *HEADER[3:]], rows)))


if __name__ == "__main__":
    main()
