#!/usr/bin/env python3
"""The classical maps of dynamics on ATC (docs/results.md section 1, paper Table 1;
docs/results/classical.md): hourly CLiFF-maps, the hour-by-hour Online CLiFF-map and the STeF-map
built on the train split by their shipped configs (configs/atc/cliff_hourly.yaml, online_cliff.yaml,
stef.yaml), and the authors' hourly online CLiFF-maps, scored on the test split (also without the
12:00 test file). Chooses nothing.

    experiments/classical_atc.py [BUILD_DIR] [OUT_DIR]      (default build, out/classical)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402

KINDS = ["cliff", "online-cliff", "stef"]
NAMES = ["atc_cliff_hourly.yaml", "atc_online_cliff.yaml", "atc_stef.stef"]


def build_maps(lhmp, configs, train, paths):
    """The three classical maps (CLiFF, Online CLiFF, STeF), each by its config, on TRAIN (the
    data arguments) into PATHS."""
    for kind, cfg, path in zip(KINDS, configs, paths):
        common.run([lhmp, "build", "--type", kind, "--config", cfg, *train, "--out", path])


def main():
    lhmp, out = common.entry("out/classical", positional=True)
    test = ["--data", *common.atc_files("test"), *common.ATC_BOUNDS, *common.ATC_UTC_OFFSET]
    build_maps(lhmp, ["configs/atc/cliff_hourly.yaml", "configs/atc/online_cliff.yaml",
                      "configs/atc/stef.yaml"], ["--data", *common.atc_files("train")],
               [f"{out}/{name}" for name in NAMES])
    # Ours, and the original authors' hourly online CLiFF-maps scored the same way.
    for m, base in [(f"{out}/{name}", f"nll_{name}") for name in NAMES] + \
            [("configs/atc/authors_online_cliff_hourly.yaml", "nll_authors_online")]:
        common.nll(lhmp, m, test, f"{out}/{base}.json", f"{out}/{base}.csv")
        common.nll(lhmp, m, test, f"{out}/{base}.no12.json", extra=["--exclude-hours", "12"])


if __name__ == "__main__":
    main()
