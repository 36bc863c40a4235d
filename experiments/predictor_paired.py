#!/usr/bin/env python3
"""Paired comparison of two `lhmp predict --per-trajectory` CSV files, per horizon.

Usage: experiments/predictor_paired.py A.csv B.csv [--metric ade|fde]
For every horizon, over the trajectories both runs cover: mean of A − B, its 95 % confidence
interval (Student t critical value) and the one-sided p-value of "A is better (smaller) than B" from
a paired t-test (common.compare; the t distribution by the regularised incomplete beta function,
so no SciPy is needed). Chooses nothing; experiments/predictor_atc.py writes its tables.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402


def markdown(a_csv, b_csv, metric="ade"):
    res = common.compare(common.load_traj(a_csv, metric), common.load_traj(b_csv, metric))
    return common.table(["horizon [s]", "n", f"mean {metric.upper()} A − B [m]", "95 % CI",
                         "p (A < B, one-sided)"],
                        [[f"{float(h):g}", n, f"{m:+.3f}", f"[{lo:+.3f}, {hi:+.3f}]", f"{p:.3g}"]
                         for h, (n, m, lo, hi, p) in res.items()])


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    metric = "fde" if "--metric" in sys.argv and sys.argv[sys.argv.index("--metric") + 1] == "fde" else "ade"
    args = [a for a in args if a not in ("ade", "fde")]
    if len(args) != 2:
        sys.exit(__doc__)
    print("\n".join(markdown(args[0], args[1], metric)))


if __name__ == "__main__":
    main()
