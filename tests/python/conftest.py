"""Fixtures of the Python module's tests (run by ctest as `python_pytest`, docs/python.md).

ctest sets PYTHONPATH to <build>/python, LHMP_CLI to the `lhmp` binary of the same build and
LHMP_SOURCE_DIR to the source tree; the data used ships with the repository (data/atc,
tests/data)."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import lhmp

SOURCE = pathlib.Path(os.environ.get("LHMP_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
ATC_TEST = SOURCE / "data" / "atc" / "atc-1024-20_test.csv.gz"
ATC_TRAIN = SOURCE / "data" / "atc" / "atc-1024-20_train.csv.gz"
ATC_CLIFF = SOURCE / "data" / "atc" / "cliff_map_20121024_full_day.csv"
TEST_DATA = SOURCE / "tests" / "data"

# −ln(1e−12): the score of a sample where the map has no information (docs/math.md).
MAX_NLL = 27.631021115928547


def _cli():
    path = os.environ.get("LHMP_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("LHMP_CLI is not set to the lhmp binary (run through ctest)")
    return path


@pytest.fixture
def cli():
    """Runs `lhmp ARGS...`; returns the CompletedProcess (text)."""
    exe = _cli()

    def run(*args, check=True):
        r = subprocess.run([exe, "--quiet", *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"lhmp {' '.join(map(str, args))} failed:\n{r.stderr}")
        return r

    return run


def cli_error(result):
    """The message of a failed CLI run: stderr without the `lhmp: error: ` prefix."""
    assert result.returncode != 0
    lines = [l for l in result.stderr.splitlines() if l.startswith("lhmp: error: ")]
    assert lines, result.stderr
    return lines[-1][len("lhmp: error: "):]


@pytest.fixture(scope="session")
def atc_test():
    if not ATC_TEST.exists():
        pytest.skip(f"{ATC_TEST} is missing")
    return lhmp.read_recordings(str(ATC_TEST))


def read_per_sample(path):
    """The nll column of an `eval-nll --per-sample` CSV, parsed exactly (shortest round-trip
    text)."""
    rows = pathlib.Path(path).read_text().splitlines()
    assert rows[0] == "t,person_id,x,y,speed,heading,nll"
    return np.array([float(r.rsplit(",", 1)[1]) for r in rows[1:]])
