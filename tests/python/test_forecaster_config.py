"""A predict config that names the forecaster (predictor.type forecaster | pool, the forecaster
section; issue 40 item 4) works in lhmp.eval_predictor and lhmp.predict as in `lhmp predict
--config` of the same build: the same scores from the same config file, the model path relative to
the config's directory."""

import json

import numpy as np
import pytest

import lhmp
from conftest import ATC_CLIFF, ATC_TEST, ATC_TRAIN, SOURCE

ATC_CONFIG = SOURCE / "configs" / "atc" / "lhmp.yaml"


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    for f in (ATC_TRAIN, ATC_TEST, ATC_CLIFF):
        if not f.exists():
            pytest.skip(f"{f} is missing")
    d = tmp_path_factory.mktemp("forecaster_config")
    cliff = lhmp.load_map(str(ATC_CLIFF))
    lhmp.train_forecaster(str(ATC_TRAIN), map=cliff, config=str(ATC_CONFIG),
                          scale_bounds=(-60, 80, -40, 20), epochs=2, threads=2, seed=5,
                          out=str(d / "mix.lhmpf"))
    text = ATC_CONFIG.read_text()
    assert text.count("\npredictor:\n") == 1
    configs = {}
    for kind, extra in (("pool", "  pool_share: 0.25\n"), ("forecaster", "")):
        p = d / f"{kind}.yaml"
        p.write_text(text.replace("\npredictor:\n", f"\npredictor:\n  type: {kind}\n") +
                     "forecaster:\n  model: mix.lhmpf\n" + extra)
        configs[kind] = p
    return dict(dir=d, cliff=cliff, configs=configs)


@pytest.mark.parametrize("kind", ["pool", "forecaster"])
def test_a_config_with_the_forecaster_scores_as_the_cli(setup, cli, kind):
    d, cfg = setup["dir"], setup["configs"][kind]
    out = d / f"cli_{kind}.json"
    cli("predict", "--map", ATC_CLIFF, "--data", ATC_TEST, "--config", cfg, "--threads", 2,
        "--seed", 42, "--json", out)
    want = json.loads(out.read_text())
    ours = lhmp.eval_predictor(setup["cliff"], str(ATC_TEST), config=str(cfg), threads=2, seed=42)
    assert want["predictor"] == ours["predictor"] == kind
    assert ours["horizons"] == want["horizons"]
    assert ours["config"]["predictor"]["type"] == kind
    # The pool's point forecast is the forecaster's (pool_point model); the forecaster keeps the
    # rule lhmp.yaml names (geometric_median), as lhmp predict does.
    rule = "model" if kind == "pool" else "geometric_median"
    assert ours["config"]["evaluation"]["point_prediction"] == rule
    # One window: k rollouts from the config alone.
    track = lhmp.read_recordings(str(ATC_TEST))["trajectories"][0]["points"][:4]
    p = lhmp.predict(setup["cliff"], track, config=str(cfg), seed=3)
    assert p["rollouts"].shape[0] == 20
    assert p["point_prediction"] == rule
    # predictor= overrides the config's type.
    cvm = lhmp.eval_predictor(None, str(ATC_TEST), config=str(cfg), predictor="cvm", threads=2)
    assert cvm["predictor"] == "cvm"


def test_a_missing_model_and_a_map_free_pool_are_refused(setup, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(setup["configs"]["pool"].read_text().replace("model: mix.lhmpf",
                                                                "model: none.lhmpf"))
    with pytest.raises(Exception, match="none.lhmpf"):
        lhmp.eval_predictor(setup["cliff"], str(ATC_TEST), config=str(bad), threads=2)
    with pytest.raises(ValueError, match="pool' needs a map"):
        lhmp.eval_predictor(None, str(ATC_TEST), config=str(setup["configs"]["pool"]), threads=2)
