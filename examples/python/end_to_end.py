#!/usr/bin/env python3
"""End to end from Python: build a CLiFF-map and train a small NeMo from the shipped ATC hour,
score both by NLL on the held-out persons, predict one test track, plan a path across the mall.

Run from a build (docs/python.md):
    PYTHONPATH=build/python /usr/bin/python3 examples/python/end_to_end.py --out out/py_example
Writes OUT/cliff.lhmp, OUT/nemo.nemo and OUT/plan.png, and prints what it did.
"""

import argparse
import os
import pathlib

import numpy as np

import lhmp

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "data" / "atc"  # the ATC hour 20:00-20:27 shipped with the repository


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/py_example", help="output folder")
    ap.add_argument("--epochs", type=int, default=5, help="NeMo training epochs")
    ap.add_argument("--threads", type=int, default=0, help="worker threads (0 = all cores)")
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    # 1. Recordings: the person split of the shipped hour, as NumPy columns.
    train = lhmp.read_recordings(str(DATA / "atc-1024-20_train.csv.gz"))
    test = lhmp.read_recordings(str(DATA / "atc-1024-20_test.csv.gz"))
    print(f"train {len(train['samples']['t'])} samples, test {len(test['samples']['t'])}")

    # 2. Two maps: a CLiFF-map with the defaults (`lhmp build --type cliff`) and a small NeMo.
    cliff = lhmp.build_map("cliff", train, out=str(out / "cliff.lhmp"), threads=args.threads)
    config = {
        "network": {"grid_height": 16, "grid_width": 16, "grid_features": 8,
                    "spatial_hidden": 64, "spatial_out": 32, "siren_hidden": 32},
        "normalization": {"bounds": [-60, 80, -40, 20], "time_mode": "static"},
        "training": {"epochs": args.epochs, "learning_rate": 0.005, "threads": args.threads},
    }
    trained = lhmp.train_nemo(train, config=config, out=str(out / "nemo.nemo"))
    print(f"nemo: {trained.message}; best epoch {trained.best_epoch}")

    # 3. NLL on the test persons (`lhmp eval-nll`), and the per-sample log-density directly.
    for name, m in (("cliff", cliff), ("nemo", trained.map)):
        s = lhmp.eval_nll(m, test)
        print(f"{name:5s} NLL {s['nll_mean']:.4f} ± {s['nll_std']:.4f} (n {s['n']}, "
              f"not found {s['not_found']})")
    points, velocities = lhmp.columns(test["samples"])
    ll = trained.map.log_likelihood(points, velocities)
    print(f"nemo mean log-density {np.nanmean(ll):.4f} over {np.isfinite(ll).sum()} samples")

    # 4. Predict one test track from its first 4 points (the protocol's observation window).
    track = max(test["trajectories"], key=lambda t: len(t["points"]))["points"]
    config = {"predictor": {"horizon_s": 20, "num_rollouts": 10},
              "evaluation": {"horizons_s": [10, 20]}}
    pred = lhmp.predict(cliff, track[:4], config=config)
    truth = track[np.searchsorted(track[:, 0], pred["times"][-1] - 0.5)]
    err = np.hypot(*(pred["point"][-1] - truth[1:3]))
    print(f"predict: {pred['rollouts'].shape[0]} rollouts of {pred['rollouts'].shape[1]} steps; "
          f"point prediction {err:.2f} m from the truth at +20 s")

    # 5. Plan across the mall on the walkable-area mask with the CLiFF-map's flow.
    plan = lhmp.plan(cliff, str(DATA / "map.yaml"), start=(-23, 1, 0), goal=(41, -17, 0),
                     time=1351076400, config=str(ROOT / "configs" / "atc" / "plan.yaml"),
                     iterations=1500, png=str(out / "plan.png"))
    print(f"plan: {'solved' if plan['solved'] else 'NOT solved'}, {plan['length_m']:.1f} m, "
          f"against the flow {100 * plan['against_flow_fraction']:.0f} %, "
          f"{len(plan['path'])} states; wrote {out / 'plan.png'}")
    return 0 if plan["solved"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
