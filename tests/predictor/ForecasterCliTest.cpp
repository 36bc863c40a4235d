// `lhmp train-forecaster` and `lhmp predict --predictor forecaster` (issue 40): a round trip on
// straight walkers, both window rules, and the refusals of files, configs and flags.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "support/LhmpCli.hpp"

namespace {

using lhmp::test::kSrc;
using lhmp::test::readJson;
using lhmp::test::run;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Eight people walking straight along +x at 1.3 m/s for 70 s at 1 Hz (ATC columns), timestamps
// jittered by a few hundredths of a second as the 1 Hz recordings are.
void writeWalkers(const fs::path& p) {
  std::ofstream out(p);
  for (int id = 1; id <= 8; ++id)
    for (int i = 0; i < 70; ++i) {
      const double t = 1351040000 + 100 * id + i + 0.03 * ((i * 7 + id) % 3 - 1);
      out.precision(15);
      out << t << "," << id << "," << 1.3 * (t - 1351040000 - 100 * id) << "," << (id % 4 - 2)
          << ",1.3,0\n";
    }
}

TEST(ForecasterCli, TrainPredictRoundTripOnBothWindowRules) {
  const auto d = lhmp::test::tmpDir("lhmp_forecaster_");
  writeWalkers(d / "walk.csv");
  const std::string model = (d / "mlp.lhmpf").string();
  const auto tr =
      run("train-forecaster --kind mlp --data " + (d / "walk.csv").string() + " --config " + kSrc +
          "/configs/atc/lhmp.yaml --epochs 400 --threads 2" + " --out " + model);
  ASSERT_EQ(tr.status, 0) << tr.output;
  EXPECT_THAT(tr.output, HasSubstr("epoch 400/400"));
  EXPECT_THAT(tr.output, HasSubstr("ETA"));
  EXPECT_TRUE(fs::exists(model));
  EXPECT_TRUE(fs::exists(model + ".ckpt"));
  {
    std::ifstream in(model);
    std::string magic;
    std::getline(in, magic);
    EXPECT_EQ(magic, "lhmp-forecaster");
  }
  const std::string common = " --data " + (d / "walk.csv").string() + " --quiet";
  const auto pr = run("predict --predictor forecaster --forecaster " + model + common +
                      " --config " + kSrc + "/configs/atc/lhmp.yaml --json " +
                      (d / "f.json").string() + " --csv " + (d / "f.csv").string());
  ASSERT_EQ(pr.status, 0) << pr.output;
  const auto j = readJson(d / "f.json");
  ASSERT_EQ(j["horizons"].size(), 6u);
  EXPECT_EQ(j["horizons"][0]["n"], 8);
  // A straight walk is easy: well below standing still (ADE 1.3 m/s · 5.5 s = 7.15 m at 10 s,
  // 39.65 m at 60 s) after training on it.
  EXPECT_LT(j["horizons"][0]["ade_mean"].get<double>(), 2.0);
  EXPECT_LT(j["horizons"][5]["ade_mean"].get<double>(), 10.0);
  EXPECT_TRUE(fs::exists(d / "f.csv"));

  // The peer's windows: the same people on their exact grid.
  std::ofstream(d / "peer.yaml") << "predictor:\n  dt_s: 1.0\n  horizon_s: 60\n"
                                    "evaluation:\n  observe_points: 4\n  window_rule: peer\n";
  const auto pp =
      run("predict --predictor forecaster --forecaster " + model + common + " --config " +
          (d / "peer.yaml").string() + " --json " + (d / "p.json").string());
  ASSERT_EQ(pp.status, 0) << pp.output;
  const auto jp = readJson(d / "p.json");
  EXPECT_EQ(jp["horizons"][0]["n"], 8);
  EXPECT_EQ(jp["config"]["evaluation"]["window_rule"], "peer");
}

// Without a config, train-forecaster and predict derive the same protocol: a recording at 0.41 s
// steps (as the THÖR runs) is the 2.5 Hz protocol, dt 0.4 s, for both (the model once took the
// median step rounded to 0.01 s, 0.41, and the no-config predict refused it).
TEST(ForecasterCli, NoConfigTrainAndPredictDeriveTheSameProtocol) {
  const auto d = lhmp::test::tmpDir("lhmp_forecaster_");
  {
    std::ofstream out(d / "lab.csv");
    out.precision(15);
    for (int id = 1; id <= 6; ++id)
      for (int i = 0; i < 60; ++i)
        out << 0.41 * i + 30 * id << "," << id << "," << 0.41 * i * 1.2 << "," << id << ",1.2,0\n";
  }
  const std::string model = (d / "m.lhmpf").string();
  const std::string data = " --data " + (d / "lab.csv").string();
  const auto tr = run("train-forecaster --kind mlp" + data + " --epochs 2 --out " + model);
  ASSERT_EQ(tr.status, 0) << tr.output;
  EXPECT_THAT(tr.output, HasSubstr("derived from the data: dt_s = 0.4 "));
  EXPECT_THAT(tr.output, HasSubstr("observe_points = 8, horizon_s = 12"));
  // Six tracks of 60 points at 0.4 s: one mini-batch per epoch, so --min-steps 5 runs 5 epochs.
  const auto ms = run("train-forecaster --kind mlp" + data + " --epochs 2 --min-steps 5 --out " +
                      model + ".steps");
  ASSERT_EQ(ms.status, 0) << ms.output;
  EXPECT_THAT(ms.output, HasSubstr("more where fewer give under 5 optimiser steps"));
  EXPECT_THAT(ms.output, HasSubstr("epoch 5/5,"));
  // --lr-schedule cosine and --hidden-layers: said, and a model of its own (3 hidden layers in
  // its widths).
  const auto cs = run("train-forecaster --kind mlp" + data +
                      " --epochs 2 --lr-schedule cosine --hidden-layers 3 --out " + model + ".cos");
  ASSERT_EQ(cs.status, 0) << cs.output;
  EXPECT_THAT(cs.output, HasSubstr("MLP 3 x 256, 2 epochs, learning rate 0.001 (cosine decay)"));
  const auto wd = run("train-forecaster --kind mlp" + data +
                      " --epochs 2 --weight-decay 0.01 --out " + model + ".wd");
  ASSERT_EQ(wd.status, 0) << wd.output;
  EXPECT_THAT(wd.output, HasSubstr("learning rate 0.001, weight decay 0.01, batch"));
  std::ifstream cos_file(model + ".cos", std::ios::binary);
  const std::string cos_bytes((std::istreambuf_iterator<char>(cos_file)), {});
  EXPECT_THAT(cos_bytes, HasSubstr(",256,256,256,"));
  const auto pr = run("predict --predictor forecaster --forecaster " + model + data +
                      " --quiet --json " + (d / "p.json").string());
  ASSERT_EQ(pr.status, 0) << pr.output;
  const auto j = readJson(d / "p.json");
  ASSERT_EQ(j["horizons"].size(), 2u);
  EXPECT_EQ(j["horizons"][0]["n"], 6);
  EXPECT_EQ(j["horizons"][1]["n"], 6);
  // Without a config the forecaster serves its own point forecast, not the derived protocol's
  // geometric median (the sampler's rule): the mixture's point head.
  const std::string mix = (d / "mix.lhmpf").string();
  ASSERT_EQ(run("train-forecaster --zero-map-inputs" + data + " --epochs 2 --out " + mix).status,
            0);
  ASSERT_EQ(run("predict --predictor forecaster --forecaster " + mix + data + " --quiet --json " +
                (d / "mix.json").string())
                .status,
            0);
  const auto jm = readJson(d / "mix.json");
  EXPECT_EQ(jm["point_prediction"], "model");
  const auto& bp = jm["horizons"][1]["by_point_prediction"];
  EXPECT_EQ(jm["horizons"][1]["ade_mean"], bp["model"]["ade_mean"]);
  EXPECT_NE(bp["model"]["ade_mean"], bp["geometric_median"]["ade_mean"]);
  // --forecaster twice: the ensemble of two seeds' mixtures, on the same windows, scored apart
  // from either member; a pool of two and a member of another horizon are refused.
  const std::string mix2 = (d / "mix2.lhmpf").string();
  ASSERT_EQ(run("train-forecaster --zero-map-inputs" + data + " --epochs 2 --seed 1 --out " + mix2)
                .status,
            0);
  const auto en = run("predict --predictor forecaster --forecaster " + mix + " --forecaster " +
                      mix2 + data + " --quiet --json " + (d / "ens.json").string());
  ASSERT_EQ(en.status, 0) << en.output;
  const auto je = readJson(d / "ens.json");
  EXPECT_EQ(je["horizons"][1]["n"], jm["horizons"][1]["n"]);
  EXPECT_NE(je["horizons"][1]["ade_mean"], jm["horizons"][1]["ade_mean"]);
  ASSERT_TRUE(je["horizons"][1].contains("model_nll_mean"));  // the ensemble's exact NLL
  EXPECT_NE(je["horizons"][1]["model_nll_mean"], jm["horizons"][1]["model_nll_mean"]);
  const auto pool2 = run("predict --predictor pool --forecaster " + mix + " --forecaster " + mix2 +
                         data + " --map " + mix + " --quiet --json " + (d / "x.json").string());
  EXPECT_NE(pool2.status, 0);
  EXPECT_THAT(pool2.output, HasSubstr("--forecaster given 2 times; predictor.type = 'pool' serves "
                                      "one forecaster"));
  const auto mixed = run("predict --predictor forecaster --forecaster " + mix + " --forecaster " +
                         model + data + " --quiet --json " + (d / "x.json").string());
  EXPECT_NE(mixed.status, 0);
  EXPECT_THAT(mixed.output, HasSubstr("forecaster ensemble member 2: kind"));
}

TEST(ForecasterCli, RefusesBadFilesConfigsAndFlags) {
  const auto d = lhmp::test::tmpDir("lhmp_forecaster_");
  writeWalkers(d / "walk.csv");
  const std::string model = (d / "mlp.lhmpf").string();
  const std::string data = " --data " + (d / "walk.csv").string();
  const std::string atc = " --config " + kSrc + "/configs/atc/lhmp.yaml";
  ASSERT_EQ(run("train-forecaster --kind mlp" + data + atc + " --epochs 1 --out " + model).status,
            0);
  // Without a config the protocol is lhmp predict's (the test above).
  const auto derived =
      run("train-forecaster --kind mlp" + data + " --epochs 1 --out " + model + ".derived");
  ASSERT_EQ(derived.status, 0) << derived.output;
  EXPECT_THAT(derived.output, HasSubstr("no --config; derived from the data: dt_s = "));
  auto fails = [&](const std::string& args, const std::string& what) {
    const auto r = run(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_THAT(r.output, HasSubstr(what)) << args;
    EXPECT_THAT(r.output, ::testing::Not(HasSubstr("terminate called"))) << args;
  };
  const std::string json = " --json " + (d / "x.json").string();
  fails("predict --predictor forecaster" + data + atc + json, "needs --forecaster");
  fails("predict --predictor cvm --forecaster " + model + data + atc + json,
        "--forecaster is read by --predictor forecaster only");
  fails("predict --predictor forecaster --forecaster " + model + data + " --config " + kSrc +
            "/configs/ethucy/lhmp.yaml" + json,
        "predictor.dt_s = 0.4; must be the model's 1");
  std::ofstream(d / "h.yaml")
      << "predictor:\n  horizon_s: 30\nevaluation:\n  horizons_s: [10, 30]\n";
  fails("predict --predictor forecaster --forecaster " + model + data + " --config " +
            (d / "h.yaml").string() + json,
        "predictor.horizon_s = 30; must be the model's 60");
  std::ofstream(d / "o.yaml") << "evaluation:\n  observe_points: 5\n";
  fails("predict --predictor forecaster --forecaster " + model + data + " --config " +
            (d / "o.yaml").string() + json,
        "evaluation.observe_points = 5; must be the model's 4");
  std::ofstream(d / "bad.lhmpf")
      << "lhmp-forecaster\nversion 1\n{\"file\": \"model\", \"kind\": 3}\n";
  fails("predict --predictor forecaster --forecaster " + (d / "bad.lhmpf").string() + data + atc +
            json,
        "bad.lhmpf: line 3: field 'kind' has the wrong type");
  fails("predict --predictor forecaster --forecaster " + model + ".ckpt" + data + atc + json,
        "a training checkpoint is not a model");
  std::ofstream(d / "w.yaml") << "evaluation:\n  window_rule: grid\n";
  fails("predict --predictor cvm" + data + " --config " + (d / "w.yaml").string() + json,
        "window_rule");
  fails("train-forecaster --kind lstm" + data + " --out " + model, "--kind = 'lstm'; known: mlp");
  fails("train-forecaster --kind mlp" + data + " --epochs 0 --out " + model, "--epochs = 0");
  fails("train-forecaster --kind mlp" + data + " --min-steps -1 --out " + model,
        "--min-steps = -1");
  fails("train-forecaster --kind mlp" + data + " --lr-schedule linear --out " + model,
        "--lr-schedule = 'linear'; must be one of: constant, cosine");
  fails("train-forecaster --kind mlp" + data + " --lr-schedule '' --out " + model,
        "--lr-schedule = ''; must be one of: constant, cosine");
  fails("train-forecaster --kind mlp" + data + " --hidden-layers 17 --out " + model,
        "--hidden-layers = 17");
  fails("train-forecaster --kind mlp" + data + " --weight-decay -1 --out " + model,
        "--weight-decay = -1");
  fails("train-forecaster --zero-map-inputs" + data + " --point-head-weight 0 --out " + model,
        "--point-head-weight = 0");
  fails("train-forecaster --kind mlp" + data + " --point-head-weight 2 --out " + model,
        "--point-head-weight: the model has no point head (--kind mlp)");
  fails("train-forecaster --zero-map-inputs --no-point-head" + data +
            " --point-head-weight 2 --out " + model,
        "--point-head-weight: the model has no point head (--no-point-head)");
  fails("train-forecaster --kind mlp" + data + " --scale-bounds 5 1 0 1 --out " + model,
        "--scale-bounds");
  fails("train-forecaster --kind mlp" + data + " --map " + model + " --out " + model + ".2",
        "--kind mlp is the map-free baseline: it takes no --map");
  // An output that names an input, or two outputs one file, are refused while parsing.
  fails("train-forecaster --kind mlp" + data + " --map " + model + " --out " + model,
        "--out = '" + model + "'; is also --map: an output must not overwrite the command's input");
  fails("predict --predictor forecaster --forecaster " + model + data + " --json " + model,
        "--json = '" + model + "'; is also --forecaster");
  fails("predict --predictor forecaster --forecaster " + model + data + json + " --csv " +
            (d / "x.json").string(),
        "two outputs cannot share one file");
  fails("train-forecaster --kind mlp" + data + " --out ''", "--out = ''; needs a file name");
  fails("train-forecaster --kind mlp" + data + " --threads '' --out " + model + ".3",
        "--threads = ''; must be a number");
  fails("train-forecaster --kind mlp" + data + " --seed -1 --out " + model + ".3",
        "--seed = -1; must be ≥ 0");
  // Mixture-only flags are refused for the MLP rather than ignored.
  fails("train-forecaster --kind mlp --modes 3" + data + " --out " + model + ".3",
        "--modes: the map-free MLP (--kind mlp) has no modes and asks no map");
  fails("train-forecaster --kind mlp --map-times 0 5" + data + " --out " + model + ".3",
        "--map-times: the map-free MLP");
  // Fold maps of another kind than --map (the served features would come from another kind).
  const std::string cliff = " --map " + kSrc + "/data/atc/cliff_map_20121024_full_day.csv";
  const std::string nemo = kSrc + "/tests/data/nemo_v1_tiny.nemo";
  fails("train-forecaster" + data + cliff + " --fold-maps " + nemo + " " + nemo + " --out " +
            model + ".3",
        "--fold-maps = " + nemo + "; must be a discrete map, the kind of --map");
  // A map that answers nowhere along the windows (the CLiFF-map's locations are in ATC, the
  // walkers 10 km away) makes a model that reads nothing from it.
  {
    std::ifstream in(d / "walk.csv");
    std::ofstream out(d / "far.csv");
    std::string line;
    out.precision(15);
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string f[6];
      for (auto& x : f) std::getline(ss, x, ',');
      out << f[0] << "," << f[1] << "," << std::stod(f[2]) + 10000 << "," << f[3] << "," << f[4]
          << "," << f[5] << "\n";
    }
  }
  fails("train-forecaster --data " + (d / "far.csv").string() + cliff + " --epochs 1 --out " +
            model + ".3",
        "answers no query along any of the");
  {
    // The lookup radius of a discrete map is the model's: kept in its file, used without
    // --radius, and another --radius is refused (before: served at the default 1 m silently).
    const std::string r2 = model + ".r2";
    const auto tr =
        run("train-forecaster" + data + cliff + " --radius 2 --epochs 1 --quiet --out " + r2);
    ASSERT_EQ(tr.status, 0) << tr.output;
    std::ifstream in(r2);
    std::string l1, l2, l3;
    std::getline(in, l1);
    std::getline(in, l2);
    std::getline(in, l3);
    EXPECT_THAT(l3, HasSubstr("\"map_radius_m\":2.0"));
    const std::string serve = "predict --predictor forecaster --forecaster " + r2 + data + json +
                              cliff + " --config " + kSrc + "/configs/atc/forecaster.yaml";
    const auto ok = run(serve + " --quiet");
    EXPECT_EQ(ok.status, 0) << ok.output;
    fails(serve + " --radius 3", "--radius = 3; must be the model's 2 m, the lookup radius");
  }
  {
    std::ofstream(d / "wide.yaml") << "forecaster:\n  spread_scale: 1e30\n";
    fails("predict --predictor forecaster --forecaster " + model + data + json + " --config " +
              (d / "wide.yaml").string(),
          "forecaster.spread_scale = 1e+30; must be in (0, 100]");
  }
  fails("train-forecaster" + data + " --out " + model, "needs --map M");
  fails("train-forecaster --kind mlp --no-mode-anchors" + data + " --out " + model,
        "--no-mode-anchors: the MLP (--kind mlp) has no modes");
  fails("predict --predictor forecaster --forecaster " + model + " --map " + model + data + atc +
            json,
        "reads no map");
  fails("train-forecaster --zero-map-inputs --density cauchy" + data + " --out " + model,
        "--density = 'cauchy'; must be one of: gaussian, laplace, correlated");
  fails("train-forecaster --kind mlp --density laplace" + data + " --out " + model,
        "--density: the map-free MLP (--kind mlp) has no mode density");
  fails("train-forecaster --zero-map-inputs --map-path straight" + data + " --out " + model,
        "--map-path = 'straight'; must be one of: cv, flow");
  fails("train-forecaster --kind mlp --map-path flow" + data + " --out " + model,
        "--map-path: the map-free MLP (--kind mlp) reads no map");
  fails("train-forecaster --kind mlp --frame ego" + data + " --out " + model,
        "--frame = 'ego'; must be one of: world, heading");
  fails("train-forecaster --kind mlp --target origin" + data + " --out " + model,
        "--target = 'origin'; must be one of: last, cv");
  fails("train-forecaster --kind mlp --position here" + data + " --out " + model,
        "--position = 'here'; must be one of: absolute, none");
  // An empty name is refused too, not read as the default.
  fails("train-forecaster --zero-map-inputs --target ''" + data + " --out " + model,
        "--target = ''; must be one of: last, cv");
  fails("train-forecaster --zero-map-inputs --frame ''" + data + " --out " + model,
        "--frame = ''; must be one of: world, heading");
  fails("train-forecaster --zero-map-inputs --density ''" + data + " --out " + model,
        "--density = ''; must be one of: gaussian, laplace, correlated");
  fails("train-forecaster --zero-map-inputs --map-path ''" + data + " --out " + model,
        "--map-path = ''; must be one of: cv, flow");
  fails("train-forecaster --kind ''" + data + " --out " + model,
        "--kind = ''; known: mlp, mixture");
  fails("train-forecaster --kind mlp --point-head" + data + " --out " + model,
        "--point-head: the map-free MLP (--kind mlp) is a point forecaster");
  fails(
      "train-forecaster --zero-map-inputs --point-head --no-point-head" + data + " --out " + model,
      "--point-head and --no-point-head: give one");
  fails("train-forecaster --kind mlp --data " + (d / "missing.csv").string() + " --out " + model,
        "missing.csv");
  // Tracks too short for one window: refused, naming what a window needs.
  const fs::path short_tracks = d / "short.csv";
  std::ofstream(short_tracks) << "1351040400.0,1,0,0,1,0\n1351040401.0,1,1,0,1,0\n"
                              << "1351040400.0,2,5,5,1,0\n1351040401.0,2,6,5,1,0\n";
  fails("train-forecaster --kind mlp --data " + short_tracks.string() + " --out " + model,
        "train-forecaster: no training window (a track needs 5 points on the 1 s grid)");
  // The mixture's point head is the default (--no-point-head: the models before it); --density
  // laplace is written into the header, gaussian is not.
  const auto header = [&](const std::string& flags) {
    const std::string out = (d / "mix.lhmpf").string();
    const auto r =
        run("train-forecaster --zero-map-inputs --epochs 1" + flags + data + atc + " --out " + out);
    EXPECT_EQ(r.status, 0) << r.output;
    std::ifstream in(out);
    std::string line;
    for (int i = 0; i < 3; ++i) std::getline(in, line);
    return line;
  };
  EXPECT_THAT(header(""), HasSubstr("\"point_head\":true"));
  EXPECT_THAT(header(""), ::testing::Not(HasSubstr("density")));
  EXPECT_THAT(header(" --no-point-head"), ::testing::Not(HasSubstr("point_head")));
  EXPECT_THAT(header(" --density laplace"), HasSubstr("\"density\":\"laplace\""));
  // The map path: cv (the default) is not written, flow is.
  EXPECT_THAT(header(""), ::testing::Not(HasSubstr("map_path")));
  EXPECT_THAT(header(" --map-path cv"), ::testing::Not(HasSubstr("map_path")));
  EXPECT_THAT(header(" --map-path flow"), HasSubstr("\"map_path\":\"flow\""));
  // The frame: world (the default) is not written, heading is.
  EXPECT_THAT(header(" --frame world"), ::testing::Not(HasSubstr("frame")));
  EXPECT_THAT(header(" --frame heading"), HasSubstr("\"frame\":\"heading\""));
  // The target: last (the default) is not written, cv is.
  EXPECT_THAT(header(" --target last"), ::testing::Not(HasSubstr("target")));
  EXPECT_THAT(header(" --target cv"), HasSubstr("\"target\":\"cv\""));
  // The position: absolute (the default) is not written, none is.
  EXPECT_THAT(header(" --position absolute"), ::testing::Not(HasSubstr("position")));
  EXPECT_THAT(header(" --position none"), HasSubstr("\"position\":\"none\""));
}

}  // namespace
