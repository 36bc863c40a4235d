#!/usr/bin/env python3
"""Our Online CLiFF-map of ATC with the authors_python preset (configs/atc/online_cliff_authors.yaml)
and with our defaults (configs/atc/online_cliff.yaml), against the authors' shipped hourly online
maps, scored on the same test samples per local hour (docs/results/classical.md, "Presets"; the
table: experiments/classical_authors_table.py into OUT_DIR/table.md). Chooses nothing: it checks
the preset against the authors' maps.

    experiments/classical_authors.py [BUILD_DIR] [OUT_DIR]     (default build, out/classical_authors)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402


def main():
    lhmp, out = common.entry("out/classical_authors", positional=True)
    threads = common.env("LHMP_THREADS", "2")
    test = ["--data", *common.atc_files("test"), *common.ATC_BOUNDS, *common.ATC_UTC_OFFSET]
    for m, cfg in (("atc_online_cliff_authors", "configs/atc/online_cliff_authors.yaml"),
                   ("atc_online_cliff", "configs/atc/online_cliff.yaml")):
        common.run([lhmp, "build", "--type", "online-cliff", "--config", cfg, "--data",
                    *common.atc_files("train"), "--threads", threads, "--out", f"{out}/{m}.yaml"])
    for m in ("atc_online_cliff_authors", "atc_online_cliff"):
        common.nll(lhmp, f"{out}/{m}.yaml", test, f"{out}/nll_{m}.json", f"{out}/nll_{m}.csv")
    common.nll(lhmp, "configs/atc/authors_online_cliff_hourly.yaml", test,
               f"{out}/nll_authors_shipped.json", f"{out}/nll_authors_shipped.csv")
    text = common.output([sys.executable, os.path.join(common.ROOT, "experiments",
                                                       "classical_authors_table.py"),
                          f"{out}/nll_atc_online_cliff.csv", f"{out}/nll_atc_online_cliff_authors.csv",
                          f"{out}/nll_authors_shipped.csv",
                          "--ours-manifest", f"{out}/atc_online_cliff_authors.yaml", "--shipped-dir",
                          os.path.join(common.atc_mods(), "online_cliff_20121024_hourly")])
    sys.stdout.write(text)
    common.atomic_write(f"{out}/table.md", text)


if __name__ == "__main__":
    main()
