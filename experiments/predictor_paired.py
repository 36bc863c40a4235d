#!/usr/bin/env python3
"""Paired comparison of two `lhmp predict --per-trajectory` CSV files, per horizon.

Usage: scripts/predictor_paired.py A.csv B.csv [--metric ade|fde]
For every horizon, over the trajectories both runs cover: mean of A − B, its 95 % confidence
interval (Student t critical value) and the one-sided p-value of "A is better (smaller) than B" from
a paired t-test. The t distribution is evaluated with the regularised incomplete beta function
(continued fraction), so no SciPy is needed.
"""
import csv
import math
import sys


def betacf(a, b, x):
    m_max, eps = 300, 3e-14
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
    h = d
    for m in range(1, m_max + 1):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
        c = 1.0 + aa / c if abs(c) > 1e-300 else 1e-300
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
        c = 1.0 + aa / c if abs(c) > 1e-300 else 1e-300
        de = d * c
        h *= de
        if abs(de - 1.0) < eps:
            break
    return h


def betainc(a, b, x):
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    lbt = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log(1 - x)
    if x < (a + 1) / (a + b + 2):
        return math.exp(lbt) * betacf(a, b, x) / a
    return 1.0 - math.exp(lbt) * betacf(b, a, 1 - x) / b


def t_cdf(t, df):
    x = df / (df + t * t)
    tail = 0.5 * betainc(df / 2.0, 0.5, x)
    return 1.0 - tail if t > 0 else tail


def t_crit(df, p=0.975):
    lo, hi = 0.0, 50.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_cdf(mid, df) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def load(path, metric):
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["covered"] == "1":
                out[(r["trajectory_index"], r["horizon_s"])] = float(r[metric])
    return out


def compare(a, b):
    """Per horizon over the keys both dicts hold: {horizon: (n, mean A − B, CI low, CI high, p)}."""
    res = {}
    for h in sorted({h for _, h in a}, key=float):
        keys = [k for k in a if k[1] == h and k in b]
        d = [a[k] - b[k] for k in keys]
        n = len(d)
        if n < 2:
            continue
        mean = sum(d) / n
        sd = math.sqrt(sum((x - mean) ** 2 for x in d) / (n - 1))
        se = sd / math.sqrt(n)
        tc = t_crit(n - 1)
        p = t_cdf(mean / se, n - 1) if se > 0 else (0.0 if mean < 0 else 1.0)
        res[h] = (n, mean, mean - tc * se, mean + tc * se, p)
    return res


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    metric = "fde" if "--metric" in sys.argv and sys.argv[sys.argv.index("--metric") + 1] == "fde" else "ade"
    args = [a for a in args if a not in ("ade", "fde")]
    if len(args) != 2:
        sys.exit(__doc__)
    res = compare(load(args[0], metric), load(args[1], metric))
    print(f"| horizon [s] | n | mean {metric.upper()} A − B [m] | 95 % CI | p (A < B, one-sided) |")
    print("|---|---|---|---|---|")
    for h, (n, mean, lo, hi, p) in res.items():
        print(f"| {float(h):g} | {n} | {mean:+.3f} | [{lo:+.3f}, {hi:+.3f}] | {p:.3g} |")


if __name__ == "__main__":
    main()
