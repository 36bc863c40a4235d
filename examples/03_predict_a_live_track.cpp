// Example 3: predict where a person walks while their track comes in, one observed position at a
// time (docs/predictor.md), and save the rollouts.
//
//   build/examples/03_predict_a_live_track MAP TEST_FILE predictions.csv
//   with MAP = data/atc/cliff_map_20121024_full_day.csv
//   and TEST_FILE = data/atc/atc-1024-20_test.csv.gz
//
// A tracker delivers positions as they arrive; we keep the last few, estimate the current velocity
// from them, and after every new position roll out k futures on the map of dynamics plus one point
// prediction (the most likely rollout). Here the "tracker" replays the first long track of a
// recording.

#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <vector>

#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Predictor.hpp"

namespace lp = lhmp::predictor;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: " << argv[0] << " MAP_FILE ATC_CSV OUT_CSV\n";
    return 2;
  }
  try {
    // 1. The map and the predictor: 5 rollouts of 20 s in 1 s steps (the other options keep
    //    their defaults, the CLiFF-LHMP method).
    const auto map = lhmp::io::loadMap(argv[1]);
    lp::PredictorOptions options;
    options.horizon_s = 20.0;
    options.num_rollouts = 5;
    const lp::MoDPredictor predictor(map, options);
    const int steps = options.numSteps();

    // 2. A track to replay: the first person with at least 30 positions (1 Hz).
    lhmp::io::DataOptions data_options;
    data_options.bounds = lhmp::Bounds{-60, 80, -40, 20};
    const lhmp::Dataset data = lhmp::io::loadDataset({argv[2]}, data_options);
    const lhmp::Trajectory* track = nullptr;
    for (const auto& t : data.trajectories)
      if (t.points.size() >= 30) {
        track = &t;
        break;
      }
    if (!track) throw lhmp::InvalidArgument(std::string(argv[2]) + ": no track of 30 positions");

    std::string csv = "observed_t,rollout,step,t,x,y\n";  // rollout -1: the point prediction
    char line[160];

    // 3. The live loop: one position arrives, the window slides, we predict again.
    constexpr std::size_t kWindow = 4;  // positions used for the current velocity
    std::deque<lhmp::TrajectoryPoint> window;
    lhmp::Rng rng(42);  // one generator we own, passed to every prediction
    double fde_sum = 0.0;
    int fde_n = 0;
    for (std::size_t i = 0; i < 25; ++i) {
      window.push_back(track->points[i]);
      if (window.size() > kWindow) window.pop_front();
      if (window.size() < kWindow) continue;  // not enough history yet

      const std::vector<lhmp::TrajectoryPoint> observed(window.begin(), window.end());
      const lp::StartState start = lp::estimateStartState(observed, options.velocity_sigma_steps);
      const lp::Prediction prediction = predictor.predict(start, rng);
      const lp::PointPath point =
          lp::pointPrediction(prediction, steps, lp::PointPrediction::kSampledDensity);

      for (std::size_t r = 0; r < prediction.rollouts.size(); ++r)
        for (std::size_t s = 0; s < prediction.rollouts[r].points.size(); ++s) {
          const auto& p = prediction.rollouts[r].points[s];
          std::snprintf(line, sizeof line, "%.3f,%zu,%zu,%.3f,%.3f,%.3f\n", start.t_s, r, s + 1,
                        p.t_s, p.x_m, p.y_m);
          csv += line;
        }
      for (int s = 0; s < steps; ++s) {
        std::snprintf(line, sizeof line, "%.3f,-1,%d,%.3f,%.3f,%.3f\n", start.t_s, s + 1,
                      start.t_s + (s + 1) * options.dt_s, point.positions[s].x(),
                      point.positions[s].y());
        csv += line;
      }

      // 4. Once the future is known (this is a replay), the final displacement error at 20 s.
      const auto truth = lp::interpolatePosition(track->points, start.t_s + options.horizon_s, 0.1);
      const Eigen::Vector2d end = point.positions.back();
      std::printf(
          "t = %.0f: at (%.1f, %.1f) walking %.2f m/s, heading %.0f deg; in %.0f s at "
          "(%.1f, %.1f)",
          start.t_s, start.x_m, start.y_m, start.speed_mps, start.heading_rad * 180.0 / M_PI,
          options.horizon_s, end.x(), end.y());
      if (truth) {
        const double fde = (end - *truth).norm();
        fde_sum += fde;
        ++fde_n;
        std::printf(", truth (%.1f, %.1f), FDE %.2f m", truth->x(), truth->y(), fde);
      }
      std::printf("\n");
    }
    lhmp::io::writeFileAtomically(argv[3], csv);  // temp file + rename
    std::printf("person %lld: %d predictions, mean FDE at %.0f s = %.2f m; rollouts in %s\n",
                static_cast<long long>(track->person_id), fde_n, options.horizon_s,
                fde_n ? fde_sum / fde_n : NAN, argv[3]);
  } catch (const lhmp::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
