#!/usr/bin/python3
"""The map-free MLP peer of issue 40 in PyTorch: a reference for `lhmp train-forecaster --kind mlp`
(tests and comparisons only; the library never runs Python).

Architecture, inputs, loss and training as docs/forecaster.md describes them:
  * every track resampled to an exact DT grid from its first point (linear interpolation);
  * training windows start every 3 grid steps: OBS observed grid points and >= 1 future point;
  * input: last observed position scaled to [-1, 1] by the bounds, the OBS-1 step displacements
    [m], sin and cos of 2 pi (t mod 86400) / 86400 of the last observed time;
  * MLP 2 x 256 ReLU (PyTorch's default init), output the H future offsets [m];
  * loss: sum |dx| + |dy| over the reached coordinates / their count in the batch;
  * Adam 1e-3, batch 512 (last partial batch kept), 40 epochs, seed 0.
Scoring (the peer window rule): one window per test track, its first OBS grid points observed,
ADE over steps 1..h for the tracks whose grid reaches h. Chooses nothing (a reference).

Usage:
  experiments/forecaster_peer.py --train A_train.csv.gz ... --test A_test.csv.gz ... \
      [--dt 1 --obs 4 --horizon 60 --bounds -60 80 -40 20 --seed 0 --epochs 40] [--json OUT]
Files: ATC csv (epoch_s, person_id, x_m, y_m, speed, heading; gzip or plain).
"""

import argparse
import csv
import gzip
import json
import math
import sys
import time

import numpy as np
import torch


def read_tracks(paths):
    rows = {}
    for p in paths:
        opener = gzip.open if p.endswith(".gz") else open
        with opener(p, "rt") as f:
            for r in csv.reader(f):
                if not r:
                    continue
                rows.setdefault(int(r[1]), []).append((float(r[0]), float(r[2]), float(r[3])))
    return [np.array(sorted(v)) for _, v in sorted(rows.items())]


def resample(track, dt):
    t = track[:, 0]
    n = int(math.floor((t[-1] - t[0]) / dt + 1e-9)) + 1
    g = t[0] + dt * np.arange(n)
    return g, np.interp(g, t, track[:, 1]), np.interp(g, t, track[:, 2])


def features(g, x, y, s, obs, bounds):
    xmin, xmax, ymin, ymax = bounds
    last = s + obs - 1
    f = [2 * (x[last] - xmin) / (xmax - xmin) - 1, 2 * (y[last] - ymin) / (ymax - ymin) - 1]
    for i in range(s + 1, s + obs):
        f += [x[i] - x[i - 1], y[i] - y[i - 1]]
    a = 2 * math.pi * (g[last] % 86400.0) / 86400.0
    return f + [math.sin(a), math.cos(a)]


def windows(tracks, dt, obs, H, bounds, stride):
    X, Y, M = [], [], []
    for tr in tracks:
        g, x, y = resample(tr, dt)
        n = len(g)
        for s in range(0, n - obs, stride):
            X.append(features(g, x, y, s, obs, bounds))
            last = s + obs - 1
            tgt = np.zeros((H, 2))
            msk = np.zeros((H, 2))
            k = min(H, n - 1 - last)
            tgt[:k, 0] = x[last + 1:last + 1 + k] - x[last]
            tgt[:k, 1] = y[last + 1:last + 1 + k] - y[last]
            msk[:k] = 1
            Y.append(tgt.ravel())
            M.append(msk.ravel())
    return (torch.tensor(np.array(X), dtype=torch.float32),
            torch.tensor(np.array(Y), dtype=torch.float32),
            torch.tensor(np.array(M), dtype=torch.float32))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--train", nargs="+", required=True)
    ap.add_argument("--test", nargs="+", required=True)
    ap.add_argument("--dt", type=float, default=1.0)
    ap.add_argument("--obs", type=int, default=4)
    ap.add_argument("--horizon", type=float, default=60.0)
    ap.add_argument("--horizons", type=float, nargs="+", default=[10, 20, 30, 40, 50, 60])
    ap.add_argument("--bounds", type=float, nargs=4, default=[-60, 80, -40, 20])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--epochs", type=int, default=40)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json")
    a = ap.parse_args()
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    H = int(round(a.horizon / a.dt))
    X, Y, M = windows(read_tracks(a.train), a.dt, a.obs, H, a.bounds, 3)
    net = torch.nn.Sequential(torch.nn.Linear(X.shape[1], 256), torch.nn.ReLU(),
                              torch.nn.Linear(256, 256), torch.nn.ReLU(),
                              torch.nn.Linear(256, 2 * H))
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    t0 = time.time()
    for epoch in range(a.epochs):
        perm = torch.randperm(X.shape[0])
        total, count = 0.0, 0.0
        for b in range(0, X.shape[0], 512):
            idx = perm[b:b + 512]
            m = M[idx]
            loss = ((net(X[idx]) - Y[idx]).abs() * m).sum() / m.sum()
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * m.sum().item()
            count += m.sum().item()
        print(f"epoch {epoch + 1}/{a.epochs} loss {total / count:.4f} {time.time() - t0:.0f} s",
              file=sys.stderr)
    # The peer's windows: one per test track.
    errs = {h: [] for h in a.horizons}
    with torch.no_grad():
        for tr in read_tracks(a.test):
            g, x, y = resample(tr, a.dt)
            if len(g) < a.obs + 1:
                continue
            out = net(torch.tensor([features(g, x, y, 0, a.obs, a.bounds)],
                                   dtype=torch.float32))[0].numpy().reshape(H, 2)
            last = a.obs - 1
            for h in a.horizons:
                k = int(round(h / a.dt))
                if last + k >= len(g):
                    continue
                px = x[last] + out[:k, 0]
                py = y[last] + out[:k, 1]
                d = np.hypot(px - x[last + 1:last + 1 + k], py - y[last + 1:last + 1 + k])
                errs[h].append(float(d.mean()))
    res = {"seed": a.seed, "seconds": time.time() - t0, "windows": int(X.shape[0]),
           "horizons": [{"horizon_s": h, "n": len(errs[h]),
                         "ade": float(np.mean(errs[h])) if errs[h] else None}
                        for h in a.horizons]}
    print(json.dumps(res))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
