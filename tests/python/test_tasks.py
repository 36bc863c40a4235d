"""Training, building, prediction and planning from Python."""

import json
import math
import os

import numpy as np
import pytest

import lhmp
from conftest import ATC_CLIFF, ATC_TEST, ATC_TRAIN, SOURCE, cli_error

# A small NeMo (seconds to train on the 10 833 shipped ATC training rows, 2 threads).
TINY_NEMO = {
    "network": {"grid_height": 8, "grid_width": 8, "grid_features": 8, "spatial_hidden": 32,
                "spatial_out": 16, "siren_hidden": 16, "components": 2},
    "normalization": {"bounds": [-60, 80, -40, 20], "time_mode": "static"},
    "training": {"epochs": 4, "batch_size": 256, "learning_rate": 0.01, "seed": 3,
                 "threads": 2},
}


def test_train_from_arrays_lowers_the_nll(tmp_path):
    if not ATC_TRAIN.exists():
        pytest.skip(f"{ATC_TRAIN} is missing")
    train = lhmp.read_recordings(str(ATC_TRAIN))["samples"]
    test = lhmp.read_recordings(str(ATC_TEST))["samples"]
    array = np.column_stack([train["t"], train["person_id"], train["x"], train["y"],
                             train["speed"], train["heading"]])
    one = lhmp.train_nemo(array, config=dict(TINY_NEMO, training=dict(TINY_NEMO["training"], epochs=1)))
    four = lhmp.train_nemo(array, config=TINY_NEMO, out=str(tmp_path / "tiny.nemo"))
    assert four.status == "completed" and four.epochs_completed == 4 and len(four.history) == 4
    assert four.map.kind == "nemo"
    nll_one = lhmp.eval_nll(one.map, test)["nll_mean"]
    nll_four = lhmp.eval_nll(four.map, test)["nll_mean"]
    assert nll_four < nll_one
    # The model written reads back as the same map.
    back = lhmp.load_map(str(tmp_path / "tiny.nemo"))
    p, v = lhmp.columns(test)
    np.testing.assert_array_equal(back.log_likelihood(p, v), four.map.log_likelihood(p, v))


def test_an_ensemble_is_the_mean_density_of_its_members(tmp_path):
    if not ATC_TRAIN.exists():
        pytest.skip(f"{ATC_TRAIN} is missing")
    train = lhmp.read_recordings(str(ATC_TRAIN))["samples"]
    test = lhmp.read_recordings(str(ATC_TEST))["samples"]
    one_epoch = dict(TINY_NEMO["training"], epochs=1)
    ens = lhmp.train_nemo(train, config=dict(TINY_NEMO, training=dict(one_epoch, ensemble_members=2)),
                          out=str(tmp_path / "ens.nemo"))
    members = [lhmp.train_nemo(train, config=dict(TINY_NEMO, training=dict(one_epoch, seed=seed)))
               for seed in (one_epoch.get("seed", 42), one_epoch.get("seed", 42) + 1)]
    p, v = lhmp.columns(test)
    mean = np.log(sum(np.exp(m.map.log_likelihood(p, v)) for m in members) / 2)
    np.testing.assert_allclose(ens.map.log_likelihood(p, v), mean, atol=1e-6)
    back = lhmp.load_map(str(tmp_path / "ens.nemo"))
    np.testing.assert_array_equal(back.log_likelihood(p, v), ens.map.log_likelihood(p, v))


def test_bad_config_gives_the_cli_message(cli, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("network:\n  dropout: 1\n")
    r = cli("train", "--config", bad, "--data", ATC_TEST, "--out", tmp_path / "m.nemo",
            check=False)
    with pytest.raises(lhmp.InvalidArgument) as e:
        lhmp.train_nemo(str(ATC_TEST), config=str(bad))
    assert str(e.value) == cli_error(r)
    with pytest.raises(lhmp.ParseError, match="unknown key 'training.dropout'"):
        lhmp.train_nemo(str(ATC_TEST), config={"training": {"dropout": 0.5}})


def test_build_map_writes_what_lhmp_build_writes(cli, tmp_path):
    cli("build", "--type", "cliff", "--data", ATC_TEST, "--out", tmp_path / "cli.lhmp")
    m = lhmp.build_map("cliff", str(ATC_TEST), out=str(tmp_path / "py.lhmp"), threads=2)
    assert m.kind == "discrete"
    assert (tmp_path / "py.lhmp").read_bytes() == (tmp_path / "cli.lhmp").read_bytes()


def _straight_walker(n=5, speed=1.2, heading=0.0):
    t = np.arange(n, dtype=float)
    x = speed * math.cos(heading) * t
    y = speed * math.sin(heading) * t
    return np.column_stack([t, x, y, np.full(n, speed), np.full(n, heading)])


def test_predict_constant_velocity_is_exact():
    track = _straight_walker(heading=0.5)
    cfg = {"predictor": {"dt_s": 1.0, "horizon_s": 10.0},
           "evaluation": {"horizons_s": [10.0]}}
    p = lhmp.predict(None, track, config=cfg, predictor="cvm")
    assert p["rollouts"].shape == (1, 10, 2)
    k = np.arange(1, 11)
    expect = np.column_stack([track[-1, 1] + 1.2 * math.cos(0.5) * k,
                              track[-1, 2] + 1.2 * math.sin(0.5) * k])
    np.testing.assert_allclose(p["rollouts"][0], expect, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p["point"], expect, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(p["times"], track[-1, 0] + k)


def _turning_walker():
    """East at 1.0 m/s for 3 s, then north at 1.4 m/s: the observed window's first points head
    east, its last ones north, so a wide and a narrow start-velocity window differ."""
    rows, x, y = [], 0.0, 0.0
    for k in range(15):
        heading, speed = (0.0, 1.0) if k < 3 else (math.pi / 2, 1.4)
        rows.append([float(k), x, y, speed, heading])
        x += speed * math.cos(heading)
        y += speed * math.sin(heading)
    return np.array(rows)


def test_predict_cvm_uses_the_cvm_window_as_lhmp_predict_does(cli, tmp_path):
    # cvm.velocity_sigma_steps (3) replaces predictor.velocity_sigma_steps (0.3) for the constant
    # velocity predictor in lhmp predict; Python's predict must take the same start velocity.
    walker = _turning_walker()
    rec = tmp_path / "walker.csv"
    rec.write_text("".join(f"{t:.3f},7,{x:.6f},{y:.6f},{sp:.6f},{h:.6f}\n"
                           for t, x, y, sp, h in walker))
    track = np.loadtxt(rec, delimiter=",")[:, [0, 2, 3, 4, 5]]  # the values the CLI reads
    cfg = {"predictor": {"dt_s": 1.0, "horizon_s": 10.0, "velocity_sigma_steps": 0.3},
           "cvm": {"velocity_sigma_steps": 3.0},
           "evaluation": {"observe_points": 4, "horizons_s": [10.0]}}
    yaml = tmp_path / "cvm.yaml"
    yaml.write_text("predictor:\n  dt_s: 1.0\n  horizon_s: 10.0\n  velocity_sigma_steps: 0.3\n"
                    "cvm:\n  velocity_sigma_steps: 3.0\n"
                    "evaluation:\n  observe_points: 4\n  horizons_s: [10.0]\n")
    cli("predict", "--predictor", "cvm", "--data", rec, "--config", yaml, "--json",
        tmp_path / "p.json", "--csv", tmp_path / "p.csv", "--threads", "1")
    rows = np.genfromtxt(tmp_path / "p.csv", delimiter=",", names=True)
    rows = rows[rows["rollout"] == 0]
    assert len(rows) == 10
    got = lhmp.predict(None, track[:4], config=cfg, predictor="cvm")
    np.testing.assert_allclose(got["rollouts"][0], np.column_stack([rows["x_m"], rows["y_m"]]),
                               rtol=0, atol=1e-9)
    # The two windows give distinct predictions here, so the predictor's window would fail the
    # comparison above: cvm.velocity_sigma_steps = 0 falls back to predictor.velocity_sigma_steps.
    narrow = lhmp.predict(None, track[:4], config=dict(cfg, cvm={"velocity_sigma_steps": 0.0}),
                          predictor="cvm")
    assert np.abs(narrow["rollouts"][0] - got["rollouts"][0]).max() > 1.0
    assert abs(narrow["start"]["heading"] - got["start"]["heading"]) > 0.1


def _walker_with_wrong_columns(n=12):
    """East at 1.2 m/s by its positions, while its speed and heading columns say 0.3 m/s north:
    a start velocity from the columns and one from the displacements differ by far."""
    return np.array([[float(k), 1.2 * k, 0.0, 0.3, math.pi / 2] for k in range(n)])


def test_predict_takes_the_configs_start_velocity_as_lhmp_predict_does(cli, tmp_path):
    # predictor.start_velocity / cvm.start_velocity (docs/predictor.md) choose the columns or the
    # observed displacements; Python's predict must start where lhmp predict starts.
    walker = _walker_with_wrong_columns()
    rec = tmp_path / "walker.csv"
    rec.write_text("".join(f"{t:.3f},7,{x:.6f},{y:.6f},{sp:.6f},{h:.6f}\n"
                           for t, x, y, sp, h in walker))
    track = np.loadtxt(rec, delimiter=",")[:, [0, 2, 3, 4, 5]]
    base = {"predictor": {"dt_s": 1.0, "horizon_s": 6.0, "velocity_sigma_steps": 0.3},
            "evaluation": {"observe_points": 4, "horizons_s": [6.0]}}
    starts = {}
    for sv in ("columns", "displacements"):
        yaml = tmp_path / f"{sv}.yaml"
        yaml.write_text("predictor:\n  dt_s: 1.0\n  horizon_s: 6.0\n  velocity_sigma_steps: 0.3\n"
                        f"  start_velocity: {sv}\n"
                        "evaluation:\n  observe_points: 4\n  horizons_s: [6.0]\n")
        cli("predict", "--predictor", "cvm", "--data", rec, "--config", yaml, "--json",
            tmp_path / f"{sv}.json", "--csv", tmp_path / f"{sv}.csv", "--threads", "1")
        rows = np.genfromtxt(tmp_path / f"{sv}.csv", delimiter=",", names=True)
        rows = rows[(rows["rollout"] == 0) & (rows["trajectory_index"] == 0)]
        cfg = json.loads(json.dumps(base))
        cfg["predictor"]["start_velocity"] = sv
        got = lhmp.predict(None, track[:4], config=cfg, predictor="cvm")
        np.testing.assert_allclose(got["rollouts"][0], np.column_stack([rows["x_m"], rows["y_m"]]),
                                   rtol=0, atol=1e-9)
        starts[sv] = got["start"]
        # eval_predictor reads the same key from the config file
        ref = json.loads((tmp_path / f"{sv}.json").read_text())["horizons"][0]
        ev = lhmp.eval_predictor(None, str(rec), config=str(yaml), predictor="cvm", threads=1)
        assert ev["horizons"][0]["ade_mean"] == ref["ade_mean"]
    assert abs(starts["columns"]["speed"] - 0.3) < 1e-9
    assert abs(starts["displacements"]["speed"] - 1.2) < 1e-9
    assert abs(starts["displacements"]["heading"]) < 1e-9
    # cvm.start_velocity overrides the predictor's for the constant velocity only.
    cfg = json.loads(json.dumps(base))
    cfg["predictor"]["start_velocity"] = "columns"
    cfg["cvm"] = {"start_velocity": "displacements"}
    assert abs(lhmp.predict(None, track[:4], config=cfg, predictor="cvm")["start"]["speed"]
               - 1.2) < 1e-9
    m = lhmp.load_map(str(ATC_CLIFF))
    assert abs(lhmp.predict(m, track[:4], config=cfg)["start"]["speed"] - 0.3) < 1e-9


def test_predict_on_a_map_gives_k_rollouts():
    m = lhmp.load_map(str(ATC_CLIFF))
    track = np.column_stack([np.arange(4.0), -20 + np.arange(4.0), np.zeros(4), np.ones(4),
                             np.zeros(4)])
    p = lhmp.predict(m, track, config={"predictor": {"num_rollouts": 7}}, seed=5)
    assert p["rollouts"].shape[0] == 7 and p["rollouts"].shape[2] == 2
    again = lhmp.predict(m, track, config={"predictor": {"num_rollouts": 7}}, seed=5)
    np.testing.assert_array_equal(p["rollouts"], again["rollouts"])
    assert 0 <= p["most_likely"] < 7


def test_predict_point_shrinks_toward_constant_velocity():
    # The same seed gives the same rollouts; with evaluation.cvm_blend_time_s = tau the point at
    # time t is w c(t) + (1 - w) p(t), w = exp(-t / tau), c the start's constant-velocity line.
    m = lhmp.load_map(str(ATC_CLIFF))
    track = np.column_stack([np.arange(4.0), -20 + np.arange(4.0), np.zeros(4), np.ones(4),
                             np.zeros(4)])
    base = {"predictor": {"num_rollouts": 7}, "evaluation": {"point_prediction": "geometric_median"}}
    p = lhmp.predict(m, track, config=base, seed=5)
    shrunk = json.loads(json.dumps(base))
    shrunk["evaluation"]["cvm_blend_time_s"] = 4.0
    q = lhmp.predict(m, track, config=shrunk, seed=5)
    np.testing.assert_array_equal(p["rollouts"], q["rollouts"])
    t = p["times"] - p["start"]["t"]
    sp, hd = p["start"]["speed"], p["start"]["heading"]
    c = np.column_stack([p["start"]["x"] + sp * math.cos(hd) * t,
                         p["start"]["y"] + sp * math.sin(hd) * t])
    w = np.exp(-t / 4.0)[:, None]
    np.testing.assert_allclose(q["point"], w * c + (1 - w) * p["point"], rtol=0, atol=1e-9)
    assert np.abs(q["point"] - p["point"]).max() > 1e-3  # the shrinkage did something


def test_eval_predictor_equals_lhmp_predict(cli, tmp_path):
    cfg = tmp_path / "p.yaml"
    cfg.write_text("predictor:\n  horizon_s: 20\n  num_rollouts: 3\n"
                   "evaluation:\n  horizons_s: [10, 20]\n")
    cli("predict", "--map", ATC_CLIFF, "--data", ATC_TEST, "--config", cfg, "--json",
        tmp_path / "p.json", "--threads", "2")
    ref = json.loads((tmp_path / "p.json").read_text())
    got = lhmp.eval_predictor(lhmp.load_map(str(ATC_CLIFF)), str(ATC_TEST), config=str(cfg),
                              threads=2)
    assert len(got["horizons"]) == 2
    for a, b in zip(got["horizons"], ref["horizons"]):
        for key in ("n", "ade_mean", "fde_mean", "ade_min_k", "fde_min_k"):
            assert a[key] == b[key], key


def test_group_start_uses_everyone_in_the_files_as_lhmp_predict_does(cli, tmp_path):
    # Predict the test persons (id % 10 == 0) of the shipped hour; their neighbours are everyone
    # in both files.
    if not ATC_TRAIN.exists():
        pytest.skip(f"{ATC_TRAIN} is missing")
    cfg = tmp_path / "g.yaml"
    cfg.write_text("predictor:\n  horizon_s: 20\n  num_rollouts: 3\n  group_radius_m: 2.0\n"
                   "evaluation:\n  horizons_s: [10, 20]\n")
    cli("predict", "--map", ATC_CLIFF, "--data", ATC_TEST, ATC_TRAIN, "--persons", "test",
        "--config", cfg, "--json", tmp_path / "g.json", "--threads", "2")
    ref = json.loads((tmp_path / "g.json").read_text())
    m = lhmp.load_map(str(ATC_CLIFF))
    files = [str(ATC_TEST), str(ATC_TRAIN)]
    got = lhmp.eval_predictor(m, files, config=str(cfg), threads=2, persons="test")
    assert got["group_starts"] == ref["group_starts"] > 0
    for a, b in zip(got["horizons"], ref["horizons"]):
        assert a["ade_mean"] == b["ade_mean"]
    cfg.write_text(cfg.read_text().replace("group_radius_m: 2.0", "group_radius_m: 0.0"))
    off = lhmp.eval_predictor(m, files, config=str(cfg), threads=2, persons="test")
    assert off["group_starts"] == 0
    assert off["horizons"][0]["ade_mean"] != got["horizons"][0]["ade_mean"]


def test_context_data_adds_neighbours_only(cli, tmp_path):
    # The shipped hour's test file alone has no two people walking together; with the training
    # file as context the same test persons (and only they) are predicted, and some starts find
    # company.
    if not ATC_TRAIN.exists():
        pytest.skip(f"{ATC_TRAIN} is missing")
    cfg = tmp_path / "g.yaml"
    cfg.write_text("predictor:\n  horizon_s: 10\n  num_rollouts: 2\n  group_radius_m: 1.5\n"
                   "evaluation:\n  horizons_s: [10]\n")
    runs = {}
    for name, extra in (("alone", []), ("context", ["--context-data", ATC_TRAIN])):
        cli("predict", "--map", ATC_CLIFF, "--data", ATC_TEST, *extra, "--config", cfg, "--json",
            tmp_path / f"{name}.json", "--threads", "2")
        runs[name] = json.loads((tmp_path / f"{name}.json").read_text())
    assert runs["alone"]["group_starts"] == 0 < runs["context"]["group_starts"]
    assert runs["alone"]["evaluated"] == runs["context"]["evaluated"]
    off = tmp_path / "off.yaml"
    off.write_text(cfg.read_text().replace("group_radius_m: 1.5", "group_radius_m: 0"))
    r = cli("predict", "--map", ATC_CLIFF, "--data", ATC_TEST, "--context-data", ATC_TRAIN,
            "--config", off, "--json", tmp_path / "x.json", check=False)
    assert "--context-data is only read by the group start velocity" in cli_error(r)


def test_plan_returns_a_collision_free_path(tmp_path):
    # 20 m × 10 m at 0.1 m/px, a wall across x = 10 m with a 2 m gap at y in [7, 9] m.
    res, h, w = 0.1, 100, 200
    img = np.full((h, w), 255, dtype=np.uint8)
    img[:, 98:102] = 0
    rows_gap = slice(h - 90, h - 70)  # y in [7, 9] m: rows counted from the top
    img[rows_gap, 98:102] = 255
    cfg = tmp_path / "plan.yaml"
    cfg.write_text("state_space: r2\ncollision_resolution_m: 0.05\n")
    out = lhmp.plan(None, img, start=(2, 2), goal=(18, 2), config=str(cfg), w_c=0.0,
                    iterations=1500, resolution=res, origin=(0, 0), threads=1)
    assert out["solved"] and out["all_states_free"]
    path = out["path"]
    assert np.allclose(path[0, :2], (2, 2)) and np.allclose(path[-1, :2], (18, 2), atol=1e-6)
    # Independent check on the image: every state lies on a free pixel, and the path crosses the
    # wall through the gap.
    cols = np.floor(path[:, 0] / res).astype(int)
    rows = h - 1 - np.floor(path[:, 1] / res).astype(int)
    assert np.all(img[rows, cols] == 255)
    crossing = path[np.abs(path[:, 0] - 10) < 0.2]
    assert len(crossing) and np.all((crossing[:, 1] > 7) & (crossing[:, 1] < 9))
    assert out["length_m"] > 16


def test_plan_refuses_a_start_in_a_wall():
    img = np.full((50, 50), 255, dtype=np.uint8)
    img[:, 20:30] = 0
    with pytest.raises(lhmp.InvalidArgument):
        lhmp.plan(None, img, start=(2.5, 1), goal=(4.5, 1), w_c=0.0, resolution=0.1)


def test_plan_with_people_matches_the_cli(tmp_path, cli):
    # Issue #36: the same people, prediction and planner from Python as from `lhmp plan --people`.
    occ = SOURCE / "configs" / "atc" / "map.yaml"
    data_dir = os.environ.get("LHMP_DATA_DIR", str(SOURCE / "data"))
    if not (ATC_TEST.exists() and ATC_CLIFF.exists()
            and os.path.exists(os.path.join(data_dir, "atc", "maps", "atc-occu-black.png"))):
        pytest.skip("ATC test file, CLiFF-map or occupancy image missing")
    cfg, pred = SOURCE / "configs" / "atc" / "plan.yaml", SOURCE / "configs" / "atc" / "lhmp.yaml"
    m = lhmp.load_map(str(ATC_CLIFF), format="cliff-matlab-csv")
    t = 1351076880  # 20:08 JST: two of the shipped 20:00 test persons are present
    start, goal = (-4.0, -11.0, 0.0), (24.0, -14.0, 0.0)
    out = lhmp.plan(m, str(occ), start=start, goal=goal, time=t, config=str(cfg),
                    people=[str(ATC_TEST)], predictor_config=str(pred), threads=1)
    cli("plan", "--map", ATC_CLIFF, "--map-format", "cliff-matlab-csv", "--occupancy", occ,
        "--config", cfg, "--start", *start, "--goal", *goal, "--time", t, "--people", ATC_TEST,
        "--predictor-config", pred, "--threads", 1, "--json", tmp_path / "p.json")
    j = json.loads((tmp_path / "p.json").read_text())
    assert out["solved"] and j["solved"]
    assert out["people_present"] == j["people"]["person_ids"]
    assert len(out["people_present"]) > 0
    assert out["length_m"] == pytest.approx(j["length_m"], abs=1e-9)
    assert out["people_cost"] == pytest.approx(j["people_cost"], abs=1e-9)
    assert out["total_cost"] == pytest.approx(j["total_cost"], abs=1e-9)
    # Nobody present (an hour before the file starts): exactly the flow-only plan.
    early = lhmp.plan(m, str(occ), start=start, goal=goal, time=t - 3 * 3600, config=str(cfg),
                      people=[str(ATC_TEST)], predictor_config=str(pred), threads=1)
    plain = lhmp.plan(m, str(occ), start=start, goal=goal, time=t - 3 * 3600, config=str(cfg),
                      threads=1)
    assert early["people_present"] == []
    assert np.array_equal(early["path"], plain["path"])
    assert early["total_cost"] == plain["total_cost"]
