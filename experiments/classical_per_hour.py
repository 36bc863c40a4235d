#!/usr/bin/env python3
"""Per-local-hour paired NLL comparison of two `lhmp eval-nll --per-sample` CSVs scored on the
same samples (same order). Prints a Markdown table: hour, n, mean NLL of each, mean difference
(baseline - ours; > 0 means ours is better) with its 95% CI (normal approximation, n >= 1000).
Usage: classical_per_hour.py OURS.csv BASELINE.csv [--utc-offset-h 9]"""
import argparse
import csv
import math

ap = argparse.ArgumentParser()
ap.add_argument("ours")
ap.add_argument("baseline")
ap.add_argument("--utc-offset-h", type=float, default=9.0)
a = ap.parse_args()


def rows(path):
    with open(path) as f:
        r = csv.DictReader(f)
        for row in r:
            yield float(row["t"]), float(row["nll"])


per = {}
for (t1, n1), (t2, n2) in zip(rows(a.ours), rows(a.baseline)):
    if t1 != t2:
        raise SystemExit("the two CSVs do not list the same samples in the same order")
    h = int(((t1 + 3600 * a.utc_offset_h) % 86400) // 3600)
    per.setdefault(h, []).append((n1, n2))
print("| local hour | n | ours | baseline | baseline − ours [95% CI] |")
print("|---|---|---|---|---|")
for h in sorted(per):
    v = per[h]
    n = len(v)
    mo = sum(x for x, _ in v) / n
    mb = sum(y for _, y in v) / n
    d = [y - x for x, y in v]
    md = sum(d) / n
    sd = math.sqrt(sum((x - md) ** 2 for x in d) / (n - 1)) if n > 1 else float("nan")
    se = sd / math.sqrt(n)
    print(f"| {h} | {n} | {mo:.3f} | {mb:.3f} | {md:+.3f} [{md - 1.96 * se:+.3f}, {md + 1.96 * se:+.3f}] |")
