"""The learned forecasters from Python (lhmp.train_forecaster, lhmp.load_forecaster, forecaster=
in lhmp.predict and lhmp.eval_predictor) against `lhmp train-forecaster` and `lhmp predict
--predictor forecaster` of the same build (docs/python.md, docs/forecaster.md)."""

import csv
import io
import json

import numpy as np
import pytest

import lhmp
from conftest import ATC_CLIFF, ATC_TEST, ATC_TRAIN, SOURCE, cli_error

ATC_CONFIG = SOURCE / "configs" / "atc" / "lhmp.yaml"
FORECASTER_CONFIG = SOURCE / "configs" / "atc" / "forecaster.yaml"
BOUNDS = (-60, 80, -40, 20)
SETTINGS = ["--config", ATC_CONFIG, "--scale-bounds", *BOUNDS, "--epochs", 2, "--threads", 2,
            "--seed", 5]
PY_SETTINGS = dict(config=str(ATC_CONFIG), scale_bounds=BOUNDS, epochs=2, threads=2, seed=5)


def _need_data():
    for f in (ATC_TRAIN, ATC_TEST, ATC_CLIFF):
        if not f.exists():
            pytest.skip(f"{f} is missing")


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """A tiny MLP and a tiny CLiFF-map mixture (2 epochs), each trained once in Python and once by
    the CLI with the same settings."""
    _need_data()
    d = tmp_path_factory.mktemp("forecaster")
    cliff = lhmp.load_map(str(ATC_CLIFF))
    py_mlp = lhmp.train_forecaster(str(ATC_TRAIN), kind="mlp", out=str(d / "py_mlp.lhmpf"),
                                   **PY_SETTINGS)
    py_mix = lhmp.train_forecaster(str(ATC_TRAIN), map=cliff, out=str(d / "py_mix.lhmpf"),
                                   **PY_SETTINGS)
    return dict(dir=d, cliff=cliff, py_mlp=py_mlp, py_mix=py_mix)


def test_python_trains_the_cli_model(models, cli):
    d = models["dir"]
    cli("train-forecaster", "--kind", "mlp", "--data", ATC_TRAIN, *SETTINGS, "--out", d / "cli_mlp.lhmpf")
    cli("train-forecaster", "--data", ATC_TRAIN, "--map", ATC_CLIFF, *SETTINGS, "--out",
        d / "cli_mix.lhmpf")
    for name in ("mlp", "mix"):
        assert (d / f"py_{name}.lhmpf").read_bytes() == (d / f"cli_{name}.lhmpf").read_bytes(), name
        assert (d / f"py_{name}.lhmpf.ckpt").exists()  # OUT.ckpt, as the CLI's
    # Without the mode anchors (the earlier initialisation): the CLI's --no-mode-anchors bytes,
    # and another model than the anchored one.
    lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"], config=str(ATC_CONFIG),
                          scale_bounds=BOUNDS, epochs=2, threads=2, seed=5, mode_anchors=False,
                          out=str(d / "py_mix_plain.lhmpf"))
    cli("train-forecaster", "--data", ATC_TRAIN, "--map", ATC_CLIFF, *SETTINGS, "--no-mode-anchors",
        "--out", d / "cli_mix_plain.lhmpf")
    plain = (d / "py_mix_plain.lhmpf").read_bytes()
    assert plain == (d / "cli_mix_plain.lhmpf").read_bytes()
    assert plain != (d / "py_mix.lhmpf").read_bytes()
    # Laplace modes (density='laplace', CLI --density laplace): the same bytes, the header says so,
    # and another model than the Gaussian one. A gaussian model's file has no density field.
    lap = lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"], config=str(ATC_CONFIG),
                                scale_bounds=BOUNDS, epochs=2, threads=2, seed=5, density="laplace",
                                out=str(d / "py_mix_laplace.lhmpf"))
    cli("train-forecaster", "--data", ATC_TRAIN, "--map", ATC_CLIFF, *SETTINGS, "--density", "laplace",
        "--out", d / "cli_mix_laplace.lhmpf")
    laplace = (d / "py_mix_laplace.lhmpf").read_bytes()
    assert laplace == (d / "cli_mix_laplace.lhmpf").read_bytes()
    assert laplace != (d / "py_mix.lhmpf").read_bytes()
    assert lap.forecaster.header["density"] == "laplace"
    assert b'"density"' in laplace and b'"density"' not in (d / "py_mix.lhmpf").read_bytes()
    assert models["py_mix"].forecaster.header["density"] == "gaussian"
    # Correlated modes (density='correlated', CLI --density correlated): the same bytes, the header
    # says so, H · K more outputs (the loadings) than the Gaussian model.
    cor = lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"], config=str(ATC_CONFIG),
                                scale_bounds=BOUNDS, epochs=2, threads=2, seed=5,
                                density="correlated", out=str(d / "py_mix_correlated.lhmpf"))
    cli("train-forecaster", "--data", ATC_TRAIN, "--map", ATC_CLIFF, *SETTINGS, "--density",
        "correlated", "--out", d / "cli_mix_correlated.lhmpf")
    correlated = (d / "py_mix_correlated.lhmpf").read_bytes()
    assert correlated == (d / "cli_mix_correlated.lhmpf").read_bytes()
    assert cor.forecaster.header["density"] == "correlated"
    gh = models["py_mix"].forecaster.header
    assert cor.forecaster.header["widths"][-1] == (gh["widths"][-1]
                                                   + gh["modes"] * gh["horizon_steps"])
    assert "density=correlated" in repr(cor.forecaster)
    # The flow-following map path (map_path='flow', CLI --map-path flow): the same bytes, the
    # header says so, 2 more inputs per map time; a cv model's file has no map_path field.
    flow = lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"], config=str(ATC_CONFIG),
                                 scale_bounds=BOUNDS, epochs=2, threads=2, seed=5, map_path="flow",
                                 out=str(d / "py_mix_flow.lhmpf"))
    cli("train-forecaster", "--data", ATC_TRAIN, "--map", ATC_CLIFF, *SETTINGS, "--map-path", "flow",
        "--out", d / "cli_mix_flow.lhmpf")
    flow_bytes = (d / "py_mix_flow.lhmpf").read_bytes()
    assert flow_bytes == (d / "cli_mix_flow.lhmpf").read_bytes()
    assert b'"map_path":"flow"' in flow_bytes
    assert b'"map_path"' not in (d / "py_mix.lhmpf").read_bytes()
    assert flow.forecaster.header["map_path"] == "flow"
    assert models["py_mix"].forecaster.header["map_path"] == "cv"
    gh = models["py_mix"].forecaster.header
    assert flow.forecaster.header["widths"][0] == gh["widths"][0] + 2 * len(gh["map_times_s"])
    assert "map_path=flow" in repr(flow.forecaster)
    # map_path='cv' is the default's model.
    lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"], config=str(ATC_CONFIG),
                          scale_bounds=BOUNDS, epochs=2, threads=2, seed=5, map_path="cv",
                          out=str(d / "py_mix_cv.lhmpf"))
    assert (d / "py_mix_cv.lhmpf").read_bytes() == (d / "py_mix.lhmpf").read_bytes()
    # The heading frame (frame='heading', CLI --frame heading): the same bytes, the header says
    # so; frame='world' is the default's model, whose file has no frame field.
    head = lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"], config=str(ATC_CONFIG),
                                 scale_bounds=BOUNDS, epochs=2, threads=2, seed=5,
                                 frame="heading", out=str(d / "py_mix_heading.lhmpf"))
    cli("train-forecaster", "--data", ATC_TRAIN, "--map", ATC_CLIFF, *SETTINGS, "--frame",
        "heading", "--out", d / "cli_mix_heading.lhmpf")
    heading_bytes = (d / "py_mix_heading.lhmpf").read_bytes()
    assert heading_bytes == (d / "cli_mix_heading.lhmpf").read_bytes()
    assert b'"frame":"heading"' in heading_bytes
    assert head.forecaster.header["frame"] == "heading"
    assert "frame=heading" in repr(head.forecaster)
    lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"], config=str(ATC_CONFIG),
                          scale_bounds=BOUNDS, epochs=2, threads=2, seed=5, frame="world",
                          out=str(d / "py_mix_world.lhmpf"))
    assert (d / "py_mix_world.lhmpf").read_bytes() == (d / "py_mix.lhmpf").read_bytes()
    assert b'"frame"' not in (d / "py_mix.lhmpf").read_bytes()
    # min_steps (CLI --min-steps): more epochs where `epochs` give fewer optimiser steps (this
    # file has at most 8 mini-batches an epoch, so 50 steps take at least 7 epochs); the same
    # bytes as the CLI's and as training that many epochs, one history entry per epoch run.
    steps = lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"], config=str(ATC_CONFIG),
                                  scale_bounds=BOUNDS, epochs=1, threads=2, seed=5, min_steps=50,
                                  out=str(d / "py_mix_steps.lhmpf"))
    assert len(steps.history) >= 7
    cli("train-forecaster", "--data", ATC_TRAIN, "--map", ATC_CLIFF, "--config", ATC_CONFIG,
        "--scale-bounds", *BOUNDS, "--epochs", 1, "--threads", 2, "--seed", 5, "--min-steps", 50,
        "--out", d / "cli_mix_steps.lhmpf")
    assert (d / "py_mix_steps.lhmpf").read_bytes() == (d / "cli_mix_steps.lhmpf").read_bytes()
    lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"], config=str(ATC_CONFIG),
                          scale_bounds=BOUNDS, epochs=len(steps.history), threads=2, seed=5,
                          out=str(d / "py_mix_epochs.lhmpf"))
    assert (d / "py_mix_epochs.lhmpf").read_bytes() == (d / "py_mix_steps.lhmpf").read_bytes()
    # lr_schedule / hidden_layers, weight_decay, point_head_weight (their CLI flags): the CLI's
    # bytes, and a model of their own.
    for name, kwargs, flags in (
            ("cos", dict(lr_schedule="cosine", hidden_layers=3),
             ["--lr-schedule", "cosine", "--hidden-layers", 3]),
            ("wd", dict(weight_decay=0.1), ["--weight-decay", 0.1]),
            ("phw", dict(point_head_weight=3), ["--point-head-weight", 3]),
            ("cvt", dict(target="cv"), ["--target", "cv"]),
            ("nopos", dict(position="none"), ["--position", "none"])):
        lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"],
                              out=str(d / f"py_mix_{name}.lhmpf"), **PY_SETTINGS, **kwargs)
        cli("train-forecaster", "--data", ATC_TRAIN, "--map", ATC_CLIFF, *SETTINGS, *flags,
            "--out", d / f"cli_mix_{name}.lhmpf")
        got = (d / f"py_mix_{name}.lhmpf").read_bytes()
        assert got == (d / f"cli_mix_{name}.lhmpf").read_bytes(), name
        assert got != (d / "py_mix.lhmpf").read_bytes(), name
    # Refusals of the training options, each with its own argument's name and rule.
    for kwargs, message in (
            (dict(kind="mlp", point_head_weight=3), r"^point_head_weight: the model has no point"),
            (dict(map=models["cliff"], weight_decay=-1), r"^weight_decay = -1"),
            (dict(map=models["cliff"], lr_schedule="step"),
             r"^lr_schedule = 'step'; must be one of: constant, cosine$"),
            (dict(map=models["cliff"], hidden_layers=17), r"^hidden_layers = 17"),
            (dict(kind="mlp", target="ego"), r"^target = 'ego'; must be one of: last, cv$"),
            (dict(kind="mlp", position="here"),
             r"^position = 'here'; must be one of: absolute, none$"),
            (dict(map=models["cliff"], min_steps=-1), r"^min_steps = -1"),
            (dict(map=models["cliff"], frame="ego"),
             r"^frame = 'ego'; must be one of: world, heading$")):
        with pytest.raises(lhmp.InvalidArgument, match=message):
            lhmp.train_forecaster(str(ATC_TRAIN), config=str(ATC_CONFIG), scale_bounds=BOUNDS,
                                  epochs=1, threads=2, **kwargs)
    assert lhmp.load_forecaster(str(d / "py_mix_cvt.lhmpf")).header["target"] == "cv"
    assert lhmp.load_forecaster(str(d / "py_mix.lhmpf")).header["target"] == "last"
    assert lhmp.load_forecaster(str(d / "py_mix_nopos.lhmpf")).header["position"] == "none"
    assert lhmp.load_forecaster(str(d / "py_mix.lhmpf")).header["position"] == "absolute"
    # The point head is the mixture's default; point_head=False is the CLI's --no-point-head.
    assert models["py_mix"].forecaster.header["point_head"] is True
    lhmp.train_forecaster(str(ATC_TRAIN), map=models["cliff"], config=str(ATC_CONFIG),
                          scale_bounds=BOUNDS, epochs=2, threads=2, seed=5, point_head=False,
                          out=str(d / "py_mix_nohead.lhmpf"))
    cli("train-forecaster", "--data", ATC_TRAIN, "--map", ATC_CLIFF, *SETTINGS, "--no-point-head",
        "--out", d / "cli_mix_nohead.lhmpf")
    nohead = (d / "py_mix_nohead.lhmpf").read_bytes()
    assert nohead == (d / "cli_mix_nohead.lhmpf").read_bytes()
    assert b'"point_head"' not in nohead and b'"point_head":true' in (d / "py_mix.lhmpf").read_bytes()
    r = models["py_mix"]
    assert [e["epoch"] for e in r.history] == [1, 2]
    assert all(np.isfinite(e["loss"]) for e in r.history)
    assert r.derived == []  # config and scale_bounds given: nothing derived


def test_a_forecaster_says_what_it_is(models):
    mlp = lhmp.load_forecaster(str(models["dir"] / "py_mlp.lhmpf"))
    mix = models["py_mix"].forecaster
    assert (mlp.kind, mlp.dt, mlp.observe_points, mlp.horizon_steps, mlp.horizon) == ("mlp", 1.0, 4, 60, 60.0)
    assert mlp.map_type == "" and mlp.map_hash == ""
    assert repr(mlp).startswith("<lhmp.Forecaster kind=mlp dt=1 s observe_points=4 horizon=60 s "
                                "(60 steps) map=none params=")
    # the default K: 6 since 2026-12-24 (experiments/forecaster_tune_modes.py)
    assert mix.kind == "mixture" and mix.modes == 6 and mix.map_type == models["cliff"].kind
    assert len(mix.map_hash) == 16
    assert f"map={mix.map_type} hash={mix.map_hash}" in repr(mix)
    assert mix.header["map_times_s"] == [0, 5, 10, 20, 40]
    assert mix.header["bounds"] == list(BOUNDS)
    assert "py_mix.lhmpf" in repr(mix)


def _cli_predict(cli, d, name, *args):
    cli("predict", "--predictor", "forecaster", "--data", ATC_TEST, "--config", FORECASTER_CONFIG,
        "--threads", 2, "--seed", 42, "--json", d / f"{name}.json", "--csv", d / f"{name}.csv", *args)
    rows = list(csv.DictReader(io.StringIO((d / f"{name}.csv").read_text())))
    return json.loads((d / f"{name}.json").read_text()), rows


def _rollouts_of(rows, index):
    pts = [r for r in rows if int(r["trajectory_index"]) == index]
    k = 1 + max(int(r["rollout"]) for r in pts)
    out = np.full((k, 60, 2), np.nan)
    for r in pts:
        out[int(r["rollout"]), int(r["step"]) - 1] = (float(r["x_m"]), float(r["y_m"]))
    return out


@pytest.mark.parametrize("name", ["mlp", "mix"])
def test_python_predicts_the_cli_rollouts(models, cli, name):
    d = models["dir"]
    path = d / f"py_{name}.lhmpf"
    map_args = ["--map", ATC_CLIFF] if name == "mix" else []
    summary, rows = _cli_predict(cli, d, f"cli_{name}", "--forecaster", path, *map_args)
    m = models["cliff"] if name == "mix" else None
    f = lhmp.load_forecaster(str(path))
    ours = lhmp.eval_predictor(m, str(ATC_TEST), config=str(FORECASTER_CONFIG), forecaster=f,
                               threads=2, seed=42)
    assert ours["horizons"] == summary["horizons"]
    assert ours["predictor"] == summary["predictor"] == "forecaster"
    # One window at a time: the trajectory's first 4 points and its seed give the CLI's rollouts.
    tracks = lhmp.read_recordings(str(ATC_TEST))["trajectories"]
    checked = 0
    for i in sorted({int(r["trajectory_index"]) for r in rows})[:5]:
        p = lhmp.predict(m, tracks[i]["points"][:4], config=str(FORECASTER_CONFIG), forecaster=f,
                         seed=lhmp.trajectory_seed(42, i))
        want = _rollouts_of(rows, i)
        assert p["rollouts"].shape == want.shape == ((20 if name == "mix" else 1), 60, 2)
        np.testing.assert_allclose(p["rollouts"], want, rtol=0, atol=1e-9)
        checked += 1
        if name == "mix":
            assert p["point_prediction"] == "model"
    assert checked == 5
    if name == "mix":
        # A config naming another point rule keeps it (the mixture's most likely mode is the
        # default only where the config leaves the key at the library's sampled_density).
        text = FORECASTER_CONFIG.read_text()
        for rule, want in (("geometric_median", "geometric_median"), ("sampled_density", "model")):
            cfg = d / f"forecaster_{rule}.yaml"
            cfg.write_text(text.replace("point_prediction: model", f"point_prediction: {rule}"))
            p = lhmp.predict(m, tracks[0]["points"][:4], config=str(cfg), forecaster=f, seed=1)
            assert p["point_prediction"] == want, rule
    # Longer tracks: the forecaster reads the last observe_points points.
    track = tracks[0]["points"][:9]
    np.testing.assert_array_equal(
        lhmp.predict(m, track, config=str(FORECASTER_CONFIG), forecaster=f, seed=1)["rollouts"],
        lhmp.predict(m, track[-4:], config=str(FORECASTER_CONFIG), forecaster=f, seed=1)["rollouts"])


def test_a_list_is_the_ensemble_of_the_cli(models, cli):
    # forecaster=[A, B] (CLI --forecaster A --forecaster B): the same scores and rollouts as the
    # CLI's ensemble, and not those of either member.
    d = models["dir"]
    a, b = d / "py_mix.lhmpf", d / "py_mix_cos.lhmpf"
    summary, rows = _cli_predict(cli, d, "cli_ens", "--forecaster", a, "--forecaster", b,
                                 "--map", ATC_CLIFF)
    ours = lhmp.eval_predictor(models["cliff"], str(ATC_TEST), config=str(FORECASTER_CONFIG),
                               forecaster=[lhmp.load_forecaster(str(a)), str(b)], threads=2,
                               seed=42)
    assert ours["horizons"] == summary["horizons"]
    alone = lhmp.eval_predictor(models["cliff"], str(ATC_TEST), config=str(FORECASTER_CONFIG),
                                forecaster=str(a), threads=2, seed=42)
    assert alone["horizons"][0]["ade_mean"] != ours["horizons"][0]["ade_mean"]
    tracks = lhmp.read_recordings(str(ATC_TEST))["trajectories"]
    i = int(rows[0]["trajectory_index"])
    p = lhmp.predict(models["cliff"], tracks[i]["points"][:4], config=str(FORECASTER_CONFIG),
                     forecaster=[str(a), str(b)], seed=lhmp.trajectory_seed(42, i))
    np.testing.assert_allclose(p["rollouts"], _rollouts_of(rows, i), rtol=0, atol=1e-9)
    with pytest.raises(lhmp.InvalidArgument, match=r"^forecaster: a list needs at least 2"):
        lhmp.eval_predictor(models["cliff"], str(ATC_TEST), config=str(FORECASTER_CONFIG),
                            forecaster=[str(a)])
    # A map model beside its zero-map retraining: the map serves the member that reads it (the
    # CLI's rule; Python refused this ensemble until 2026-12-25), and the scores are the CLI's.
    zero = d / "py_mix_zero.lhmpf"
    lhmp.train_forecaster(str(ATC_TRAIN), zero_map_inputs=True, out=str(zero), **PY_SETTINGS)
    summary, _ = _cli_predict(cli, d, "cli_ens_mixed", "--forecaster", a, "--forecaster", zero,
                              "--map", ATC_CLIFF)
    mixed = lhmp.eval_predictor(models["cliff"], str(ATC_TEST), config=str(FORECASTER_CONFIG),
                                forecaster=[str(a), str(zero)], threads=2, seed=42)
    assert mixed["horizons"] == summary["horizons"]
    # No member reads a map: the map is refused, as by the CLI.
    with pytest.raises(lhmp.InvalidArgument, match="no forecaster of the ensemble reads a map"):
        lhmp.eval_predictor(models["cliff"], str(ATC_TEST), config=str(FORECASTER_CONFIG),
                            forecaster=[str(zero), str(zero)])
    r = cli("predict", "--predictor", "forecaster", "--forecaster", zero, "--forecaster", zero,
            "--map", ATC_CLIFF, "--data", ATC_TEST, "--config", FORECASTER_CONFIG, "--json",
            d / "x.json", check=False)
    assert "no --forecaster of the ensemble reads a map" in cli_error(r)


def test_refusals_are_the_cli_ones(models, cli, tmp_path):
    d = models["dir"]
    mix_path, mlp_path = d / "py_mix.lhmpf", d / "py_mlp.lhmpf"
    mix, mlp = lhmp.load_forecaster(str(mix_path)), lhmp.load_forecaster(str(mlp_path))
    track = lhmp.read_recordings(str(ATC_TEST))["trajectories"][0]["points"][:4]
    # A config whose dt, horizon or window disagrees: the CLI's `key = value; rule` message.
    for bad, key in [({"predictor": {"dt_s": 0.5, "horizon_s": 60}}, "predictor.dt_s = 0.5"),
                     ({"predictor": {"horizon_s": 30}, "evaluation": {"horizons_s": [10, 30]}},
                      "predictor.horizon_s = 30"),
                     ({"evaluation": {"observe_points": 3}}, "evaluation.observe_points = 3")]:
        cfg = tmp_path / "bad.yaml"
        cfg.write_text(json.dumps(bad))
        r = cli("predict", "--predictor", "forecaster", "--forecaster", mlp_path, "--data", ATC_TEST,
                "--config", cfg, "--json", tmp_path / "x.json", check=False)
        with pytest.raises(lhmp.InvalidArgument) as e:
            lhmp.eval_predictor(None, str(ATC_TEST), config=str(cfg), forecaster=mlp)
        assert str(e.value) == cli_error(r)
        # The config's file and the key's line, then `key = value; rule`.
        assert str(e.value).startswith(f"{cfg}:1: {key}; must be the model's")
        with pytest.raises(lhmp.InvalidArgument,
                           match=f"^<config dict>:[0-9]+: {key}; must be the model's"):
            lhmp.predict(None, track, config=bad, forecaster=str(mlp_path))
    # Another map than the one trained with (CLI: --map = ...; Python: map = ...).
    other = tmp_path / "other.csv"
    other.write_text(ATC_CLIFF.read_text() + "\n")
    r = cli("predict", "--predictor", "forecaster", "--forecaster", mix_path, "--map", other,
            "--data", ATC_TEST, "--config", FORECASTER_CONFIG, "--json", tmp_path / "x.json",
            check=False)
    with pytest.raises(lhmp.InvalidArgument) as e:
        lhmp.predict(lhmp.load_map(str(other)), track, config=str(FORECASTER_CONFIG), forecaster=mix)
    assert cli_error(r) == "--" + str(e.value)
    assert "must be the map the forecaster was trained with" in str(e.value)
    with pytest.raises(lhmp.InvalidArgument, match="was trained with a .* map .*give it as map"):
        lhmp.predict(None, track, config=str(FORECASTER_CONFIG), forecaster=mix)
    with pytest.raises(lhmp.InvalidArgument, match="reads no map"):
        lhmp.predict(models["cliff"], track, config=str(FORECASTER_CONFIG), forecaster=mlp)
    with pytest.raises(lhmp.InvalidArgument, match="forecaster is read by predictor = 'forecaster' only"):
        lhmp.predict(None, track, config=str(FORECASTER_CONFIG), forecaster=mlp, predictor="cvm")
    with pytest.raises(lhmp.InvalidArgument, match="needs forecaster="):
        lhmp.eval_predictor(None, str(ATC_TEST), predictor="forecaster")
    with pytest.raises(lhmp.InvalidArgument, match="observed: 3 points; the forecaster needs"):
        lhmp.predict(None, track[:3], config=str(FORECASTER_CONFIG), forecaster=mlp)
    # A broken model file: the CLI's ParseError, naming the file, line and field.
    bad = tmp_path / "bad.lhmpf"
    bad.write_text('lhmp-forecaster\nversion 1\n{"file": "model", "kind": 3}\n')
    r = cli("predict", "--predictor", "forecaster", "--forecaster", bad, "--data", ATC_TEST,
            "--config", FORECASTER_CONFIG, "--json", tmp_path / "x.json", check=False)
    with pytest.raises(lhmp.ParseError) as e:
        lhmp.load_forecaster(str(bad))
    assert str(e.value) == cli_error(r)
    with pytest.raises(lhmp.FileNotFound, match="missing.lhmpf': does not exist"):
        lhmp.load_forecaster(str(tmp_path / "missing.lhmpf"))


def test_training_refusals(models, tmp_path):
    data = str(ATC_TRAIN)
    with pytest.raises(lhmp.InvalidArgument, match="kind = 'lstm'; known: mlp, mixture"):
        lhmp.train_forecaster(data, kind="lstm")
    with pytest.raises(lhmp.InvalidArgument, match="needs map="):
        lhmp.train_forecaster(data)
    with pytest.raises(lhmp.InvalidArgument, match="map-free baseline"):
        lhmp.train_forecaster(data, kind="mlp", map=models["cliff"])
    with pytest.raises(lhmp.InvalidArgument, match="epochs = 0"):
        lhmp.train_forecaster(data, kind="mlp", epochs=0)
    with pytest.raises(lhmp.InvalidArgument, match="scale_bounds: 4 values"):
        lhmp.train_forecaster(data, kind="mlp", scale_bounds=(5, 1, 0, 1))
    with pytest.raises(lhmp.InvalidArgument, match="mode_anchors: the MLP"):
        lhmp.train_forecaster(data, kind="mlp", mode_anchors=False)
    with pytest.raises(lhmp.InvalidArgument, match="density = 'cauchy'; must be one of: gaussian, laplace, correlated"):
        lhmp.train_forecaster(data, map=models["cliff"], density="cauchy")
    with pytest.raises(lhmp.InvalidArgument, match="density: the map-free MLP"):
        lhmp.train_forecaster(data, kind="mlp", density="laplace")
    with pytest.raises(lhmp.InvalidArgument, match="map_path = 'wind'; must be one of: cv, flow"):
        lhmp.train_forecaster(data, map=models["cliff"], map_path="wind")
    with pytest.raises(lhmp.InvalidArgument, match="map_path: the map-free MLP"):
        lhmp.train_forecaster(data, kind="mlp", map_path="flow")
    with pytest.raises(lhmp.InvalidArgument, match="fold_maps: two maps"):
        lhmp.train_forecaster(data, map=models["cliff"], fold_maps=[models["cliff"]])
    # A map made in memory has no file to hash.
    from test_tasks import TINY_NEMO
    memory = lhmp.train_nemo(data, config=dict(TINY_NEMO, training=dict(TINY_NEMO["training"], epochs=1))).map
    with pytest.raises(lhmp.InvalidArgument, match="map: a map made in memory has no file"):
        lhmp.train_forecaster(data, map=memory, epochs=1)
    # Without a config the grid is derived from the data, and said.
    r = lhmp.train_forecaster(data, kind="mlp", epochs=1, threads=2, out=str(tmp_path / "d.lhmpf"))
    assert r.derived[0].startswith("dt_s = 1 (median step")
    assert r.derived[1:3] == ["observe_points = 4", "horizon_s = 60"]
    assert r.derived[3].startswith("position scaling from the data's extent")


def test_trust_refusals(models, tmp_path):
    """What the CLI refuses since 2026-12-25 (docs/reliability.md), refused from Python too."""
    data = str(ATC_TRAIN)
    track = lhmp.read_recordings(str(ATC_TEST))["trajectories"][0]["points"][:4]
    mix = lhmp.load_forecaster(str(models["dir"] / "py_mix.lhmpf"))
    # Infinite position scaling trained to NaN and wrote an unreadable model; refused up front.
    with pytest.raises(lhmp.InvalidArgument, match=r"forecaster: bounds = \[-inf, inf, -1, 1\]; must be finite"):
        lhmp.train_forecaster(data, kind="mlp", epochs=1, scale_bounds=(-np.inf, np.inf, -1, 1))
    # A horizon that is not a whole number of steps.
    with pytest.raises(lhmp.InvalidArgument, match="predictor.horizon_s = 1.5; must be a whole number"):
        lhmp.train_forecaster(data, kind="mlp", epochs=1,
                              config={"predictor": {"horizon_s": 1.5}, "evaluation": {"horizons_s": [1]}})
    # A window far outside the model's range: refused, not an all-NaN forecast (since 2026-12-25
    # by the positions' own rule, before the network; the network's check stays, C++ tests).
    far = track.copy()
    far[:, 1] = 1e300
    with pytest.raises(lhmp.InvalidArgument, match=r"observed: row 0, column 1 \(x\) = 1e\+300; must be within"):
        lhmp.predict(None, far, config=str(FORECASTER_CONFIG), forecaster=str(models["dir"] / "py_mlp.lhmpf"))
    # The discrete map's lookup radius is the model's (1 m here).
    wide = lhmp.load_map(str(ATC_CLIFF), radius=3.0)
    with pytest.raises(lhmp.InvalidArgument, match="map: loaded with radius 3 m; must be the model's 1 m"):
        lhmp.predict(wide, track, config=str(FORECASTER_CONFIG), forecaster=mix)
    # Threads as lhmp predict's --threads; a pool serves one forecaster, not an ensemble.
    with pytest.raises(lhmp.InvalidArgument, match=r"threads = 1000000; must be in \[0, 1024\]"):
        lhmp.eval_predictor(None, str(ATC_TEST), forecaster=str(models["dir"] / "py_mlp.lhmpf"),
                            config=str(FORECASTER_CONFIG), threads=10**6)
    with pytest.raises(lhmp.InvalidArgument, match="predictor = 'pool' serves one forecaster"):
        lhmp.eval_predictor(models["cliff"], str(ATC_TEST), forecaster=[mix, mix], predictor="pool",
                            config=str(FORECASTER_CONFIG))
    # Nothing to score is an error, not a perfect 0.
    with pytest.raises(lhmp.InvalidArgument, match="no window could be scored"):
        lhmp.eval_predictor(None, [track[:3]], forecaster=str(models["dir"] / "py_mlp.lhmpf"),
                            config=str(FORECASTER_CONFIG))


def test_output_paths_are_checked_before_training(tmp_path):
    data = str(ATC_TRAIN)
    for kw, what in [(dict(out=str(tmp_path)), "out = '.*'; is a directory, not a file"),
                     (dict(out=str(tmp_path / "no" / "m.lhmpf")), "its directory '.*' does not exist"),
                     (dict(out=str(tmp_path / "m.lhmpf"), checkpoint=str(tmp_path)),
                      "checkpoint = '.*'; is a directory"),
                     (dict(out=""), "out = ''; needs a file name")]:
        with pytest.raises(lhmp.InvalidArgument, match=what):
            lhmp.train_forecaster(data, kind="mlp", epochs=40, **kw)
    assert not (tmp_path / "m.lhmpf").exists()
