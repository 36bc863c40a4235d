// What `lhmp predict` writes, from the report library: the summary JSON's keys and values, the
// CSVs' shapes, the horizon curves and their errors, on straight walkers that constant velocity
// predicts exactly (ADE 0 at every horizon, hand-derived).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Report.hpp"

namespace lhmp::predictor {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// n walkers at 1 m/s along +x (person i at y = i), 70 points at 1 Hz.
std::vector<Trajectory> walkers(int n) {
  std::vector<Trajectory> ts;
  for (int i = 0; i < n; ++i) {
    Trajectory t;
    t.person_id = 100 + i;
    for (int k = 0; k < 70; ++k) t.points.push_back({double(k), double(k), double(i), 1.0, 0.0});
    ts.push_back(t);
  }
  return ts;
}

struct Fixture {
  PredictConfig cfg;
  std::vector<Trajectory> data = walkers(3);
  EvaluationRun run;
  Fixture() {
    const ConstantVelocityPredictor cvm(cfg.predictor);
    run = evaluatePredictor(cvm, data, cfg.evaluation, 7, 1, /*keep_predictions=*/true);
  }
};

TEST(Report, SummaryJsonCarriesTheScoresCountsAndEffectiveConfig) {
  Fixture f;
  RunContext ctx;
  ctx.predictor = "cvm";
  ctx.data_files = {"a.csv"};
  ctx.seed = 7;
  ctx.threads = 1;
  const auto j = nlohmann::json::parse(summaryJson(f.run, f.cfg, ctx));
  ASSERT_EQ(j["horizons"].size(), f.cfg.evaluation.horizons_s.size());
  for (const auto& h : j["horizons"]) {
    EXPECT_EQ(h["n"], 3);
    EXPECT_NEAR(h["ade_mean"].get<double>(), 0.0, 1e-9);
    EXPECT_NEAR(h["fde_mean"].get<double>(), 0.0, 1e-9);
    EXPECT_TRUE(h["by_point_prediction"].contains("medoid"));
  }
  EXPECT_EQ(j["horizons"][5]["horizon_s"], 60.0);
  EXPECT_EQ(j["point_prediction"], toString(f.cfg.evaluation.point_prediction));
  EXPECT_TRUE(j["map"].is_null());
  EXPECT_TRUE(j["map_type"].is_null());
  EXPECT_TRUE(j["occupancy"].is_null());
  EXPECT_FALSE(j.contains("bounds"));
  EXPECT_EQ(j["evaluated"], 3);
  EXPECT_EQ(j["rollouts"], 3);
  EXPECT_EQ(j["seed"], 7);
  EXPECT_EQ(j["config"]["predictor"]["dt_s"], f.cfg.predictor.dt_s);
  EXPECT_EQ(j["config"]["evaluation"]["observe_points"], f.cfg.evaluation.observe_points);
  EXPECT_EQ(j["config"]["cvm"]["rollouts"], 1);
  EXPECT_EQ(nlohmann::json::parse(configJson(f.cfg)), j["config"]);
}

TEST(Report, CsvsHaveOneRowPerRolloutPointAndPerTrajectoryHorizon) {
  Fixture f;
  const std::string rollouts = rolloutsCsv(f.run, f.cfg);
  std::istringstream in(rollouts);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "person_id,trajectory_index,rollout,step,t_s,x_m,y_m,log_density,"
            "executed_log_density,most_likely");
  std::size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, f.run.rollout_points);
  // Person 100's first predicted point: start (3, 0) at t = 3 plus one step of 1 m/s along x.
  EXPECT_THAT(rollouts, HasSubstr("\n100,0,0,1,4,4,0,,,1\n"));

  const std::string per = perTrajectoryCsv(f.run, f.cfg);
  EXPECT_EQ(std::count(per.begin(), per.end(), '\n'), 1 + 3 * 6);
  EXPECT_THAT(per, HasSubstr("\n101,1,60,1,0,0,0,0,0,"));
}

TEST(Report, HorizonCurvesReadSummariesAndNameBadFiles) {
  Fixture f;
  const auto dir = fs::path(LHMP_BINARY_DIR) / "test_report_tmp";
  fs::create_directories(dir);
  const auto good = (dir / "s.json").string();
  io::writeFileAtomically(good, summaryJson(f.run, f.cfg, RunContext{}));
  const auto curve = horizonCurve(good, "fde");
  ASSERT_EQ(curve.size(), 7u);
  EXPECT_EQ(curve[0], std::make_pair(0.0, 0.0));
  EXPECT_EQ(curve[6].first, 60.0);
  const auto bad = (dir / "bad.json").string();
  io::writeFileAtomically(bad, "{\"horizons\": [{\"horizon_s\": 10}]}");
  try {
    horizonCurve(bad, "ade");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_THAT(e.what(), HasSubstr(bad + ": a horizon lacks a number horizon_s or ade_mean"));
  }
  EXPECT_THROW(horizonCurve(good, "nll"), InvalidArgument);
  // Not what lhmp predict writes (a probe, 2026-12-25): no horizon at all (an empty plot), a share
  // of 7 (drawn as 700 %), a horizon twice; unsorted horizons are drawn in order (a zigzag).
  const auto refusedWith = [&](const std::string& text, const std::string& metric,
                               const std::string& what) {
    io::writeFileAtomically(bad, text);
    try {
      horizonCurve(bad, metric);
      ADD_FAILURE() << text;
    } catch (const ParseError& e) {
      EXPECT_THAT(e.what(), HasSubstr(what)) << text;
    }
  };
  refusedWith("{\"horizons\": []}", "ade", "no horizon with a ade_mean to draw");
  refusedWith("{\"horizons\": [{\"horizon_s\": 10, \"kde_coverage_50\": 7}]}", "kde_coverage_50",
              "kde_coverage_50 = 7; not what lhmp predict writes (horizons > 0, shares in [0, 1])");
  refusedWith(
      "{\"horizons\": [{\"horizon_s\": 10, \"ade_mean\": 1}, {\"horizon_s\": 10, \"ade_mean\": "
      "2}]}",
      "ade", "horizon_s = 10 appears twice");
  io::writeFileAtomically(bad,
                          "{\"horizons\": [{\"horizon_s\": 20, \"ade_mean\": 2}, {\"horizon_s\": "
                          "10, \"ade_mean\": 1}]}");
  const auto sorted = horizonCurve(bad, "ade");
  ASSERT_EQ(sorted.size(), 3u);
  EXPECT_EQ(sorted[1], std::make_pair(10.0, 1.0));
  EXPECT_EQ(sorted[2], std::make_pair(20.0, 2.0));
  // minADE and KDE-NLL read their own keys; the KDE-NLL curve has no start point.
  const auto min_ade = horizonCurve(good, "min_ade");
  ASSERT_EQ(min_ade.size(), 7u);
  EXPECT_DOUBLE_EQ(min_ade[6].second, f.run.horizons[5].ade_min_k);
  const auto nll = horizonCurve(good, "kde_nll");
  ASSERT_EQ(nll.size(), 6u);
  EXPECT_EQ(nll[0].first, 10.0);
  EXPECT_DOUBLE_EQ(nll[5].second, f.run.horizons[5].kde_nll_mean);
  // The calibration curves: the shares inside the 50 / 90 % regions, no start point.
  const auto c90 = horizonCurve(good, "kde_coverage_90");
  ASSERT_EQ(c90.size(), 6u);
  EXPECT_DOUBLE_EQ(c90[5].second, f.run.horizons[5].kde_coverage_90);
  writeHorizonPlot({good}, {"a"}, "kde_coverage_50", "", (dir / "cov.png").string());
  EXPECT_TRUE(fs::exists(dir / "cov.png"));
  const auto png = (dir / "curves.png").string();
  writeHorizonPlot({good, good}, {"a", "b"}, "ade", "", png);
  EXPECT_TRUE(fs::exists(png));
  EXPECT_THROW(writeHorizonPlot({good}, {"a", "b"}, "ade", "", png), InvalidArgument);
}

TEST(Report, PredictionPictureNeedsKeptPredictions) {
  Fixture f;
  const auto dir = fs::path(LHMP_BINARY_DIR) / "test_report_tmp";
  fs::create_directories(dir);
  const auto png = (dir / "fan.png").string();
  fs::remove(png);
  writePredictionPng(png, f.run, f.data, f.cfg, nullptr, "cvm", 2);
  EXPECT_TRUE(fs::exists(png));
  EvaluationRun without = f.run;
  for (auto& r : without.trajectories) r.prediction.reset();
  EXPECT_THROW(writePredictionPng(png, without, f.data, f.cfg, nullptr, "cvm", 2), InvalidArgument);
}

}  // namespace
}  // namespace lhmp::predictor
