#!/usr/bin/env python3
"""Per-local-hour NLL of three `lhmp eval-nll --per-sample` CSVs scored on the same samples (our
default Online CLiFF, our authors_python preset, the authors' shipped maps), with the paired
differences preset − shipped and default − preset (95% CI, normal approximation). With
--ours-manifest and --shipped-dir also the components per location of the preset's maps against
the shipped files, matched by coordinates (usable components only: weight > 0, det Σ >= 1e-6, Σ
positive definite, as the readers keep them). Chooses nothing (experiments/classical_authors.py
writes its table).
Usage: classical_authors_table.py DEFAULT.csv PRESET.csv SHIPPED.csv [--utc-offset-h 9]
       [--ours-manifest M.yaml --shipped-dir DIR]"""
import argparse
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from experiments.classical_per_hour import ci_text, per_hour  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("default")
ap.add_argument("preset")
ap.add_argument("shipped")
ap.add_argument("--utc-offset-h", type=float, default=9.0)
ap.add_argument("--ours-manifest")
ap.add_argument("--shipped-dir")
a = ap.parse_args()


per = per_hour([a.default, a.preset, a.shipped], a.utc_offset_h)


def usable(c):
    w, crr, crt, ctr, ctt = c
    if not (w > 0):
        return False
    det = crr * ctt - ctr * ctr  # symmetrised from the lower triangle
    return det >= 1e-6 and crr > 0


def counts_lhmp(path):
    out, cur, comps = {}, None, []
    with open(path) as f:
        for line in f:
            if line.startswith("L,"):
                if cur is not None:
                    out[cur] = sum(usable(c) for c in comps)
                v = line.strip().split(",")
                cur = (round(float(v[1]) * 1000), round(float(v[2]) * 1000))
                comps = []
            elif line.startswith("C,"):
                v = [float(x) for x in line.strip().split(",")[1:]]
                comps.append((v[0], v[3], v[4], v[5], v[6]))
    if cur is not None:
        out[cur] = sum(usable(c) for c in comps)
    return {k: n for k, n in out.items() if n > 0}


def counts_python(path):
    out = {}
    with open(path) as f:
        for line in f:
            v = [float(x) for x in line.strip().split(",")]
            if len(v) != 10:
                continue
            k = (round(v[0] * 1000), round(v[1] * 1000))
            out[k] = out.get(k, 0) + usable((v[8], v[4], v[5], v[6], v[7]))
    return {k: n for k, n in out.items() if n > 0}


comp = {}
if a.ours_manifest and a.shipped_dir:
    base = os.path.dirname(a.ours_manifest)
    entries, start = [], None
    with open(a.ours_manifest) as f:
        for line in f:
            m = re.search(r"start:\s*([0-9.]+)", line)
            if m:
                start = float(m.group(1))
            m = re.search(r"file:\s*\"?([^\",}\s]+)", line)
            if m and start is not None:
                entries.append((start, m.group(1)))
                start = None
    for start, name in entries:
        if True:
            h = int(start)
            shipped = os.path.join(a.shipped_dir, f"atc_1024_{h}_{h + 1}.csv")
            if not os.path.exists(shipped):
                continue
            ours = counts_lhmp(os.path.join(base, name))
            them = counts_python(shipped)
            matched = [k for k in them if k in ours]
            co = sum(ours[k] for k in matched)
            ct = sum(them[k] for k in matched)
            same = sum(ours[k] == them[k] for k in matched)
            comp[h] = (len(ours), len(them), len(matched), same, co, ct)

print("| local hour | n | default | authors_python | shipped | authors_python − shipped [95% CI] "
      "| default − authors_python [95% CI] | locations ours / theirs / matched | same count | "
      "components on matched, ours / theirs |")
print("|---|---|---|---|---|---|---|---|---|---|")
for h in sorted(per):
    v = per[h]
    n = len(v)
    m1 = sum(x[0] for x in v) / n
    m2 = sum(x[1] for x in v) / n
    m3 = sum(x[2] for x in v) / n
    c = comp.get(h)
    cs = (f"{c[0]} / {c[1]} / {c[2]} | {100.0 * c[3] / max(1, c[2]):.1f} % | {c[4]} / {c[5]} "
          f"({100.0 * (c[4] - c[5]) / max(1, c[5]):+.1f} %)") if c else "– | – | –"
    print(f"| {h} | {n} | {m1:.4f} | {m2:.4f} | {m3:.4f} | {ci_text([x[1] - x[2] for x in v], 4)} | "
          f"{ci_text([x[0] - x[1] for x in v], 4)} | {cs} |")
