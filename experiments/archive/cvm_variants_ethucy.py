#!/usr/bin/env python3
"""What constant velocity misses at 4.8 s on ETH/UCY: dynamics and interaction variants, measured.

A side study for the predictor (docs/results/predictor.md, "Beyond the map: dynamics and other
people"). It asks whether anything *besides* the map could move the ETH/UCY 4.8 s point prediction
well below constant velocity: continuing the observed turn rate or acceleration, slowing down, being
pushed away from the people around (a social-force repulsion from their constant-velocity futures),
or sharing the start velocity with the people one walks with.

Data: the five tuned scenes' training persons only (sgan files, id % 10 != 0); the test persons of
the person split are dropped when the file is read, also as neighbours. Windows: each person's first
window and a window every 0.4 s (8 observed positions, 12 predicted, all frames present). The
baseline is the last observed velocity (the `--predictor cvm` of configs/ethucy/lhmp.yaml weights the
last velocity almost alone: window sigma 0.5 steps); every variant starts from it. Neighbours of a
window are the persons seen at its last observed frame and the frame before.

Printed per variant and window kind: the pooled 4.8 s ADE over the baseline's, per scene and their
mean. Pure Python, no map, a few minutes. Chooses nothing (a side study, retired:
experiments/archive/README.md).

Usage: experiments/archive/cvm_variants_ethucy.py [--json OUT.json]     env: LHMP_DATA_DIR (default datasets)
"""
import collections
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
from experiments import common  # noqa: E402

SCENES = common.SCENES
DT, OBS, PRED = 0.4, 8, 12

# name -> (family, parameters); the baseline first.
VARIANTS = [
    ("constant velocity", ("cv", {})),
    ("slow down 1 %/s", ("shrink", {"alpha": 0.99})),
    ("slow down 2 %/s", ("shrink", {"alpha": 0.98})),
    ("slow down 3 %/s", ("shrink", {"alpha": 0.97})),
    ("turn rate (3 steps), fading 0.5 s", ("turn", {"n": 3, "T": 0.5})),
    ("turn rate (3 steps), fading 1 s", ("turn", {"n": 3, "T": 1.0})),
    ("acceleration (5 steps), fading 0.5 s", ("accel", {"n": 5, "T": 0.5})),
    ("acceleration (5 steps), fading 1 s", ("accel", {"n": 5, "T": 1.0})),
    ("repulsion A 0.5, B 0.3 m, front-weighted", ("social", {"A": 0.5, "B": 0.3, "back": 0.3})),
    ("repulsion A 1, B 0.3 m, front-weighted", ("social", {"A": 1.0, "B": 0.3, "back": 0.3})),
    ("group velocity, 1 m, |dv| < 0.3, w 0.3", ("group", {"R": 1.0, "dv": 0.3, "w": 0.3})),
    ("group velocity, 1.5 m, |dv| < 0.6, w 0.3", ("group", {"R": 1.5, "dv": 0.6, "w": 0.3})),
    ("group velocity, 1.5 m, |dv| < 0.6, w 1", ("group", {"R": 1.5, "dv": 0.6, "w": 1.0})),
]


def load(scene):
    """{person: {frame: (x, y)}}, {frame: {person: (x, y)}} and the frame step, training persons only."""
    tracks = collections.defaultdict(dict)
    for c in common.training_rows(scene):  # a test person of the person split is never read
        tracks[int(float(c[1]))][int(round(float(c[0])))] = (float(c[2]), float(c[3]))
    frames = collections.defaultdict(dict)
    for person, d in tracks.items():
        for fr, p in d.items():
            frames[fr][person] = p
    fs = sorted(frames)
    step = min(b - a for a, b in zip(fs, fs[1:]))
    return tracks, frames, step


def windows(tracks, step, every):
    """(person, last observed frame) of each window with all OBS + PRED frames present."""
    for person, d in tracks.items():
        for f0 in (sorted(d) if every else sorted(d)[:1]):
            if all(f0 + k * step in d for k in range(OBS + PRED)):
                yield person, f0 + (OBS - 1) * step


def velocity(d, fr, step):
    p, q = d[fr], d[fr - step]
    return (p[0] - q[0]) / DT, (p[1] - q[1]) / DT


def neighbours(tracks, frames, person, fr, step):
    return [(p, velocity(tracks[j], fr, step)) for j, p in frames[fr].items()
            if j != person and fr - step in tracks[j]]


def wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def rollout(tracks, frames, person, fr, step, family, prm):
    d = tracks[person]
    x, y = d[fr]
    vx, vy = velocity(d, fr, step)
    if family == "group":
        sx, sy, n = vx, vy, 1.0
        for (px, py), (ux, uy) in neighbours(tracks, frames, person, fr, step):
            if math.hypot(px - x, py - y) < prm["R"] and math.hypot(ux - vx, uy - vy) < prm["dv"]:
                sx, sy, n = sx + prm["w"] * ux, sy + prm["w"] * uy, n + prm["w"]
        vx, vy = sx / n, sy / n
    speed, heading = math.hypot(vx, vy), math.atan2(vy, vx)
    rate = acc = 0.0
    if family in ("turn", "accel"):
        n = prm["n"]
        vs = [velocity(d, fr - k * step, step) for k in range(n, -1, -1)]
        sp = [math.hypot(*v) for v in vs]
        if min(sp) > 0.2:  # headings of standing people are noise
            hs = [math.atan2(v[1], v[0]) for v in vs]
            rate = sum(wrap(hs[k + 1] - hs[k]) for k in range(n)) / (n * DT)
            acc = (sp[-1] - sp[0]) / (n * DT)
    nbs = neighbours(tracks, frames, person, fr, step) if family == "social" else []
    out = []
    for k in range(1, PRED + 1):
        t = k * DT
        if family == "turn":
            heading += rate * math.exp(-t / prm["T"]) * DT
        if family == "accel":
            speed = max(0.0, speed + acc * math.exp(-t / prm["T"]) * DT)
        if family == "social" and speed > 1e-9:
            cx, cy = speed * math.cos(heading), speed * math.sin(heading)
            fx = fy = 0.0
            for (px, py), (ux, uy) in nbs:
                qx, qy = px + ux * DT * (k - 1), py + uy * DT * (k - 1)  # the neighbour's CV future
                dx, dy = x - qx, y - qy
                dd = math.hypot(dx, dy)
                if dd < 1e-6 or dd > 3.0:
                    continue
                ahead = -(dx * cx + dy * cy) / (dd * speed)  # 1: straight ahead, -1: behind
                f = prm["A"] * math.exp(-dd / prm["B"]) * (prm["back"] + (1 - prm["back"]) * (1 + ahead) / 2)
                fx, fy = fx + f * dx / dd, fy + f * dy / dd
            heading = math.atan2(cy + fy * DT, cx + fx * DT)  # the push turns; the speed is kept
        s = speed * (prm["alpha"] ** t if family == "shrink" else 1.0)
        x, y = x + s * math.cos(heading) * DT, y + s * math.sin(heading) * DT
        out.append((x, y))
    truth = [d[fr + k * step] for k in range(1, PRED + 1)]
    return sum(math.hypot(a[0] - b[0], a[1] - b[1]) for a, b in zip(out, truth)) / PRED


def main():
    js = sys.argv[sys.argv.index("--json") + 1] if "--json" in sys.argv else None
    data = {s: load(s) for s in SCENES}
    result = {"scenes": SCENES, "horizon_s": DT * PRED, "windows": {}, "variants": {}}
    print("| variant | windows | " + " | ".join(SCENES) + " | mean |")
    print("|---" * (len(SCENES) + 3) + "|")
    for every in (False, True):
        kind = "every 0.4 s" if every else "first"
        base = None
        for name, (family, prm) in VARIANTS:
            tot, cnt = {}, {}
            for s in SCENES:
                tracks, frames, step = data[s]
                ades = [rollout(tracks, frames, p, fr, step, family, prm) for p, fr in windows(tracks, step, every)]
                tot[s], cnt[s] = sum(ades), len(ades)
            if base is None:
                base = tot
                result["windows"][kind] = cnt
            ratios = [tot[s] / base[s] for s in SCENES]
            mean = sum(ratios) / len(ratios)
            result["variants"].setdefault(name, {})[kind] = {"ratios": ratios, "mean": mean}
            print(f"| {name} | {kind} | " + " | ".join(f"{r:.3f}" for r in ratios) + f" | {mean:.3f} |", flush=True)
    if js:
        with open(js + ".tmp", "w") as f:
            json.dump(result, f, indent=1)
        os.replace(js + ".tmp", js)


if __name__ == "__main__":
    main()
