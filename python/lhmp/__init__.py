"""lhmp: long-term human motion prediction on maps of dynamics, from Python.

The C++ libraries behind the `lhmp` command, on NumPy arrays (docs/python.md):

    import lhmp
    m = lhmp.load_map("datasets/atc/mods/cliff_map_20121024_full_day.csv")
    rec = lhmp.read_recordings("datasets/atc/trajectories_20121024_1hz/1000_test.csv.gz")
    s = rec["samples"]
    ll = m.log_likelihood(np.c_[s["x"], s["y"], s["t"]], np.c_[s["speed"], s["heading"]])

Errors are lhmp.Error subclasses carrying the CLI's messages: InvalidArgument and ParseError are
also ValueError, IoError is an OSError, FileNotFound also a FileNotFoundError.
"""

from ._lhmp import (  # noqa: F401
    Error,
    FileNotFound,
    Forecaster,
    ForecasterTrainResult,
    InvalidArgument,
    IoError,
    Map,
    ParseError,
    TrainResult,
    build_map,
    eval_nll,
    eval_predictor,
    load_forecaster,
    load_map,
    map_formats,
    plan,
    predict,
    read_recordings,
    train_forecaster,
    train_nemo,
    trajectory_seed,
    view,
)

__all__ = [
    "Error", "FileNotFound", "Forecaster", "ForecasterTrainResult", "InvalidArgument", "IoError",
    "Map", "ParseError", "TrainResult", "build_map", "eval_nll", "eval_predictor",
    "load_forecaster", "load_map", "map_formats", "plan", "predict", "read_recordings",
    "train_forecaster", "train_nemo", "trajectory_seed", "view", "columns",
]


def columns(samples):
    """(points (N, 3: x, y, t), velocities (N, 2: speed, heading)) of a samples dict, as
    Map.log_likelihood takes them."""
    import numpy as np

    points = np.column_stack([samples["x"], samples["y"], samples["t"]])
    velocities = np.column_stack([samples["speed"], samples["heading"]])
    return points, velocities
