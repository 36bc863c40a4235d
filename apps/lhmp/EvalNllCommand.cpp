// lhmp eval-nll: scores a map on test samples by negative log-likelihood
// (docs/math.md, "NLL evaluation protocol").

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::app {
namespace {

struct EvalNllArgs {
  MapArgs map;
  DataArgs data;
  RunArgs run;
  std::string json_path;
  std::string per_sample_path;
  double utc_offset_h = NAN;
  std::vector<int> exclude_hours;
};

nlohmann::json toJson(const eval::NllSummary& s) {
  return {{"n", s.n},
          {"nll_mean", s.nll_mean},
          {"nll_std", s.nll_std},
          {"not_found", s.not_found},
          {"time_fallback", s.time_fallback}};
}

int localHour(double t_s, double offset_h) {
  double local = std::fmod(t_s + 3600.0 * offset_h, 86400.0);
  if (local < 0) local += 86400.0;
  return static_cast<int>(local / 3600.0);
}

void run(const EvalNllArgs& a) {
  if (!std::isnan(a.utc_offset_h) && std::abs(a.utc_offset_h) > 24)
    throw InvalidArgument("--utc-offset-h = " + io::formatDouble(a.utc_offset_h) +
                          "; must be within [-24, 24]");
  if (!a.exclude_hours.empty() && std::isnan(a.utc_offset_h))
    throw InvalidArgument("--exclude-hours needs --utc-offset-h (local hours are meant)");
  for (int h : a.exclude_hours)
    if (h < 0 || h > 23)
      throw InvalidArgument("--exclude-hours: " + std::to_string(h) + "; must be 0..23");
  const auto t0 = std::chrono::steady_clock::now();
  const auto map = a.map.load();
  Dataset data = a.data.loadSamples();  // the trajectories are not needed for scoring
  std::size_t excluded_by_time = 0;
  if (!a.exclude_hours.empty()) {
    const std::set<int> ex(a.exclude_hours.begin(), a.exclude_hours.end());
    std::vector<VelocitySample> kept;
    for (const auto& s : data.samples)
      if (ex.count(localHour(s.t_s, a.utc_offset_h)))
        ++excluded_by_time;
      else
        kept.push_back(s);
    data.samples = std::move(kept);
  }
  info() << "eval-nll: " << data.samples.size() << " samples, map " << a.map.path << " ("
         << map->typeName() << ")\n";
  const auto t1 = std::chrono::steady_clock::now();
  const auto scores = eval::scoreSamples(*map, data.samples, a.run.threads);
  const auto t2 = std::chrono::steady_clock::now();
  const auto summary = eval::summarise(scores);

  nlohmann::json j = toJson(summary);
  j["excluded"] = data.excluded_by_bounds;
  j["excluded_by_persons"] = data.excluded_by_persons;
  j["excluded_by_time"] = excluded_by_time;
  if (a.data.time_block_s) {
    j["excluded_by_time_blocks"] = data.excluded_by_time_blocks;
    j["time_blocks"] = {{"block_s", *a.data.time_block_s},
                        {"block_modulus", a.data.block_modulus},
                        {"side", a.data.block_side}};
  }
  j["map"] = a.map.path;
  j["map_type"] = map->typeName();
  j["data"] = a.data.files;
  j["persons"] = a.data.persons;
  if (!a.data.bounds.empty()) j["bounds"] = a.data.bounds;
  j["load_s"] = std::chrono::duration<double>(t1 - t0).count();
  j["score_s"] = std::chrono::duration<double>(t2 - t1).count();
  if (summary.time_fallback > 0) {
    std::vector<bool> covered(scores.size());
    for (std::size_t i = 0; i < scores.size(); ++i) covered[i] = scores[i].time_covered;
    j["time_covered"] = toJson(eval::summarise(scores, covered));
    j["time_fallback_note"] =
        "samples at times with no map of their own were scored with the nearest interval's map";
  }
  if (!std::isnan(a.utc_offset_h)) {
    std::map<int, std::vector<bool>> masks;
    for (std::size_t i = 0; i < scores.size(); ++i) {
      auto& m = masks[localHour(data.samples[i].t_s, a.utc_offset_h)];
      if (m.empty()) m.assign(scores.size(), false);
      m[i] = true;
    }
    nlohmann::json hours = nlohmann::json::array();
    for (const auto& [h, m] : masks) {
      auto hj = toJson(eval::summarise(scores, m));
      hj["hour"] = h;
      hours.push_back(hj);
    }
    j["utc_offset_h"] = a.utc_offset_h;
    j["by_local_hour"] = hours;
  }
  writeJson(a.json_path, j.dump(2));
  if (!a.per_sample_path.empty()) {
    std::string csv = "t,person_id,x,y,speed,heading,nll\n";
    csv.reserve(64 * scores.size());
    for (std::size_t i = 0; i < scores.size(); ++i) {
      const auto& s = data.samples[i];
      csv += io::formatDouble(s.t_s) + "," + std::to_string(s.person_id) + "," +
             io::formatDouble(s.x_m) + "," + io::formatDouble(s.y_m) + "," +
             io::formatDouble(s.speed_mps) + "," + io::formatDouble(s.heading_rad) + "," +
             io::formatDouble(scores[i].nll) + "\n";
    }
    io::writeFileAtomically(a.per_sample_path, csv);
  }
  std::cout << "n = " << summary.n << ", NLL = " << summary.nll_mean << " ± " << summary.nll_std
            << ", not found = " << summary.not_found << ", excluded = " << data.excluded_by_bounds;
  if (summary.time_fallback) std::cout << ", time fallback = " << summary.time_fallback;
  std::cout << "\nwrote " << a.json_path << "\n";
}

}  // namespace

void addEvalNllCommand(CLI::App& app) {
  auto args = std::make_shared<EvalNllArgs>();
  auto* cmd = app.add_subcommand("eval-nll", "Score a map by NLL of test velocities");
  cmd->footer(
      "Example:\n  lhmp eval-nll --map $LHMP_DATA_DIR/atc/mods/cliff_map_20121024_full_day.csv \\\n"
      "    --data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/*_test.csv.gz \\\n"
      "    --bounds -60 80 -40 20 --json nll.json");
  args->map.add(*cmd);
  args->data.add(*cmd);
  args->run.add(*cmd);
  cmd->add_option("--json", args->json_path, "Summary JSON output")->required();
  cmd->add_option("--per-sample", args->per_sample_path,
                  "Per-sample CSV (t, person_id, x, y, speed, heading, nll), input order");
  addChecked(*cmd, "--utc-offset-h", args->utc_offset_h,
             "Add a breakdown by local hour (local = UTC + offset; ATC: 9)", Rule::closed(-24, 24));
  addChecked(*cmd, "--exclude-hours", args->exclude_hours,
             "Leave out samples of these local hours (needs --utc-offset-h)",
             Rule::closedOpen(0, 24));
  cmd->callback([args] { run(*args); });
}

}  // namespace lhmp::app
