// lhmp eval-nll: scores a map on test samples by negative log-likelihood
// (docs/math.md, "NLL evaluation protocol").

#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/eval/Nll.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::app {
namespace {

namespace fs = std::filesystem;

struct EvalNllArgs {
  MapArgs map;
  DataArgs data;
  RunArgs run;
  std::string json_path;
  std::string per_sample_path;
  double utc_offset_h = NAN;
  std::vector<int> exclude_hours;
  std::size_t chunk_samples = std::size_t{1} << 14;  // hidden --chunk-samples (tests)
};

nlohmann::json toJson(const eval::NllSummary& s) {
  // A mean over no sample is no score: null (time_covered of a manifest that covers nothing
  // read as a perfect 0).
  const auto orNull = [&s](double v) { return s.n > 0 ? nlohmann::json(v) : nlohmann::json(); };
  return {{"n", s.n},
          {"nll_mean", orNull(s.nll_mean)},
          {"nll_std", orNull(s.nll_std)},
          {"not_found", s.not_found},
          {"time_fallback", s.time_fallback}};
}

int localHour(double t_s, double offset_h) {
  double local = std::fmod(t_s + 3600.0 * offset_h, 86400.0);
  if (local < 0) local += 86400.0;
  return static_cast<int>(local / 3600.0);
}

using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
// CPU seconds of the calling thread (the reading runs on it): unlike the wall time, this does not
// grow when other jobs share the cores.
double threadCpuSeconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The samples are read, filtered, scored and written in chunks of `chunk_samples` (memory does not
// hold the recording; docs/math.md "NLL evaluation protocol"); only the scores stay, 9 bytes a
// sample (eval::ScoreStream), for the summaries, which are exactly the whole-file ones.
void run(const EvalNllArgs& a) {
  if (!std::isnan(a.utc_offset_h) && std::abs(a.utc_offset_h) > 24)
    throw InvalidArgument("--utc-offset-h = " + io::formatDouble(a.utc_offset_h) +
                          "; must be within [-24, 24]");
  if (!a.exclude_hours.empty() && std::isnan(a.utc_offset_h))
    throw InvalidArgument("--exclude-hours needs --utc-offset-h (local hours are meant)");
  for (int h : a.exclude_hours)
    if (h < 0 || h > 23)
      throw InvalidArgument("--exclude-hours: " + std::to_string(h) + "; must be 0..23");
  const bool by_hour = !std::isnan(a.utc_offset_h);
  bool excluded_hour[24] = {};
  for (int h : a.exclude_hours) excluded_hour[h] = true;
  io::DataOptions data_options = a.data.options();
  data_options.trajectories = false;  // the trajectories are not needed for scoring

  const auto t0 = Clock::now();
  const auto map = a.map.load();
  const auto t1 = Clock::now();
  info() << "eval-nll: map " << a.map.path << " (" << map->typeName()
         << "), scoring the samples in chunks of " << a.chunk_samples << "\n";

  std::unique_ptr<AtomicFile> csv;  // the per-sample CSV, under its name once complete
  if (!a.per_sample_path.empty()) {
    csv = std::make_unique<AtomicFile>(a.per_sample_path);
    csv->write("t,person_id,x,y,speed,heading,nll\n");
  }
  eval::ScoreStream stream;
  std::size_t excluded_by_time = 0;
  std::vector<VelocitySample> kept;
  std::vector<eval::SampleNll> scores;
  std::string text;
  Clock::duration read_time{}, score_time{};
  double read_cpu_s = 0.0, cpu_mark = threadCpuSeconds();
  auto mark = Clock::now();
  const io::SampleCounts counts = io::forEachSample(
      a.data.files, data_options,
      [&](const VelocitySample* chunk, std::size_t n) {
        const auto t_in = Clock::now();
        read_time += t_in - mark;
        read_cpu_s += threadCpuSeconds() - cpu_mark;
        const VelocitySample* s = chunk;
        if (!a.exclude_hours.empty()) {
          kept.clear();
          for (std::size_t i = 0; i < n; ++i)
            if (excluded_hour[localHour(chunk[i].t_s, a.utc_offset_h)])
              ++excluded_by_time;
            else
              kept.push_back(chunk[i]);
          s = kept.data();
          n = kept.size();
        }
        scores.resize(n);
        const auto t_score = Clock::now();
        eval::scoreEach(
            *map, n, a.run.threads,
            [&](std::size_t i, double& x, double& y, double& t, Velocity& v) {
              x = s[i].x_m, y = s[i].y_m, t = s[i].t_s,
              v = Velocity{s[i].speed_mps, s[i].heading_rad};
            },
            [&](std::size_t i, const eval::SampleNll& r) { scores[i] = r; });
        score_time += Clock::now() - t_score;
        for (std::size_t i = 0; i < n; ++i)
          stream.add(scores[i], by_hour ? localHour(s[i].t_s, a.utc_offset_h) : 0);
        if (csv) {
          text.clear();
          for (std::size_t i = 0; i < n; ++i)
            text += io::formatDouble(s[i].t_s) + "," + std::to_string(s[i].person_id) + "," +
                    io::formatDouble(s[i].x_m) + "," + io::formatDouble(s[i].y_m) + "," +
                    io::formatDouble(s[i].speed_mps) + "," + io::formatDouble(s[i].heading_rad) +
                    "," + io::formatDouble(scores[i].nll) + "\n";
          csv->write(text);
        }
        cpu_mark = threadCpuSeconds();
        mark = Clock::now();
      },
      a.chunk_samples);
  read_time += Clock::now() - mark;
  read_cpu_s += threadCpuSeconds() - cpu_mark;
  const auto summary = stream.all();

  nlohmann::json j = toJson(summary);
  j["excluded"] = counts.excluded_by_bounds;
  j["excluded_by_persons"] = counts.excluded_by_persons;
  j["excluded_by_time"] = excluded_by_time;
  if (a.data.time_block_s) {
    j["excluded_by_time_blocks"] = counts.excluded_by_time_blocks;
    j["time_blocks"] = {{"block_s", *a.data.time_block_s},
                        {"block_modulus", a.data.block_modulus},
                        {"side", a.data.block_side}};
  }
  j["map"] = a.map.path;
  j["map_type"] = map->typeName();
  j["data"] = a.data.files;
  j["persons"] = a.data.persons;
  if (!a.data.bounds.empty()) j["bounds"] = a.data.bounds;
  // load_s: the map and the data, as before streaming. data_load_s: the wall time this thread
  // spends in io::forEachSample outside the per-chunk callback: opening each file, reading,
  // verifying (a .lhmpd's checksum, to its end) and selecting the samples, and filling the chunks;
  // not the map, nor what the callback does with a chunk (hour filter, scoring, summaries,
  // per-sample CSV). Nothing runs on other threads while it is counted.
  j["load_s"] = seconds(t1 - t0) + seconds(read_time);
  j["data_load_s"] = seconds(read_time);
  j["data_load_cpu_s"] = read_cpu_s;  // the same span in CPU time of the reading thread
  j["score_s"] = seconds(score_time);
  if (summary.time_fallback > 0) {
    j["time_covered"] = toJson(stream.timeCovered());
    j["time_fallback_note"] =
        "samples at times with no map of their own were scored with the nearest interval's map";
  }
  if (by_hour) {
    nlohmann::json hours = nlohmann::json::array();
    for (const auto& [h, hs] : stream.byLabel()) {
      auto hj = toJson(hs);
      hj["hour"] = h;
      hours.push_back(hj);
    }
    j["utc_offset_h"] = a.utc_offset_h;
    j["by_local_hour"] = hours;
  }
  // A mean over no sample is no score (it was written as NLL = 0, a perfect one).
  if (summary.n == 0)
    throw InvalidArgument(
        "eval-nll: no sample to score: " + std::to_string(counts.excluded_by_bounds) +
        " outside --bounds, " + std::to_string(counts.excluded_by_persons) +
        " of the other --persons side, " + std::to_string(excluded_by_time) +
        " in --exclude-hours, " + std::to_string(counts.excluded_by_time_blocks) +
        " on the other --time-blocks side; nothing is written");
  OutputBatch outputs;  // the summary and the per-sample CSV, both or neither
  writeJson(a.json_path, j);
  if (csv) csv->commit();
  outputs.commit();
  info() << "eval-nll: " << summary.n << " samples read in " << seconds(read_time)
         << " s, scored in " << seconds(score_time) << " s\n";
  std::cout << "n = " << summary.n << ", NLL = " << summary.nll_mean << " ± " << summary.nll_std
            << ", not found = " << summary.not_found
            << ", excluded = " << counts.excluded_by_bounds;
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
  outputFile(cmd->add_option("--json", args->json_path, "Summary JSON output"))->required();
  outputFile(
      cmd->add_option("--per-sample", args->per_sample_path,
                      "Per-sample CSV (t, person_id, x, y, speed, heading, nll), input order"));
  addChecked(*cmd, "--utc-offset-h", args->utc_offset_h,
             "Add a breakdown by local hour (local = UTC + offset; ATC: 9)", Rule::closed(-24, 24));
  addChecked(*cmd, "--exclude-hours", args->exclude_hours,
             "Leave out samples of these local hours (needs --utc-offset-h)",
             Rule::closedOpen(0, 24));
  // Samples per chunk of the streamed read (hidden: tests set it small to compare a chunked run
  // with a one-chunk run; the results do not depend on it).
  addChecked(*cmd, "--chunk-samples", args->chunk_samples, "Samples read and scored per chunk",
             Rule::atLeast(1))
      ->group("");
  cmd->callback([args] { run(*args); });
}

}  // namespace lhmp::app
