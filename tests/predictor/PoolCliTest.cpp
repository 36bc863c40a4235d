// A predict config that serves the learned forecaster or a pool of forecaster and sampler
// rollouts (predictor.type, the forecaster section; issue 40 item 4), its refusals, and
// `lhmp calibrate` choosing among the sampler, the forecaster and the pools (step 7).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "support/LhmpCli.hpp"

namespace {

using lhmp::test::kSrc;
using lhmp::test::readJson;
using lhmp::test::run;
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// 60 people at 2.5 Hz (csv t, person_id, x, y): walking along +x, every third turning to +y
// half way (as PredictCliTest's lanes), with a few centimetres of tracker jitter so that the
// CLiFF-map's components have a spread (exact 1 m/s steps give it no location).
void writeLanes(const fs::path& p) {
  std::ofstream out(p);
  out << "t,person_id,x,y\n";
  out.precision(12);
  for (int id = 1; id <= 60; ++id)
    for (int i = 0; i < 60; ++i) {
      const double t = 0.4 * i + 2.0 * id;
      const double turn = (id % 3 == 0 && i > 30) ? 0.4 * (i - 30) : 0.0;
      const double jx = 0.03 * (((id * 7 + i * 13) % 11) / 5.0 - 1.0);
      const double jy = 0.03 * (((id * 5 + i * 3) % 7) / 3.0 - 1.0);
      out << t << "," << id << ","
          << 0.4 * std::min(i, 30) + (id % 3 == 0 ? 0.0 : 0.4 * std::max(0, i - 30)) + jx << ","
          << (id % 5) + turn + jy << "\n";
    }
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct World {
  fs::path d;
  std::string data, map, model, mlp;
};

// Lanes, a CLiFF-map of the training persons, a map-conditioned mixture forecaster trained with
// that map (in sub/, as calibrate writes it next to its config) and the map-free MLP.
const World& world() {
  static const World w = [] {
    World x;
    x.d = lhmp::test::tmpDir("lhmp_pool_");
    fs::create_directories(x.d / "sub");
    writeLanes(x.d / "lanes.csv");
    x.data = " --data " + (x.d / "lanes.csv").string() + " --data-format csv";
    x.map = (x.d / "M.lhmp").string();
    x.model = (x.d / "sub" / "f.lhmpf").string();
    x.mlp = (x.d / "sub" / "mlp.lhmpf").string();
    const auto b = run("build --type cliff" + x.data + " --persons train --quiet --out " + x.map);
    EXPECT_EQ(b.status, 0) << b.output;
    const auto f = run("train-forecaster" + x.data + " --persons train --map " + x.map +
                       " --epochs 3 --threads 2 --quiet --out " + x.model);
    EXPECT_EQ(f.status, 0) << f.output;
    const auto m = run("train-forecaster --kind mlp" + x.data +
                       " --persons train --epochs 2 --threads 2 --quiet --out " + x.mlp);
    EXPECT_EQ(m.status, 0) << m.output;
    return x;
  }();
  return w;
}

// The 2.5 Hz protocol (the model's, derived from the data) with extra lines.
fs::path config(const std::string& name, const std::string& predictor_lines,
                const std::string& forecaster_lines) {
  const fs::path p = world().d / "sub" / name;
  std::ofstream(p) << "predictor:\n  dt_s: 0.4\n  horizon_s: 12\n  num_rollouts: 20\n"
                   << "  no_information: constant_velocity\n"
                   << predictor_lines
                   << "evaluation:\n  observe_points: 8\n  horizons_s: [4.8, 12]\n"
                      "  horizon_tolerance_s: 0.1\n  point_prediction: geometric_median\n"
                   << (forecaster_lines.empty() ? "" : "forecaster:\n" + forecaster_lines);
  return p;
}

TEST(PoolCli, AConfigServesThePoolTheForecasterAndTheOverrides) {
  const World& w = world();
  const auto P = config("pool.yaml", "  type: pool\n",
                        "  model: f.lhmpf\n  pool_share: 0.25\n");  // relative to sub/
  const std::string test = w.data + " --persons test --start-stride 4 --quiet";
  const auto json = (w.d / "pool.json").string();
  const auto r = run("predict --map " + w.map + test + " --config " + P.string() + " --json " +
                     json + " --csv " + (w.d / "pool.csv").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = readJson(json);
  EXPECT_EQ(j["predictor"], "pool");
  EXPECT_EQ(j["config"]["predictor"]["type"], "pool");
  EXPECT_EQ(j["config"]["forecaster"]["model"], "f.lhmpf");
  EXPECT_DOUBLE_EQ(j["config"]["forecaster"]["pool_share"].get<double>(), 0.25);
  // The point prediction is the forecaster's own (pool_point model).
  EXPECT_EQ(j["config"]["evaluation"]["point_prediction"], "model");
  const int n = j["evaluated"].get<int>();
  ASSERT_GT(n, 0);
  EXPECT_EQ(j["rollouts"].get<int>(), 20 * n);
  // 5 of the 20 are the forecaster's draws (no map density), the other 15 the sampler's (a map
  // density wherever the map answered).
  {
    std::ifstream csv(w.d / "pool.csv");
    std::string line;
    std::getline(csv, line);
    int forecaster_rows = 0, sampler_rows = 0, sampler_densities = 0;
    std::set<int> windows;
    while (std::getline(csv, line)) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
      ASSERT_GE(f.size(), 8u);
      windows.insert(std::stoi(f[1]));
      const int rollout = std::stoi(f[2]);
      (rollout < 5 ? forecaster_rows : sampler_rows)++;
      if (rollout < 5)
        ASSERT_EQ(f[7], "") << line;
      else
        sampler_densities += f[7].empty() ? 0 : 1;
    }
    EXPECT_EQ(windows.size(), static_cast<std::size_t>(n));
    EXPECT_GT(forecaster_rows, 0);
    EXPECT_EQ(sampler_rows, 3 * forecaster_rows);
    EXPECT_GT(sampler_densities, 0);
  }
  // Deterministic for a seed.
  const auto again = run("predict --map " + w.map + test + " --config " + P.string() + " --json " +
                         (w.d / "again.json").string() + " --csv " + (w.d / "again.csv").string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(slurp(w.d / "pool.csv"), slurp(w.d / "again.csv"));
  EXPECT_EQ(readJson(w.d / "again.json")["horizons"], j["horizons"]);
  // pool_point rollouts: the config's rule over the pooled rollouts.
  const auto R = config("poolr.yaml", "  type: pool\n",
                        "  model: f.lhmpf\n  pool_share: 0.25\n  pool_point: rollouts\n");
  ASSERT_EQ(run("predict --map " + w.map + test + " --config " + R.string() + " --json " +
                (w.d / "poolr.json").string())
                .status,
            0);
  EXPECT_EQ(readJson(w.d / "poolr.json")["config"]["evaluation"]["point_prediction"],
            "geometric_median");
  EXPECT_EQ(readJson(w.d / "poolr.json")["horizons"][0]["ade_min_k"],
            j["horizons"][0]["ade_min_k"]);  // the same rollouts, another point
  // --predictor overrides the type: the noisy-CVM check of a calibrated config, the sampler,
  // and the forecaster alone from the config's model.
  const auto cvm = run("predict --predictor cvm" + test + " --config " + P.string() + " --json " +
                       (w.d / "cvm.json").string());
  ASSERT_EQ(cvm.status, 0) << cvm.output;
  EXPECT_EQ(readJson(w.d / "cvm.json")["predictor"], "cvm");
  EXPECT_EQ(readJson(w.d / "cvm.json")["config"]["predictor"]["type"], "cvm");
  const auto mod = run("predict --predictor mod --map " + w.map + test + " --config " + P.string() +
                       " --json " + (w.d / "mod.json").string());
  ASSERT_EQ(mod.status, 0) << mod.output;
  EXPECT_EQ(readJson(w.d / "mod.json")["config"]["evaluation"]["point_prediction"],
            "geometric_median");
  const auto fc = run("predict --predictor forecaster --map " + w.map + test + " --config " +
                      P.string() + " --json " + (w.d / "fc.json").string());
  ASSERT_EQ(fc.status, 0) << fc.output;
  EXPECT_EQ(readJson(w.d / "fc.json")["rollouts"].get<int>(), 20 * n);
  // predictor.type forecaster from the config alone, with the point rule the config names (the
  // forecaster's own point forecast, model, only where a config leaves the key at its default).
  const auto F = config("fc.yaml", "  type: forecaster\n", "  model: f.lhmpf\n");
  const auto fc2 = run("predict --map " + w.map + test + " --config " + F.string() + " --json " +
                       (w.d / "fc2.json").string());
  ASSERT_EQ(fc2.status, 0) << fc2.output;
  EXPECT_EQ(readJson(w.d / "fc2.json")["horizons"], readJson(w.d / "fc.json")["horizons"]);
  EXPECT_EQ(readJson(w.d / "fc2.json")["config"]["evaluation"]["point_prediction"],
            "geometric_median");
}

TEST(PoolCli, TheMapCheckAcceptsAMapOfTheSameTypeOnlyWhenAsked) {
  const World& w = world();
  const std::string other = (w.d / "other.lhmp").string();
  ASSERT_EQ(run("build --type cliff" + w.data + " --quiet --out " + other).status, 0);
  const std::string test = w.data + " --persons test --start-stride 4";
  const auto H = config("hash.yaml", "  type: forecaster\n", "  model: f.lhmpf\n");
  const auto byHash = run("predict --map " + other + test + " --config " + H.string() + " --json " +
                          (w.d / "h.json").string());
  EXPECT_NE(byHash.status, 0);
  EXPECT_THAT(byHash.output, HasSubstr("must be the map the forecaster was trained with"));
  const auto T =
      config("type.yaml", "  type: forecaster\n", "  model: f.lhmpf\n  map_check: type\n");
  const auto byType = run("predict --map " + other + test + " --config " + T.string() + " --json " +
                          (w.d / "t.json").string());
  ASSERT_EQ(byType.status, 0) << byType.output;
  EXPECT_THAT(byType.output, HasSubstr("is not the map"));
  EXPECT_THAT(byType.output, HasSubstr("forecaster.map_check = type accepts any"));
  // Another map type is refused either way.
  const std::string nemo = kSrc + "/tests/data/nemo_v1_tiny.nemo";
  const auto wrong = run("predict --map " + nemo + test + " --config " + T.string() + " --json " +
                         (w.d / "w.json").string());
  EXPECT_NE(wrong.status, 0);
  EXPECT_THAT(wrong.output, HasSubstr("--map = " + nemo + "; must be a "));
  EXPECT_THAT(wrong.output, HasSubstr("forecaster.map_check = type"));
}

TEST(PoolCli, BadConfigsAndFlagsAreRefusedNamingFileLineAndKey) {
  const World& w = world();
  const std::string test = w.data + " --persons test --json " + (w.d / "x.json").string();
  auto fails = [&](const std::string& args, const std::string& what) {
    const auto r = run(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_THAT(r.output, HasSubstr(what)) << args;
    EXPECT_THAT(r.output, Not(HasSubstr("terminate called"))) << args;
  };
  const auto missing = config("missing.yaml", "  type: pool\n", "  model: nope.lhmpf\n");
  fails("predict --map " + w.map + test + " --config " + missing.string(),
        missing.string() + ":13: forecaster.model = 'nope.lhmpf'; no such file (" +
            (w.d / "sub" / "nope.lhmpf").string() + ", relative to the config's directory)");
  const auto dir = config("dir.yaml", "  type: pool\n", "  model: " + w.d.string() + "\n");
  fails("predict --map " + w.map + test + " --config " + dir.string(),
        dir.string() + ":13: forecaster.model = '" + w.d.string() +
            "'; a directory, not a model file");
  const auto nomodel = config("nomodel.yaml", "  type: forecaster\n", "");
  fails("predict --map " + w.map + test + " --config " + nomodel.string(),
        nomodel.string() + ":6: predictor.type = 'forecaster'; needs forecaster.model");
  fails("predict --predictor pool --map " + w.map + test + " --config " + nomodel.string(),
        "--predictor pool needs --forecaster F.lhmpf (or forecaster.model in --config)");
  const auto pool = config("p.yaml", "  type: pool\n", "  model: f.lhmpf\n");
  fails("predict" + test + " --config " + pool.string(), "predictor.type = 'pool' needs --map");
  const auto mlp = config("mlp.yaml", "  type: pool\n", "  model: mlp.lhmpf\n");
  fails("predict --map " + w.map + test + " --config " + mlp.string(),
        "needs the map-conditioned mixture forecaster, " + w.mlp + " is the map-free MLP");
  const auto dt = (w.d / "sub" / "dt.yaml");
  std::ofstream(dt) << "predictor:\n  type: forecaster\nforecaster:\n  model: f.lhmpf\n";
  fails("predict --map " + w.map + test + " --config " + dt.string(),
        dt.string() + ": predictor.dt_s = 1; must be the model's 0.4");
  const auto obs = config("obs.yaml", "  type: forecaster\n", "  model: f.lhmpf\n");
  {
    std::string text = slurp(obs);
    text.replace(text.find("observe_points: 8"), 17, "observe_points: 6");
    std::ofstream(obs) << text;
  }
  fails("predict --map " + w.map + test + " --config " + obs.string(),
        obs.string() + ":8: evaluation.observe_points = 6; must be the model's 8");
  const auto share = config("share.yaml", "  type: pool\n", "  model: f.lhmpf\n  pool_share: 1\n");
  fails("predict --map " + w.map + test + " --config " + share.string(),
        share.string() + ":14: forecaster.pool_share = 1; must be in (0, 1)");
  const auto sampler = config("mod.yaml", "", "");
  fails("predict --map " + w.map + " --forecaster " + w.model + test + " --config " +
            sampler.string(),
        "--forecaster is read by --predictor forecaster only (or --predictor pool); the config "
        "sets predictor.type = 'mod'");
  fails("predict --predictor grid --map " + w.map + test,
        "--predictor = 'grid'; known: mod, cvm, forecaster, pool");
  const auto cvm = config("cvm.yaml", "  type: cvm\n", "");
  const auto ok = run("predict" + test + " --config " + cvm.string() + " --quiet");
  EXPECT_EQ(ok.status, 0) << ok.output;  // type cvm needs no map
  EXPECT_EQ(readJson(w.d / "x.json")["predictor"], "cvm");
}

// lhmp calibrate's step 7 on a small recording: the forecaster is trained (epochs with ETA), the
// forecaster and the pools are scored with J beside the sampler, the choice is printed, and
// `lhmp predict --map M --config P.yaml` serves what it wrote; --no-forecaster skips it all.
TEST(PoolCli, CalibrateChoosesAmongTheSamplerTheForecasterAndThePools) {
  const World& w = world();
  const fs::path out = w.d / "cal" / "P.yaml";
  const auto cal = run("calibrate" + w.data + " --persons train --map-type cliff --threads 2" +
                       " --out " + out.string() + " --json " + (w.d / "cal.json").string());
  ASSERT_EQ(cal.status, 0) << cal.output;
  for (const char* what :
       {"7. the map-conditioned mixture forecaster", "forecaster epoch", "ETA",
        "sampler (steps 1-6): J ", "  forecaster (evaluation.point_prediction model): ADE ",
        "pool, forecaster.pool_share 0.5, forecaster.pool_point model (10 forecaster + 10 "
        "sampler rollouts)",
        "pool, forecaster.pool_share 0.25, forecaster.pool_point rollouts (5 forecaster + 15 "
        "sampler rollouts)",
        "pool, forecaster.pool_share 0.75, forecaster.pool_point model", "predictor.type = "})
    EXPECT_THAT(cal.output, HasSubstr(what)) << what;
  const auto j = readJson(w.d / "cal.json");
  const auto& c = j["config"];
  const fs::path model = out.string() + ".forecaster.lhmpf";
  const std::string type = c["predictor"].value("type", "mod");
  if (type == "mod") {
    EXPECT_FALSE(fs::exists(model));
    EXPECT_FALSE(c.contains("forecaster"));
  } else {
    EXPECT_TRUE(type == "forecaster" || type == "pool") << type;
    EXPECT_TRUE(fs::exists(model));
    EXPECT_EQ(c["forecaster"]["model"], "P.yaml.forecaster.lhmpf");
    EXPECT_EQ(c["forecaster"]["map_check"], "type");
  }
  EXPECT_THAT(cal.output, HasSubstr("predictor.type = " + type + ": "));
  // The chosen forecaster or pool's spread is then tried at three temperatures; a chosen one is
  // written and named in the choice's line, none is written otherwise.
  if (type != "mod") {
    for (const char* scale : {"0.85", "0.7", "0.55"})
      EXPECT_THAT(cal.output,
                  HasSubstr(std::string(", forecaster.spread_scale ") + scale + ": ADE "))
          << scale;
    if (c["forecaster"].contains("spread_scale")) {
      const double sc = c["forecaster"]["spread_scale"].get<double>();
      EXPECT_TRUE(sc == 0.85 || sc == 0.7 || sc == 0.55) << sc;
      EXPECT_THAT(cal.output, HasSubstr("forecaster.spread_scale = "));
    }
  } else {
    EXPECT_THAT(cal.output, Not(HasSubstr("forecaster.spread_scale")));
  }
  if (type == "forecaster") {  // the forecaster alone serves its own point forecast (the head)
    EXPECT_EQ(c["evaluation"]["point_prediction"], "model");
  }

  // Step 7 trains what lhmp train-forecaster trains by default (the L1 point head on) and scores
  // the forecaster alone with its own point forecast (point_prediction model): the CLI's default
  // model, trained on the map-training persons with calibrate's validation map, and served by
  // lhmp predict on the validation persons with point_prediction model, reproduces the line
  // calibrate printed. A calibrate that trained without the head, or scored the forecaster with
  // the sampler's geometric median, prints other numbers.
  EXPECT_THAT(cal.output, HasSubstr("gaussian density, an L1 point head"));
  {
    // The map-training persons: the training side (id % 10 != 0) less the validation persons
    // (id % 7 == 0, which --persons test --person-modulus 7 selects: no id up to 60 is both).
    const fs::path rest = w.d / "lanes_rest.csv";
    {
      std::ifstream in(w.d / "lanes.csv");
      std::ofstream o(rest);
      std::string line;
      std::getline(in, line);
      o << line << "\n";
      while (std::getline(in, line)) {
        const long id = std::stol(line.substr(line.find(',') + 1));
        if (id % 10 != 0 && id % 7 != 0) o << line << "\n";
      }
    }
    const std::string vmap = out.string() + ".validation.lhmp";
    const fs::path cli = w.d / "cal_cli.lhmpf";
    const auto tf =
        run("train-forecaster --data " + rest.string() + " --data-format csv --map " + vmap +
            " --config " + out.string() + " --seed 42 --threads 2 --quiet --out " +
            cli.string());  // calibrate's seed
    ASSERT_EQ(tf.status, 0) << tf.output;
    if (type != "mod") {
      // The model calibrate wrote is the CLI's default refitted on every training person with
      // the map lhmp build makes of them without a config (P.yaml.map.lhmp, byte for byte the
      // user's M.lhmp), byte for byte; the validation model above is not what it wrote.
      const std::string full = out.string() + ".map.lhmp";
      EXPECT_TRUE(slurp(full) == slurp(w.map)) << full << " differs from " << w.map;
      const fs::path refit = w.d / "cal_refit.lhmpf";
      const auto tr =
          run("train-forecaster" + w.data + " --persons train --map " + full + " --config " +
              out.string() + " --seed 42 --threads 2 --quiet --out " + refit.string());
      ASSERT_EQ(tr.status, 0) << tr.output;
      EXPECT_TRUE(slurp(model) == slurp(refit)) << model << " differs from " << refit;
      EXPECT_FALSE(slurp(model) == slurp(cli));
      EXPECT_THAT(cal.output, HasSubstr("refit: the map on all given persons"));
    } else {
      EXPECT_FALSE(fs::exists(out.string() + ".map.lhmp"));
    }
    std::string text = slurp(out);
    const auto at = text.find("\n  point_prediction: ");
    ASSERT_NE(at, std::string::npos) << text;
    text.replace(at, text.find('\n', at + 1) - at, "\n  point_prediction: model");
    // The unscaled forecaster alone (a chosen forecaster.spread_scale is calibrate's last stage).
    if (const auto sc = text.find("\n  spread_scale: "); sc != std::string::npos)
      text.erase(sc, text.find('\n', sc + 1) - sc);
    const fs::path pm = w.d / "cal" / "P_model.yaml";
    std::ofstream(pm) << text;
    const std::string val = " --data " + (w.d / "lanes.csv").string() +
                            " --data-format csv --persons test --person-modulus 7" +
                            " --start-stride 4 --threads 2 --quiet";
    const auto fp =
        run("predict --predictor forecaster --forecaster " + cli.string() + " --map " + vmap + val +
            " --config " + pm.string() + " --json " + (w.d / "calval.json").string());
    ASSERT_EQ(fp.status, 0) << fp.output;
    const auto jv = readJson(w.d / "calval.json");
    EXPECT_EQ(jv["config"]["evaluation"]["point_prediction"], "model");
    // Calibrate's score line of a run: the means over the horizons with windows.
    const auto scoreLine = [](const nlohmann::json& runj) {
      double ade = 0, min_ade = 0, nll = 0, c50 = 0, c90 = 0;
      int used = 0;
      for (const auto& h : runj["horizons"]) {
        if (h["n"].get<int>() == 0) continue;
        ade += h["ade_mean"].get<double>();
        min_ade += h["ade_min_k"].get<double>();
        nll += h["kde_nll_mean"].get<double>();
        c50 += h["kde_coverage_50"].get<double>();
        c90 += h["kde_coverage_90"].get<double>();
        ++used;
      }
      EXPECT_GT(used, 0);
      char line[200];
      std::snprintf(line, sizeof line,
                    "ADE %.3f m, minADE %.3f m, KDE-NLL %.3f, in 50/90 %% %.3f / %.3f, J ",
                    ade / used, min_ade / used, nll / used, c50 / used, c90 / used);
      return std::string(line);
    };
    EXPECT_THAT(cal.output,
                HasSubstr("  forecaster (evaluation.point_prediction model): " + scoreLine(jv)));
    if (type != "mod") {  // the config as written, with the validation model and map, on the
                          // validation windows, scores as printed
      const auto sp =
          run("predict --map " + vmap + " --forecaster " + cli.string() + val + " --config " +
              out.string() + " --json " + (w.d / "calval_served.json").string());
      ASSERT_EQ(sp.status, 0) << sp.output;
      const auto js = readJson(w.d / "calval_served.json");
      EXPECT_EQ(js["predictor"], type);
      EXPECT_THAT(cal.output, HasSubstr(scoreLine(js)));
      if (type == "forecaster" && !c["forecaster"].contains("spread_scale")) {
        EXPECT_EQ(js["horizons"], jv["horizons"]);
      }
    }
  }
  // The config calibrate wrote is served with the user's map (built on all training persons) and
  // the noisy CVM check of the same config stays the calibrated CVM.
  const std::string test = w.data + " --persons test --start-stride 4 --quiet";
  const auto p = run("predict --map " + w.map + test + " --config " + out.string() + " --json " +
                     (w.d / "served.json").string());
  ASSERT_EQ(p.status, 0) << p.output;
  EXPECT_EQ(readJson(w.d / "served.json")["predictor"], type);
  const auto cvm = run("predict --predictor cvm" + test + " --config " + out.string() + " --json " +
                       (w.d / "calcvm.json").string());
  ASSERT_EQ(cvm.status, 0) << cvm.output;
  EXPECT_EQ(readJson(w.d / "calcvm.json")["config"]["evaluation"]["point_prediction"],
            c["evaluation"]["point_prediction"]);

  // --no-forecaster: the sampler's config alone, no model.
  const fs::path plain = w.d / "plain" / "P.yaml";
  const auto no = run("calibrate" + w.data + " --persons train --map-type cliff --threads 2" +
                      " --no-forecaster --out " + plain.string());
  ASSERT_EQ(no.status, 0) << no.output;
  EXPECT_THAT(no.output, Not(HasSubstr("7. the map-conditioned")));
  EXPECT_FALSE(fs::exists(plain.string() + ".forecaster.lhmpf"));
  const std::string text = slurp(plain);
  EXPECT_THAT(text, Not(HasSubstr("\n  type:")));
  EXPECT_THAT(text, Not(HasSubstr("\nforecaster:")));
  // The sampler's settings are those of the full run (step 7 changes nothing before it; where the
  // forecaster alone is chosen, its config names point_prediction model, the forecaster's own
  // point forecast, which --predictor mod reads as the mean: the sampler's rule is put back).
  std::string full = slurp(out);
  if (type == "forecaster") {
    const std::string key = "\n  point_prediction: ";
    const auto at = full.find(key), pa = text.find(key);
    ASSERT_NE(at, std::string::npos) << full;
    ASSERT_NE(pa, std::string::npos) << text;
    full.replace(at, full.find('\n', at + 1) - at, text.substr(pa, text.find('\n', pa + 1) - pa));
  }
  EXPECT_EQ(full.find("\n  point_prediction: model\n"), std::string::npos);
  const fs::path full_p = w.d / "cal" / "P_sampler.yaml";
  std::ofstream(full_p) << full;
  const auto jp = run("predict --predictor mod --map " + w.map + test + " --config " +
                      plain.string() + " --json " + (w.d / "plain.json").string());
  const auto jf = run("predict --predictor mod --map " + w.map + test + " --config " +
                      full_p.string() + " --json " + (w.d / "full.json").string());
  ASSERT_EQ(jp.status, 0) << jp.output;
  ASSERT_EQ(jf.status, 0) << jf.output;
  EXPECT_EQ(readJson(w.d / "plain.json")["horizons"], readJson(w.d / "full.json")["horizons"]);
}

// The final outputs of calibrate (the refitted forecaster, the config naming it, the JSON) are
// all or none: a JSON that cannot be written leaves the config and the model that stood under
// their names as they were, and no temporary behind (the config had been replaced before the
// JSON failed, and could then name a model of another run).
TEST(PoolCli, CalibrateFinalOutputsAreAllOrNone) {
  if (!fs::is_character_file("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const World& w = world();
  const fs::path dir = w.d / "cal_batch";
  fs::create_directories(dir);
  const fs::path out = dir / "P.yaml";
  const fs::path model = out.string() + ".forecaster.lhmpf";
  {
    std::ofstream(out) << "# the user's config\n";
    std::ofstream(model) << "the user's model\n";
  }
  const auto cal = run("calibrate" + w.data + " --persons train --map-type cliff --threads 2" +
                       " --out " + out.string() + " --json /dev/full");
  EXPECT_NE(cal.status, 0) << cal.output;
  EXPECT_THAT(cal.output, HasSubstr("/dev/full: cannot write: No space left on device"));
  EXPECT_THAT(cal.output, HasSubstr("predictor.type = "));  // it ran to the end
  EXPECT_TRUE(slurp(out) == "# the user's config\n") << out << " was replaced";
  EXPECT_TRUE(slurp(model) == "the user's model\n") << model << " was replaced";
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace
