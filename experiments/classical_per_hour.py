#!/usr/bin/env python3
"""Per-local-hour paired NLL comparison of two `lhmp eval-nll --per-sample` CSVs scored on the
same samples (same order), docs/results/classical.md ("Our Online CLiFF-map vs the authors' hourly
online maps, per hour"). Prints a Markdown table: hour, n, mean NLL of each, mean difference
(baseline - ours; > 0 means ours is better) with its 95% CI (normal approximation, n >= 1000).
Chooses nothing.
Usage: experiments/classical_per_hour.py OURS.csv BASELINE.csv [--utc-offset-h 9]"""
import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments import common  # noqa: E402


def rows(path):
    with open(path) as f:
        for row in csv.DictReader(f):
            yield float(row["t"]), float(row["nll"])


def per_hour(paths, utc_offset_h):
    """{local hour: [(nll of each CSV) per sample]}; the CSVs must list the same samples."""
    per = {}
    for samples in zip(*(rows(p) for p in paths)):
        t = samples[0][0]
        if any(s[0] != t for s in samples):
            raise SystemExit(f"the {len(paths)} CSVs do not list the same samples in the same order")
        h = int(((t + 3600 * utc_offset_h) % 86400) // 3600)
        per.setdefault(h, []).append(tuple(s[1] for s in samples))
    return per


def ci_text(d, digits):
    m, lo, hi = common.ci95_normal(d)
    return f"{m:+.{digits}f} [{lo:+.{digits}f}, {hi:+.{digits}f}]"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("ours")
    ap.add_argument("baseline")
    ap.add_argument("--utc-offset-h", type=float, default=9.0)
    a = ap.parse_args()
    per = per_hour([a.ours, a.baseline], a.utc_offset_h)
    print("\n".join(common.table(
        ["local hour", "n", "ours", "baseline", "baseline − ours [95% CI]"],
        [[h, len(v), f"{sum(x for x, _ in v) / len(v):.3f}", f"{sum(y for _, y in v) / len(v):.3f}",
          ci_text([y - x for x, y in v], 3)] for h, v in sorted(per.items())])))


if __name__ == "__main__":
    main()
