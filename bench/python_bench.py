#!/usr/bin/env python3
"""Python Map.log_likelihood batch throughput against the C++ batch call on the same data
(issue #18: within 10 %). Runs the C++ side (python_bench_cpp, eval::scoreSamples as `lhmp
eval-nll`) and the Python side alternately in rounds, each with a warm-up, and prints one JSON
object with the medians, their ratio and the machine.

    PYTHONPATH=BUILD/python /usr/bin/python3 bench/python_bench.py --build BUILD \
        [--map FILE] [--data FILE...] [--rounds 3] [--reps 5] [--threads 0]

Defaults: the authors' full-day ATC CLiFF-map and every ATC test file at the data location
(${LHMP_DATA_DIR}, default datasets/), or the shipped hour under data/atc when that is absent.
Only the scoring call is timed on both sides: on the Python side that includes taking the NumPy
arrays in and handing the result back, which is the overhead being measured.
"""

import argparse
import glob
import json
import os
import pathlib
import platform
import statistics
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


def default_data():
    data_dir = pathlib.Path(os.environ.get("LHMP_DATA_DIR", ROOT / "datasets"))
    files = sorted(glob.glob(str(data_dir / "atc" / "trajectories_20121024_1hz" / "*_test.csv.gz")))
    return files or [str(ROOT / "data" / "atc" / "atc-1024-20_test.csv.gz")]


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", required=True, help="build folder (has bench/python_bench_cpp)")
    ap.add_argument("--map", default=str(ROOT / "data" / "atc" / "cliff_map_20121024_full_day.csv"))
    ap.add_argument("--data", nargs="+", default=None)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--reps", type=int, default=5, help="timed calls per side and round")
    ap.add_argument("--warmup", type=int, default=2)
    ap.add_argument("--threads", type=int, default=0, help="0 = all cores (both sides)")
    args = ap.parse_args()
    files = args.data or default_data()
    cpp_exe = pathlib.Path(args.build) / "bench" / "python_bench_cpp"
    if not cpp_exe.exists():
        sys.exit(f"python_bench: {cpp_exe} not found (build with the Python module on)")

    import lhmp

    m = lhmp.load_map(args.map)
    rec = lhmp.read_recordings(files)
    points, velocities = lhmp.columns(rec["samples"])
    n = len(points)

    cpp_medians, py_medians, cpp_runs, py_sums = [], [], [], []
    for _ in range(args.rounds):
        out = subprocess.run([str(cpp_exe), "--map", args.map, "--data", *files, "--reps",
                              str(args.reps), "--warmup", str(args.warmup), "--threads",
                              str(args.threads)], check=True, capture_output=True, text=True)
        c = json.loads(out.stdout)
        cpp_runs.append(c)
        cpp_medians.append(c["median_s"])
        for _ in range(args.warmup):
            m.log_likelihood(points, velocities, threads=args.threads)
        times = []
        for _ in range(args.reps):
            t0 = time.perf_counter()
            ll = m.log_likelihood(points, velocities, threads=args.threads)
            times.append(time.perf_counter() - t0)
        py_medians.append(statistics.median(times))
        py_sums.append(float(np.sum(np.where(np.isnan(ll), 27.631021115928547, -ll))))

    cpp_s, py_s = statistics.median(cpp_medians), statistics.median(py_medians)
    result = {
        "bench": "python_bench",
        "map": args.map,
        "map_type": m.kind,
        "data": files,
        "samples": n,
        "threads": cpp_runs[0]["threads"],
        "rounds": args.rounds,
        "reps": args.reps,
        "warmup": args.warmup,
        "cpp_median_s": cpp_s,
        "python_median_s": py_s,
        "cpp_samples_per_s": n / cpp_s,
        "python_samples_per_s": n / py_s,
        "python_over_cpp_time": py_s / cpp_s,
        "goal": "python within 10 % of c++ (python_over_cpp_time <= 1.10)",
        "met": py_s / cpp_s <= 1.10,
        "per_round": {"cpp_median_s": cpp_medians, "python_median_s": py_medians},
        "same_scores": all(abs(s - c["nll_sum"]) <= 1e-9 * abs(s) for s, c in zip(py_sums, cpp_runs)),
        "machine": {"cpu": cpu_model(), "cores": os.cpu_count(), "python": sys.version.split()[0],
                    "numpy": np.__version__, "platform": platform.platform()},
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
