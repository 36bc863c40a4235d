"""lhmp.load_map / Map against the CLI on the same files."""

import gzip
import json
import math

import numpy as np
import pytest

import lhmp
from conftest import ATC_CLIFF, ATC_TEST, MAX_NLL, SOURCE, TEST_DATA, cli_error, read_per_sample


def _check_equals_eval_nll(cli, tmp_path, map_path, data_path, fmt=None):
    extra = ("--map-format", fmt) if fmt else ()
    cli("eval-nll", "--map", map_path, "--data", data_path, "--json", tmp_path / "nll.json",
        "--per-sample", tmp_path / "nll.csv", *extra)
    ref = read_per_sample(tmp_path / "nll.csv")
    summary = json.loads((tmp_path / "nll.json").read_text())

    m = lhmp.load_map(str(map_path), format=fmt)
    rec = lhmp.read_recordings(str(data_path))
    points, velocities = lhmp.columns(rec["samples"])
    ll = m.log_likelihood(points, velocities)
    assert ll.dtype == np.float64 and ll.shape == ref.shape
    found = ~np.isnan(ll)
    # Where the map answers, exactly the CLI's value (its CSV prints shortest round-trip text).
    np.testing.assert_array_equal(-ll[found], ref[found])
    # Where it has no information: NaN here, 27.631 there, and the counts agree.
    assert np.all(ref[~found] == MAX_NLL)
    assert int((~found).sum()) == summary["not_found"]
    # eval_nll gives eval-nll's summary.
    s = lhmp.eval_nll(m, rec["samples"])
    assert s["n"] == summary["n"] and s["not_found"] == summary["not_found"]
    assert s["nll_mean"] == summary["nll_mean"] and s["nll_std"] == summary["nll_std"]
    np.testing.assert_array_equal(s["nll"], ref)
    # The thread count does not change a value.
    np.testing.assert_array_equal(m.log_likelihood(points, velocities, threads=1), ll)
    return ll, summary


def test_log_likelihood_equals_eval_nll_per_sample_cliff(cli, tmp_path):
    if not ATC_TEST.exists():
        pytest.skip(f"{ATC_TEST} is missing")
    ll, summary = _check_equals_eval_nll(cli, tmp_path, ATC_CLIFF, ATC_TEST)
    assert summary["n"] == 1332 and np.isfinite(ll).sum() > 1000


def test_log_likelihood_equals_eval_nll_per_sample_nemo(cli, tmp_path):
    # A continuous backend: the tiny model file of the unit tests, scored on the ATC rows.
    _check_equals_eval_nll(cli, tmp_path, TEST_DATA / "nemo_v1_tiny.nemo", ATC_TEST)


def test_nan_where_the_map_has_no_information():
    m = lhmp.load_map(str(ATC_CLIFF), format="cliff-matlab-csv")
    assert m.kind == "discrete"
    points = np.array([[1000.0, 1000.0, 0.0], [-20.0, 0.0, 0.0]])
    v = np.array([[1.0, 0.0], [1.0, 0.0]])
    ll = m.log_likelihood(points, v)
    assert math.isnan(ll[0])
    q = m.query(points)
    assert q["n_components"][0] == 0 and np.all(q["weights"][0] == 0)
    assert math.isnan(m.intensity(points)[0])
    assert np.all(np.isnan(m.sample(points, n=3, seed=1)[0]))


def test_query_mixture_reproduces_the_log_likelihood():
    # The mixture query() returns, evaluated here by the semi-wrapped formula of docs/math.md,
    # gives the map's own log-density.
    m = lhmp.load_map(str(ATC_CLIFF))
    pts = np.array([[-20.0, 0.0, 0.0], [10.0, -5.0, 0.0], [30.0, -10.0, 0.0]])
    vel = np.array([[1.1, 0.3], [0.8, 3.0], [1.3, 6.0]])
    q = m.query(pts)
    ll = m.log_likelihood(pts, vel)
    for i in range(len(pts)):
        if q["n_components"][i] == 0:
            assert math.isnan(ll[i])
            continue
        dens = 0.0
        for j in range(q["n_components"][i]):
            w, mu, S = q["weights"][i, j], q["means"][i, j], q["covariances"][i, j]
            sr, st = math.sqrt(S[0, 0]), math.sqrt(S[1, 1])
            r = max(-0.999, min(0.999, S[0, 1] / (sr * st)))
            dth = (vel[i, 1] - mu[1] + math.pi) % (2 * math.pi) - math.pi
            for k in (-1, 0, 1):
                a = (vel[i, 0] - mu[0]) / sr
                b = (dth + 2 * math.pi * k) / st
                z = (a * a - 2 * r * a * b + b * b) / (1 - r * r)
                dens += w * math.exp(-0.5 * z) / (2 * math.pi * sr * st * math.sqrt(1 - r * r))
        assert ll[i] == pytest.approx(math.log(max(dens, 1e-12)), abs=1e-9)


def test_sample_is_deterministic_for_a_seed():
    m = lhmp.load_map(str(ATC_CLIFF))
    pts = np.array([[-20.0, 0.0, 0.0]] * 4)
    a, b = m.sample(pts, n=5, seed=7), m.sample(pts, n=5, seed=7)
    assert a.shape == (4, 5, 2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, m.sample(pts, n=5, seed=8))


def test_bounds_and_repr():
    m = lhmp.load_map(str(ATC_CLIFF))
    x0, x1, y0, y1 = m.bounds
    assert x0 < x1 and y0 < y1
    assert "discrete" in repr(m)
    assert "nemo" in lhmp.map_formats() and "cliff-matlab-csv" in lhmp.map_formats()


def test_shape_errors_name_the_argument():
    m = lhmp.load_map(str(ATC_CLIFF))
    with pytest.raises(ValueError, match=r"points: shape \(N, 3\) expected"):
        m.log_likelihood(np.zeros((4, 2)), np.zeros((4, 2)))
    with pytest.raises(lhmp.InvalidArgument, match="4 points but 3 velocities"):
        m.log_likelihood(np.zeros((4, 3)), np.zeros((3, 2)))


def test_bad_map_file_gives_the_cli_message(cli, tmp_path):
    bad = TEST_DATA / "cliff_matlab_wrong_columns.csv"
    r = cli("eval-nll", "--map", bad, "--map-format", "cliff-matlab-csv", "--data", ATC_TEST,
            "--json", tmp_path / "x.json", check=False)
    with pytest.raises(lhmp.ParseError) as e:
        lhmp.load_map(str(bad), format="cliff-matlab-csv")
    assert str(e.value) == cli_error(r)
    assert isinstance(e.value, ValueError)


def test_missing_file_is_file_not_found(cli, tmp_path):
    missing = tmp_path / "nothere.csv"
    r = cli("eval-nll", "--map", missing, "--data", ATC_TEST, "--json", tmp_path / "x.json",
            check=False)
    with pytest.raises(FileNotFoundError) as e:
        lhmp.load_map(str(missing))
    assert str(e.value) == cli_error(r)
    assert isinstance(e.value, lhmp.IoError)


def test_bad_recording_gives_the_cli_message(cli, tmp_path):
    bad = TEST_DATA / "atc_non_numeric.csv"
    r = cli("eval-nll", "--map", ATC_CLIFF, "--data", bad, "--json", tmp_path / "x.json",
            check=False)
    with pytest.raises(lhmp.ParseError) as e:
        lhmp.read_recordings(str(bad))
    assert str(e.value) == cli_error(r)


def test_read_recordings_split_and_bounds():
    rec = lhmp.read_recordings(str(ATC_TEST))
    assert len(rec["samples"]["t"]) == 1332
    assert rec["samples"]["person_id"].dtype == np.int64
    kept = lhmp.read_recordings(str(ATC_TEST), bounds=(-20, 0, -10, 10))
    x, y = kept["samples"]["x"], kept["samples"]["y"]
    assert np.all((x >= -20) & (x <= 0) & (y >= -10) & (y <= 10))
    assert kept["excluded_by_bounds"] == 1332 - len(x)
    tr = rec["trajectories"][0]["points"]
    assert tr.shape[1] == 5 and np.all(np.diff(tr[:, 0]) >= 0)
    with pytest.raises(ValueError, match="time_blocks needs block_side"):
        lhmp.read_recordings(str(ATC_TEST), time_blocks=600)


def test_read_recordings_says_where_velocities_and_scenes_come_from():
    # ATC's velocities are the tracker's columns; sgan's are differentiated, per file (scene).
    assert not any(t["velocities_from_positions"]
                   for t in lhmp.read_recordings(str(ATC_TEST))["trajectories"])
    sgan = str(TEST_DATA / "sgan_small.txt")
    two = lhmp.read_recordings([sgan, sgan], format="sgan")["trajectories"]
    assert all(t["velocities_from_positions"] for t in two)
    assert [t["source"] for t in two] == [0, 0, 1, 1]


def test_log_likelihood_equals_eval_nll_with_a_radius(cli, tmp_path):
    # The lookup radius of discrete maps, as --radius: fewer answers at 0.3 m than at 1 m.
    cli("eval-nll", "--map", ATC_CLIFF, "--data", ATC_TEST, "--radius", "0.3", "--json",
        tmp_path / "r.json", "--per-sample", tmp_path / "r.csv")
    ref = read_per_sample(tmp_path / "r.csv")
    m = lhmp.load_map(str(ATC_CLIFF), radius=0.3)
    assert m.radius == 0.3
    ll = m.log_likelihood(*lhmp.columns(lhmp.read_recordings(str(ATC_TEST))["samples"]))
    found = ~np.isnan(ll)
    np.testing.assert_array_equal(-ll[found], ref[found])
    assert np.all(ref[~found] == MAX_NLL)
    wide = lhmp.load_map(str(ATC_CLIFF)).log_likelihood(
        *lhmp.columns(lhmp.read_recordings(str(ATC_TEST))["samples"]))
    assert np.isnan(ll).sum() > np.isnan(wide).sum()
    with pytest.raises(ValueError, match=r"radius = 0; must be finite and > 0"):
        lhmp.load_map(str(ATC_CLIFF), radius=0)


@pytest.mark.parametrize("kind,config", [("stef", "stef.yaml"), ("cliff", "cliff_hourly.yaml")])
def test_log_likelihood_equals_eval_nll_on_built_maps(cli, tmp_path, kind, config):
    # STeF (heading-only) and an hourly CLiFF sequence (a manifest), built by the CLI.
    out = tmp_path / ("m.stef" if kind == "stef" else "m.yaml")
    cli("build", "--type", kind, "--config", SOURCE / "configs" / "atc" / config, "--data",
        ATC_TEST, "--out", out)
    ll, _ = _check_equals_eval_nll(cli, tmp_path, out, ATC_TEST)
    assert np.isfinite(ll).sum() > 1000
    assert lhmp.load_map(str(out)).kind == ("stef" if kind == "stef" else "sequence")


def test_concurrent_calls_from_python_threads_agree():
    # Batch calls release the GIL: many Python threads on one map give the single-thread answer.
    import threading

    m = lhmp.load_map(str(ATC_CLIFF))
    p, v = lhmp.columns(lhmp.read_recordings(str(ATC_TEST))["samples"])
    ref = m.log_likelihood(p, v, threads=1)
    results = [None] * 6

    def work(i):
        results[i] = m.log_likelihood(p, v, threads=1)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        np.testing.assert_array_equal(r, ref)


@pytest.mark.parametrize("name,fmt", [("cliff_python_small.csv", "cliff-python-csv"),
                                      ("cliff_small.xml", "cliff-xml"),
                                      ("cliff_matlab_small.csv", None)])
def test_log_likelihood_equals_eval_nll_for_every_published_format(cli, tmp_path, name, fmt):
    # The small published-format maps of the unit tests, with and without --map-format.
    _check_equals_eval_nll(cli, tmp_path, TEST_DATA / name, ATC_TEST, fmt)


def test_truncated_gzip_recording_gives_the_cli_message(cli, tmp_path):
    # A recording without its 8-byte gzip trailer (every row still there): refused by both, with
    # the same message naming the file (issue 37).
    data = gzip.compress(gzip.decompress(ATC_TEST.read_bytes()))
    bad = tmp_path / "no_trailer.csv.gz"
    bad.write_bytes(data[:-8])
    r = cli("eval-nll", "--map", ATC_CLIFF, "--data", bad, "--json", tmp_path / "x.json",
            check=False)
    with pytest.raises(lhmp.ParseError) as e:
        lhmp.read_recordings(str(bad))
    assert str(e.value) == cli_error(r)
    assert str(bad) + ": truncated gzip stream" in str(e.value)
