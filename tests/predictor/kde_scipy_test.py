#!/usr/bin/python3
"""The product's KDE-NLL against SciPy's gaussian_kde on recorded rollouts (issue #35).

    kde_scipy_test.py LHMP SOURCE_DIR WORK_DIR

Writes a small 1 Hz recording of walkers that turn, speed up and stop, runs
`lhmp predict --predictor cvm` with the noisy constant-velocity config of ATC
(configs/atc/lhmp_cvm_noisy.yaml: 20 rollouts, the standard metric) and with the MoD-free
deterministic one-rollout config for a degenerate case, recording every rollout (--csv) and the
per-window scores (--per-trajectory). Then, independently of the product's code:

  * the truth at each horizon is the recording's position linearly interpolated at the rollout
    step's time;
  * scipy.stats.gaussian_kde (Scott's rule, no floor) is fitted to the k rollout positions at the
    horizon step and evaluated at the truth; the log-density is clipped below at -20 and
    NLL = -log-density.

Every window whose rollouts' covariance is regular must agree within 0.01 nats (the product adds
its 0.01 m floor to the bandwidth; nothing else differs), and the JSON's kde_nll_mean must equal
the mean of the per-window values; the windows SciPy cannot fit (singular covariance) must be
exactly those flagged kde_degenerate, and the JSON's kde_degenerate_fraction their share.

Exit 77 (skip) when SciPy or numpy is missing.
"""

import csv
import json
import math
import os
import random
import subprocess
import sys

SKIP = 77
try:
    import numpy as np
    from scipy.stats import gaussian_kde
except ImportError:
    print("scipy / numpy missing: skipped")
    sys.exit(SKIP)


def write_recording(path):
    """ATC-format rows (time, id, x, y, speed, heading), 1 Hz, 30 walkers of 70 s."""
    rng = random.Random(35)
    rows = []
    for pid in range(1, 31):
        x, y = rng.uniform(-20, 20), rng.uniform(-20, 20)
        heading = rng.uniform(0, 2 * math.pi)
        speed = rng.uniform(0.6, 1.5)
        t = 1000.0 + pid * 3.0
        for _ in range(70):
            rows.append((t + rng.uniform(-0.02, 0.02), pid, x, y, speed, heading))
            heading += rng.gauss(0, 0.15)
            speed = max(0.0, speed + rng.gauss(0, 0.1))
            if pid % 10 == 0:  # some stand still
                speed = 0.0
            x += speed * math.cos(heading)
            y += speed * math.sin(heading)
            t += 1.0
    rows.sort()
    with open(path, "w") as f:
        for r in rows:
            f.write("%.3f,%d,%.4f,%.4f,%.4f,%.5f\n" % (r[0], r[1], r[2], r[3], r[4],
                                                     r[5] % (2 * math.pi)))
    tracks = {}
    for r in rows:
        tracks.setdefault(r[1], []).append((r[0], r[2], r[3]))
    return tracks


def interpolate(track, t):
    for (t0, x0, y0), (t1, x1, y1) in zip(track, track[1:]):
        if t0 <= t <= t1:
            u = (t - t0) / (t1 - t0)
            return x0 + u * (x1 - x0), y0 + u * (y1 - y0)
    t_last, x_last, y_last = track[-1]
    if t_last < t <= t_last + 0.1:  # evaluation.horizon_tolerance_s
        return x_last, y_last
    return None


def scipy_nll(points, truth):
    if len(points) < 2:
        return None  # no covariance
    try:
        with np.errstate(all="ignore"):
            kde = gaussian_kde(np.array(points).T)  # Scott's rule
            logp = float(kde.logpdf(np.array(truth).reshape(2, 1))[0])
    except (np.linalg.LinAlgError, ValueError):
        return None  # singular covariance
    if math.isnan(logp):
        return None
    return -max(logp, -20.0)


def check(lhmp, config, work, tracks, name, rec):
    out = os.path.join(work, name)
    cmd = [lhmp, "predict", "--predictor", "cvm", "--data", rec, "--config", config,
           "--json", out + ".json", "--csv", out + ".rollouts.csv",
           "--per-trajectory", out + ".traj.csv", "--quiet", "--threads", "1"]
    subprocess.run(cmd, check=True)
    summary = json.load(open(out + ".json"))
    dt = summary["config"]["predictor"]["dt_s"]
    horizons = summary["config"]["evaluation"]["horizons_s"]
    rollouts = {}  # (trajectory_index, step) -> [(x, y)], and its time
    times = {}
    person = {}
    with open(out + ".rollouts.csv") as f:
        for r in csv.DictReader(f):
            key = (int(r["trajectory_index"]), int(r["step"]))
            rollouts.setdefault(key, []).append((float(r["x_m"]), float(r["y_m"])))
            times[key] = float(r["t_s"])
            person[int(r["trajectory_index"])] = int(r["person_id"])
    failures = 0
    compared = 0
    for hi, h in enumerate(horizons):
        n_steps = int(round(h / dt))
        values, degenerate, scored = [], 0, 0
        with open(out + ".traj.csv") as f:
            rows = [r for r in csv.DictReader(f) if float(r["horizon_s"]) == h]
        for r in rows:
            if r["covered"] != "1":
                continue
            scored += 1
            ti = int(r["trajectory_index"])
            key = (ti, n_steps)
            truth = interpolate(tracks[person[ti]], times[key])
            if truth is None:
                print("%s: no truth for window %d at %g s" % (name, ti, h))
                failures += 1
                continue
            ours = float(r["kde_nll"])
            values.append(ours)
            ref = scipy_nll(rollouts[key], truth)
            flagged = r["kde_degenerate"] == "1"
            if ref is None:
                degenerate += 1
                if not flagged:
                    print("%s: window %d at %g s: SciPy finds the covariance singular, the "
                          "product does not flag it" % (name, ti, h))
                    failures += 1
                continue
            if flagged:
                print("%s: window %d at %g s flagged degenerate, SciPy fits it" % (name, ti, h))
                failures += 1
            compared += 1
            if abs(ours - ref) > 0.01:
                print("%s: window %d at %g s: product %.5f, SciPy %.5f" % (name, ti, h, ours, ref))
                failures += 1
        hs = summary["horizons"][hi]
        if scored != hs["n"]:
            print("%s: %g s: %d covered windows, JSON n = %d" % (name, h, scored, hs["n"]))
            failures += 1
        if scored and abs(hs["kde_nll_mean"] - sum(values) / len(values)) > 1e-3:
            print("%s: %g s: kde_nll_mean %.5f, mean of the windows %.5f" %
                  (name, h, hs["kde_nll_mean"], sum(values) / len(values)))
            failures += 1
        if scored and abs(hs["kde_degenerate_fraction"] - degenerate / scored) > 1e-9:
            print("%s: %g s: kde_degenerate_fraction %.4f, SciPy %.4f" %
                  (name, h, hs["kde_degenerate_fraction"], degenerate / scored))
            failures += 1
    return failures, compared


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 2
    lhmp, src, work = sys.argv[1:]
    os.makedirs(work, exist_ok=True)
    rec = os.path.join(work, "walkers.csv")
    tracks = write_recording(rec)
    noisy = os.path.join(src, "configs", "atc", "lhmp_cvm_noisy.yaml")
    det = os.path.join(work, "cvm_one.yaml")
    with open(noisy) as f, open(det, "w") as g:
        g.write(f.read().replace("rollouts: 20", "rollouts: 1"))
    failures, compared = check(lhmp, noisy, work, tracks, "noisy", rec)
    f2, _ = check(lhmp, det, work, tracks, "one_rollout", rec)
    failures += f2
    if compared < 100:
        print("only %d windows compared" % compared)
        failures += 1
    print("kde_scipy_test: %d windows compared with SciPy, %d failures" % (compared, failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
