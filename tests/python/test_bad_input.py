"""Bad input from Python gets a clear error naming the argument, the value and the rule (as the
CLI's messages), before any work: never an abort, a silently wrong result, nor an output written
over an input (docs/reliability.md, "Bad input: defined answers")."""

import shutil

import numpy as np
import pytest

import lhmp
from conftest import ATC_CLIFF, TEST_DATA

TINY = {
    "network": {"grid_height": 4, "grid_width": 4, "grid_features": 4, "spatial_hidden": 8,
                "spatial_out": 8, "siren_hidden": 8, "components": 1},
    "normalization": {"bounds": [-60, 80, -40, 20], "time_mode": "static"},
    "training": {"epochs": 1, "batch_size": 256, "learning_rate": 0.01, "seed": 3, "threads": 1},
}
OVERWRITE = "an output must not overwrite the command's input"


def samples(n=50):
    rng = np.random.default_rng(0)
    a = np.zeros((n, 6))
    a[:, 0] = np.arange(n) * 0.1
    a[:, 1] = np.arange(n) % 3
    a[:, 2:4] = rng.uniform(0, 10, (n, 2))
    a[:, 4] = 1.0
    a[:, 5] = 0.5
    return a


@pytest.fixture
def recording(tmp_path):
    p = tmp_path / "cp.csv"
    shutil.copy(TEST_DATA / "atc_small.csv", p)
    return p


def unchanged(path, before):
    assert path.read_bytes() == before


# --- 1, 9: outputs never overwrite inputs; bad outputs refused before the work -----------------

def test_train_nemo_out_may_not_be_its_data_or_config(recording, tmp_path):
    before = recording.read_bytes()
    with pytest.raises(lhmp.InvalidArgument, match=f"out = '.*cp.csv'; is also data: {OVERWRITE}"):
        lhmp.train_nemo(str(recording), config=TINY, out=str(recording))
    unchanged(recording, before)
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text("training:\n  epochs: 1\n")
    with pytest.raises(lhmp.InvalidArgument, match=f"is also config: {OVERWRITE}"):
        lhmp.train_nemo(str(recording), config=str(cfg), out=str(cfg))
    with pytest.raises(lhmp.InvalidArgument, match=f"checkpoint = .*is also data: {OVERWRITE}"):
        lhmp.train_nemo(str(recording), config=TINY, checkpoint=str(recording))
    with pytest.raises(lhmp.InvalidArgument, match="two outputs cannot share one file"):
        lhmp.train_nemo(str(recording), config=TINY, out=str(tmp_path / "m.nemo"),
                        checkpoint=str(tmp_path / "m.nemo"))
    unchanged(recording, before)


@pytest.mark.parametrize("out, rule", [("", "needs a file name"),
                                       (".", "is a directory, not a file"),
                                       ("missing/m.nemo", "does not exist")])
def test_train_nemo_refuses_a_bad_out_before_training(out, rule, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(lhmp.InvalidArgument, match=f"out = '{out}'.*{rule}"):
        lhmp.train_nemo(samples(), config=TINY, out=out)


def test_build_map_out_may_not_be_its_data_or_config(recording, tmp_path):
    before = recording.read_bytes()
    with pytest.raises(lhmp.InvalidArgument, match=f"is also data: {OVERWRITE}"):
        lhmp.build_map("cliff", str(recording), out=str(recording))
    unchanged(recording, before)
    cfg = tmp_path / "ch.yaml"
    cfg.write_text("cliff: {}\n")
    text = cfg.read_text()
    with pytest.raises(lhmp.InvalidArgument, match=f"is also config: {OVERWRITE}"):
        lhmp.build_map("cliff", samples(), out=str(cfg), config=str(cfg))
    assert cfg.read_text() == text


def test_build_map_names_out_when_a_file_is_in_its_path(recording):
    # was: RuntimeError "filesystem error: cannot create directories: Not a directory"
    with pytest.raises(lhmp.InvalidArgument, match=r"out = '.*cp.csv/x.lhmp'; '.*cp.csv' is a file"):
        lhmp.build_map("cliff", samples(), out=str(recording) + "/x.lhmp")


def test_view_out_may_not_be_its_map_or_occupancy(tmp_path):
    m = lhmp.load_map(str(ATC_CLIFF))
    copy = tmp_path / "map.csv"
    shutil.copy(ATC_CLIFF, copy)
    mm = lhmp.load_map(str(copy))
    before = copy.read_bytes()
    with pytest.raises(lhmp.InvalidArgument, match=f"out = .*is also map: {OVERWRITE}"):
        lhmp.view(mm, str(copy))
    unchanged(copy, before)
    occ = write_occupancy(tmp_path)
    with pytest.raises(lhmp.InvalidArgument, match=f"is also occupancy: {OVERWRITE}"):
        lhmp.view(m, str(occ), occupancy=str(occ))
    with pytest.raises(lhmp.InvalidArgument, match="out = None; needs a file name"):
        lhmp.view(m, None)
    with pytest.raises(lhmp.InvalidArgument, match="out = ''; needs a file name"):
        lhmp.view(m, "")


def write_occupancy(tmp_path):
    img = tmp_path / "occ.pgm"
    img.write_bytes(b"P5\n20 10\n255\n" + bytes([255]) * 200)
    yaml = tmp_path / "occ.yaml"
    yaml.write_text("image: occ.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n")
    return yaml


def test_plan_png_may_not_be_the_occupancy_image(tmp_path):
    occ = write_occupancy(tmp_path)
    before = (tmp_path / "occ.pgm").read_bytes()
    with pytest.raises(lhmp.InvalidArgument,
                       match=f"png = .*occ.pgm'; is also occupancy \\(its image\\): {OVERWRITE}"):
        lhmp.plan(None, str(occ), start=(1, 1), goal=(8, 4), png=str(tmp_path / "occ.pgm"))
    unchanged(tmp_path / "occ.pgm", before)


def test_load_map_refuses_none():
    with pytest.raises(lhmp.InvalidArgument, match="path = None; needs a file name"):
        lhmp.load_map(None)


# --- 2: threads in [0, 1024] everywhere -------------------------------------------------------

@pytest.mark.parametrize("threads", [10**6, -1])
def test_threads_outside_the_cli_rule_are_refused(threads, tmp_path):
    m = lhmp.load_map(str(ATC_CLIFF))
    p = np.zeros((3, 3))
    v = np.ones((3, 2))
    rule = rf"threads = {threads}; must be in \[0, 1024\]"
    with pytest.raises(lhmp.InvalidArgument, match=rule):
        m.log_likelihood(p, v, threads=threads)
    with pytest.raises(lhmp.InvalidArgument, match=rule):
        m.intensity(p, threads=threads)
    with pytest.raises(lhmp.InvalidArgument, match=rule):
        lhmp.eval_nll(m, samples(), threads=threads)
    with pytest.raises(lhmp.InvalidArgument, match=rule):
        lhmp.build_map("cliff", samples(), out=str(tmp_path / "m.lhmp"), threads=threads)
    with pytest.raises(lhmp.InvalidArgument, match=rule):
        lhmp.train_nemo(samples(), config=TINY, threads=threads)


# --- 4, 5, 6: arrays checked as the readers check files ---------------------------------------

@pytest.mark.parametrize("row, col, value, rule", [
    (3, 4, -1.0, r"row 3, column 4 \(speed\) = -1; must be >= 0"),
    (2, 0, np.nan, r"row 2, column 0 \(t\) = nan; must be finite"),
    (1, 2, np.inf, r"row 1, column 2 \(x\) = inf; must be finite"),
    (0, 5, np.nan, r"row 0, column 5 \(heading\) = nan; must be finite"),
    (4, 1, np.nan, r"row 4, column 1 \(person_id\) = nan; must be an integer in the int64 range"),
    (4, 1, 1e30, r"row 4, column 1 \(person_id\) = 1e\+30; must be an integer"),
    (4, 1, 1.5, r"row 4, column 1 \(person_id\) = 1.5; must be an integer"),
    (1, 2, 1e300, r"row 1, column 2 \(x\) = 1e\+300; must be within ±1e9 m"),
    (6, 3, -2e9, r"row 6, column 3 \(y\) = -2e\+09; must be within ±1e9 m"),
    (2, 0, 1351076400975.0, r"row 2, column 0 \(t\) = 1351076400975; must be within ±1e11 s"),
    (3, 4, 1400.0, r"row 3, column 4 \(speed\) = 1400; must be at most 1000 m/s"),
    (0, 5, 1e300, r"row 0, column 5 \(heading\) = 1e\+300; must be within ±1e4 rad"),
])
def test_sample_arrays_are_checked_as_the_readers_check_files(row, col, value, rule, tmp_path):
    a = samples()
    a[row, col] = value
    m = lhmp.load_map(str(ATC_CLIFF))
    with pytest.raises(lhmp.InvalidArgument, match="samples: " + rule):
        lhmp.eval_nll(m, a)
    with pytest.raises(lhmp.InvalidArgument, match="samples: " + rule):
        lhmp.build_map("cliff", a, out=str(tmp_path / "m.lhmp"))
    with pytest.raises(lhmp.InvalidArgument, match="samples: " + rule):
        lhmp.train_nemo(a, config=TINY)


def test_sample_dicts_are_checked_too():
    a = samples()
    cols = dict(zip(["t", "person_id", "x", "y", "speed", "heading"], a.T.copy()))
    cols["speed"][7] = -2.0
    with pytest.raises(lhmp.InvalidArgument, match=r"row 7, column 4 \(speed\) = -2"):
        lhmp.eval_nll(lhmp.load_map(str(ATC_CLIFF)), cols)


def test_headings_are_wrapped_as_the_readers_wrap_them():
    a = samples()
    a[:, 5] = 0.5 + 2 * np.pi * 3
    b = samples()
    m = lhmp.load_map(str(ATC_CLIFF))
    assert np.allclose(lhmp.eval_nll(m, a)["nll"], lhmp.eval_nll(m, b)["nll"])


def test_log_likelihood_refuses_negative_speeds():
    m = lhmp.load_map(str(ATC_CLIFF))
    with pytest.raises(lhmp.InvalidArgument, match=r"velocities: row 1, column 0 \(speed\) = -1; must be >= 0"):
        m.log_likelihood(np.zeros((2, 3)), np.array([[1.0, 0.0], [-1.0, 0.0]]))


def test_eval_nll_refuses_no_samples():
    with pytest.raises(lhmp.InvalidArgument, match="eval-nll: no sample to score"):
        lhmp.eval_nll(lhmp.load_map(str(ATC_CLIFF)), np.zeros((0, 6)))


def track(n=20):
    t = np.arange(n) * 0.4
    return np.column_stack([t, t * 1.0, np.zeros(n), np.ones(n), np.zeros(n)])


@pytest.mark.parametrize("row, col, value, rule", [
    (5, 0, 0.0, r"row 5, column 0 \(t\) = 0; must be greater than the previous row's t"),
    (5, 0, np.nan, r"row 5, column 0 \(t\) = nan; must be finite"),
    (3, 2, np.nan, r"row 3, column 2 \(y\) = nan; must be finite"),
    (2, 3, -1.0, r"row 2, column 3 \(speed\) = -1; must be >= 0"),
    (4, 1, 1e300, r"row 4, column 1 \(x\) = 1e\+300; must be within ±1e9 m"),
    (5, 0, 1e300, r"row 5, column 0 \(t\) = 1e\+300; must be within ±1e11 s"),
    (2, 3, 2e3, r"row 2, column 3 \(speed\) = 2000; must be at most 1000 m/s"),
    (3, 4, -1e5, r"row 3, column 4 \(heading\) = -1e\+05; must be within ±1e4 rad"),
])
def test_trajectory_points_are_checked(row, col, value, rule):
    tr = track()
    tr[row, col] = value
    with pytest.raises(lhmp.InvalidArgument, match=r"trajectories\[1\]\['points'\]: " + rule):
        lhmp.eval_predictor(None, [{"points": track()}, {"person_id": 4, "points": tr}],
                            predictor="cvm", threads=1)
    with pytest.raises(lhmp.InvalidArgument, match="observed: " + rule):
        lhmp.predict(None, tr[:8], predictor="cvm")


def test_reversed_trajectory_times_are_refused():
    with pytest.raises(lhmp.InvalidArgument, match=r"trajectories\[0\]: row 1, column 0 \(t\)"):
        lhmp.eval_predictor(None, [track()[::-1]], predictor="cvm", threads=1)


# --- 7, 8: conversions name the argument ------------------------------------------------------

def test_bad_bounds_and_person_ids_name_the_argument():
    with pytest.raises(TypeError, match=r"bounds = 'abcd'; 4 numbers expected"):
        lhmp.read_recordings(str(TEST_DATA / "atc_small.csv"), bounds="abcd")
    with pytest.raises(TypeError, match=r"trajectories\[0\]\['person_id'\] = 'bob'; an integer"):
        lhmp.eval_predictor(None, [{"person_id": "bob", "points": track()}], predictor="cvm")


def test_numpy_scalars_in_config_dicts():
    cfg = dict(TINY, training=dict(TINY["training"], epochs=np.int64(1),
                                   learning_rate=np.float32(0.01)))
    assert lhmp.train_nemo(samples(), config=cfg).epochs_completed == 1
    with pytest.raises(TypeError, match=r"config: .*object.*is not a number"):
        lhmp.train_nemo(samples(), config={"training": {"epochs": object()}})


# --- a probe of every binding (2026-12-25, afternoon) -------------------------------------------

def test_train_forecaster_out_may_not_be_its_map_or_fold_maps(tmp_path):
    # out = the map's file replaced the map by the model, exit OK (the CLI refused it).
    m = tmp_path / "c.csv"
    shutil.copy(ATC_CLIFF, m)
    before = m.read_bytes()
    for kwargs, name in [({"map": str(m)}, "map"), ({"map": lhmp.load_map(str(m))}, "map"),
                         ({"map": str(ATC_CLIFF), "fold_maps": [str(m), str(ATC_CLIFF)]},
                          r"fold_maps\[0\]")]:
        with pytest.raises(lhmp.InvalidArgument, match=f"out = '.*c.csv'; is also {name}: {OVERWRITE}"):
            lhmp.train_forecaster(str(TEST_DATA / "atc_small.csv"), out=m, epochs=1, **kwargs)
        with pytest.raises(lhmp.InvalidArgument, match=f"checkpoint = .*is also {name}"):
            lhmp.train_forecaster(str(TEST_DATA / "atc_small.csv"), out=tmp_path / "f.lhmpf",
                                  checkpoint=str(m), epochs=1, **kwargs)
    unchanged(m, before)


def test_paths_are_str_or_pathlike_and_anything_else_names_the_argument(tmp_path):
    m = lhmp.load_map(str(ATC_CLIFF))
    obs = np.column_stack([np.arange(4.0), np.arange(4.0), np.zeros(4), np.ones(4), np.zeros(4)])
    for call, name in [(lambda: lhmp.predict(m, obs, config=[1, 2]), "config"),
                       (lambda: lhmp.predict(m, obs, config=5), "config"),
                       (lambda: lhmp.load_forecaster(5), "path"),
                       (lambda: lhmp.read_recordings(b"/tmp/x"), "data"),
                       (lambda: lhmp.read_recordings(5), "data"),
                       (lambda: lhmp.eval_predictor(m, None, predictor="cvm"), "data"),
                       (lambda: lhmp.train_nemo(samples(), config=TINY, out=7), "out")]:
        with pytest.raises(TypeError, match=f"^{name}"):
            call()
    for call in (lambda: lhmp.load_forecaster(None),
                 lambda: lhmp.build_map("cliff", samples(), out=None)):
        with pytest.raises(lhmp.InvalidArgument, match="(path|out) = None; needs a file name"):
            call()
    # pathlib.Path works for outputs too (it was refused as "incompatible function arguments").
    built = lhmp.build_map("cliff", samples(), out=tmp_path / "m.lhmp")
    assert (tmp_path / "m.lhmp").exists() and built.path.endswith("m.lhmp")
    r = lhmp.train_nemo(samples(), config=TINY, out=tmp_path / "n.nemo",
                        checkpoint=tmp_path / "n.ckpt")
    assert (tmp_path / "n.nemo").exists() and (tmp_path / "n.ckpt").exists()
    f = lhmp.train_forecaster(str(TEST_DATA / "atc_small.csv"), kind="mlp", epochs=1,
                              out=tmp_path / "f.lhmpf")
    f.forecaster.save(tmp_path / "g.lhmpf")
    assert (tmp_path / "g.lhmpf").read_bytes() == (tmp_path / "f.lhmpf").read_bytes()
    assert r.map.path.endswith("n.nemo")


def test_missing_inputs_are_file_not_found(tmp_path):
    m = lhmp.load_map(str(ATC_CLIFF))
    obs = np.column_stack([np.arange(4.0), np.arange(4.0), np.zeros(4), np.ones(4), np.zeros(4)])
    for call, name in [(lambda: lhmp.load_forecaster(tmp_path / "none.lhmpf"), "path"),
                       (lambda: lhmp.predict(None, obs, forecaster=str(tmp_path / "none.lhmpf")),
                        "forecaster"),
                       (lambda: lhmp.predict(m, obs, occupancy=str(tmp_path / "none.yaml")),
                        "occupancy")]:
        with pytest.raises(lhmp.FileNotFound, match=f"^{name} = '.*none.*': does not exist"):
            call()
    with pytest.raises(lhmp.IoError, match="is a directory, not a file"):
        lhmp.load_forecaster(tmp_path)


def test_build_map_refuses_a_bad_radius_and_type_before_writing(tmp_path):
    out = tmp_path / "pre.lhmp"
    out.write_text("the user's map\n")
    for radius in (-1.0, 0.0, float("nan")):
        with pytest.raises(lhmp.InvalidArgument, match="radius = .*; must be finite and > 0"):
            lhmp.build_map("cliff", samples(), out=str(out), radius=radius)
    with pytest.raises(lhmp.InvalidArgument, match="type bogus; must be cliff, online-cliff or stef"):
        lhmp.build_map("bogus", samples(), out=str(out))
    assert out.read_text() == "the user's map\n"


def test_train_nemo_resume_needs_a_checkpoint():
    with pytest.raises(lhmp.InvalidArgument, match="resume: needs checkpoint="):
        lhmp.train_nemo(samples(), config=TINY, resume=True)


@pytest.mark.parametrize("col, value, rule", [
    (2, 1e300, r"row 1, column 2 \(t\) = 1e\+300; must be within ±1e11 s"),
    (0, -2e9, r"row 1, column 0 \(x\) = -2e\+09; must be within ±1e9 m"),
    (1, np.nan, r"row 1, column 1 \(y\) = nan; must be finite"),
])
def test_query_points_are_checked_as_the_readers_check_files(col, value, rule):
    m = lhmp.load_map(str(ATC_CLIFF))
    p = np.zeros((3, 3))
    p[1, col] = value
    for call in (lambda: m.query(p), lambda: m.log_likelihood(p, np.ones((3, 2))),
                 lambda: m.sample(p), lambda: m.intensity(p)):
        with pytest.raises(lhmp.InvalidArgument, match="points: " + rule):
            call()


@pytest.mark.parametrize("call", [
    "lhmp.train_nemo(samples, config=TINY, epochs=1000000)",
    "lhmp.train_forecaster(DATA, kind='mlp', epochs=1000000, threads=1)",
])
def test_ctrl_c_stops_a_training(call, tmp_path):
    # Ctrl-C was held until the training ended (1000 epochs ran on, then KeyboardInterrupt).
    import os
    import signal
    import subprocess
    import sys
    import time
    script = tmp_path / "train.py"
    script.write_text(
        "import sys, numpy as np, lhmp\n"
        f"TINY = {TINY!r}\n"
        f"DATA = {str(TEST_DATA / 'atc_small.csv')!r}\n"
        "rng = np.random.default_rng(0)\n"
        "samples = np.zeros((400, 6)); samples[:, 0] = np.arange(400) * 0.1\n"
        "samples[:, 1] = np.arange(400) % 3; samples[:, 2:4] = rng.uniform(0, 10, (400, 2))\n"
        "samples[:, 4] = 1.0; samples[:, 5] = 0.5\n"
        "print('started', flush=True)\n"
        f"{call}\n")
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, env=os.environ.copy(), text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.0)  # into the epochs
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=60)  # a million epochs take far longer
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("Ctrl-C did not stop " + call)
    assert p.returncode != 0
    assert "KeyboardInterrupt" in err, err


def test_a_config_dict_nested_too_deeply_is_an_lhmp_error():
    deep = {}
    d = deep
    for _ in range(3000):
        d["a"] = {}
        d = d["a"]
    with pytest.raises(lhmp.InvalidArgument, match="nested too deeply"):
        lhmp.train_nemo(samples(), config=deep)
