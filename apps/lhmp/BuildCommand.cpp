// lhmp build: builds a classical map of dynamics from recordings — a batch CLiFF-map (one static
// map or an interval sequence such as hourly maps), the Online CLiFF-map sequence, or a STeF-map —
// and writes it in a form `lhmp eval-nll --map` (and predict, plan, render) reads as it is:
// lhmp-discrete files, a YAML manifest of a sequence, or an lhmp-stef file. Also writes the
// effective config (<out>.config.yaml) and a JSON summary with timings (<out>.build.json).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/cliff/CliffConfig.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/stef/StefConfig.hpp"

namespace lhmp::app {
namespace {

struct BuildArgs {
  std::string type;
  std::string config_path;
  DataArgs data;
  RunArgs run;
  std::string out;
};

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::size_t countComponents(const std::vector<MapLocation>& locs) {
  std::size_t n = 0;
  for (const auto& l : locs) n += l.components.size();
  return n;
}

void run(const BuildArgs& a) {
  const auto t_start = Clock::now();
  nlohmann::json summary{{"type", a.type},
                         {"config", a.config_path},
                         {"data", a.data.files},
                         {"out", a.out},
                         {"threads", resolveThreads(a.run.threads)}};
  std::string effective;
  cliff::CliffBuildConfig cliff_config;
  stef::StefOptions stef_options;
  if (a.config_path.empty()) {
    // No config: one static CLiFF-map with the shipped defaults (docs/classical.md).
    if (a.type != "cliff")
      throw InvalidArgument("--type " + a.type +
                            " needs --config (only --type cliff has defaults)");
    cliff_config = cliff::CliffBuildConfig{};
    cliff_config.validate();
    effective = cliff::toYaml(cliff_config);
    summary["config"] = "(defaults: one static CLiFF-map)";
    info() << "build: no --config: one static CLiFF-map with the defaults (grid "
           << cliff_config.cliff.grid_step_m << " m, radius " << cliff_config.cliff.radius_m
           << " m)\n";
  } else if (a.type == "cliff" || a.type == "online-cliff") {
    cliff_config = cliff::loadCliffBuildConfig(a.config_path);
    if (cliff_config.type != a.type)
      throw InvalidArgument(a.config_path + ": type = '" + cliff_config.type +
                            "' does not match --type " + a.type);
    effective = cliff::toYaml(cliff_config);
  } else if (a.type == "stef") {
    stef_options = stef::loadStefConfig(a.config_path);
    effective = stef::toYaml(stef_options);
  } else {
    throw InvalidArgument("--type " + a.type + "; must be cliff, online-cliff or stef");
  }
  // The output folder is created if missing (the maps of a sequence go next to the manifest).
  if (const auto parent = std::filesystem::path(a.out).parent_path(); !parent.empty())
    std::filesystem::create_directories(parent);
  auto t0 = Clock::now();
  const Dataset data = a.data.load();
  const double load_s = secondsSince(t0);
  info() << "build: " << data.samples.size() << " samples from " << a.data.files.size()
         << " file(s) in " << load_s << " s; " << resolveThreads(a.run.threads) << " thread(s)\n";
  if (data.samples.empty()) throw InvalidArgument("build: the data hold no sample");
  summary["samples"] = data.samples.size();
  summary["load_s"] = load_s;

  t0 = Clock::now();
  double write_s = 0.0;
  if (a.type == "stef") {
    ProgressReporter p("build: STeF cells", "cells");
    const stef::StefMap map =
        stef::buildStefMap(data.samples, stef_options, a.run.threads, std::ref(p));
    summary["build_s"] = secondsSince(t0);
    summary["cells"] = map.cells().size();
    const auto tw = Clock::now();
    stef::writeStef(a.out, map);
    write_s = secondsSince(tw);
  } else if (a.type == "cliff" && !cliff_config.sequence) {
    ProgressReporter p("build: CLiFF locations", "locations");
    const auto locs =
        cliff::buildCliffMap(data.samples, cliff_config.cliff, a.run.threads, nullptr, std::ref(p));
    summary["build_s"] = secondsSince(t0);
    summary["locations"] = locs.size();
    summary["components"] = countComponents(locs);
    const auto tw = Clock::now();
    io::writeLhmpDiscrete(a.out, locs);
    write_s = secondsSince(tw);
  } else {
    ProgressReporter p(a.type == "cliff" ? "build: CLiFF intervals" : "build: online CLiFF batches",
                       a.type == "cliff" ? "intervals" : "batches");
    const auto maps =
        a.type == "cliff"
            ? cliff::buildCliffSequence(data.samples, cliff_config.cliff, *cliff_config.sequence,
                                        a.run.threads, std::ref(p))
            : cliff::buildOnlineCliffSequence(data.samples, cliff_config.online,
                                              *cliff_config.sequence, a.run.threads, std::ref(p));
    summary["build_s"] = secondsSince(t0);
    nlohmann::json per = nlohmann::json::array();
    for (const auto& m : maps)
      per.push_back({{"start", m.start},
                     {"end", m.end},
                     {"locations", m.locations.size()},
                     {"components", countComponents(m.locations)}});
    summary["maps"] = per;
    const auto tw = Clock::now();
    cliff::writeDiscreteSequence(a.out, *cliff_config.sequence, maps);
    write_s = secondsSince(tw);
  }
  summary["write_s"] = write_s;
  summary["total_s"] = secondsSince(t_start);
  io::writeFileAtomically(a.out + ".config.yaml", effective);
  writeJson(a.out + ".build.json", summary.dump(2));
  info() << "build: wrote " << a.out << " (build " << summary["build_s"].get<double>()
         << " s, write " << write_s << " s)\n";
}

}  // namespace

void addBuildCommand(CLI::App& app) {
  auto args = std::make_shared<BuildArgs>();
  auto* cmd = app.add_subcommand(
      "build",
      "Build a classical map of dynamics (CLiFF-map, Online CLiFF-map, STeF-map) from "
      "recordings.\nExample:\n  lhmp build --type cliff --config configs/atc/cliff_hourly.yaml "
      "--data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/*_train.csv.gz --out atc_cliff.yaml");
  cmd->add_option("--type", args->type, "cliff | online-cliff | stef")
      ->required()
      ->check(CLI::IsMember({"cliff", "online-cliff", "stef"}));
  cmd->add_option("--config", args->config_path,
                  "Build config (YAML); without it --type cliff builds one static map with the "
                  "defaults");
  cmd->add_option("--out", args->out,
                  "Output map: an lhmp-discrete file, a YAML manifest (sequences; one "
                  "<stem>.<i>.lhmp per interval next to it) or an lhmp-stef file")
      ->required();
  args->data.add(*cmd);
  args->run.add(*cmd);
  cmd->callback([args] { run(*args); });
}

}  // namespace lhmp::app
