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
#include <optional>
#include <utility>

#include "Commands.hpp"
#include "CommonOptions.hpp"
#include "Progress.hpp"
#include "lhmp/classical/BuildMap.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/AtomicFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"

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

// The progress bar's label and unit: what the build counts.
std::pair<const char*, const char*> progressLabel(const classical::BuildSpec& spec) {
  switch (spec.output()) {
    case classical::BuildOutput::kStef:
      return {"build: STeF cells", "cells"};
    case classical::BuildOutput::kCliffMap:
      return {"build: CLiFF locations", "locations"};
    case classical::BuildOutput::kSequence:
      break;
  }
  if (spec.type == "cliff") return {"build: CLiFF intervals", "intervals"};
  return {"build: online CLiFF batches", "batches"};
}

void run(const BuildArgs& a) {
  const auto t_start = Clock::now();
  nlohmann::json summary{{"type", a.type},
                         {"config", a.config_path},
                         {"data", a.data.files},
                         {"out", a.out},
                         {"threads", resolveThreads(a.run.threads)}};
  const classical::BuildSpec spec = classical::chooseBuild(
      a.type, a.config_path.empty() ? std::nullopt : std::optional<std::string>(a.config_path));
  if (spec.defaults) {
    summary["config"] = "(defaults: one static CLiFF-map)";
    info() << "build: no --config: one static CLiFF-map with the defaults (grid "
           << spec.cliff.cliff.grid_step_m << " m, radius " << spec.cliff.cliff.radius_m << " m)\n";
  }
  // The output folder is created if missing (the maps of a sequence go next to the manifest).
  createOutputFolder("--out", a.out);
  auto t0 = Clock::now();
  const Dataset data = a.data.load();
  const double load_s = secondsSince(t0);
  info() << "build: " << data.samples.size() << " samples from " << a.data.files.size()
         << " file(s) in " << load_s << " s; " << resolveThreads(a.run.threads) << " thread(s)\n";
  if (data.samples.empty()) throw InvalidArgument("build: the data hold no sample");
  summary["samples"] = data.samples.size();
  summary["load_s"] = load_s;

  t0 = Clock::now();
  const classical::BuildOutput output = spec.output();
  double write_s = 0.0;
  std::optional<OutputBatch> outputs;
  {
    const auto [label, unit] = progressLabel(spec);
    ProgressReporter p(label, unit);
    const classical::BuiltMap built =
        classical::buildMap(spec, data.samples, a.run.threads, std::ref(p));
    summary["build_s"] = secondsSince(t0);
    if (output == classical::BuildOutput::kStef) {
      summary["cells"] = built.stef->cells().size();
    } else if (output == classical::BuildOutput::kCliffMap) {
      summary["locations"] = built.locations.size();
      summary["components"] = countComponents(built.locations);
    } else {
      nlohmann::json per = nlohmann::json::array();
      for (const auto& m : built.sequence)
        per.push_back({{"start", m.start},
                       {"end", m.end},
                       {"locations", m.locations.size()},
                       {"components", countComponents(m.locations)}});
      summary["maps"] = per;
    }
    const auto tw = Clock::now();
    // The map (a manifest: its interval maps too) and its two sidecars, all or none.
    outputs.emplace();
    classical::writeBuiltMap(a.out, spec, built);
    write_s = secondsSince(tw);
  }
  summary["write_s"] = write_s;
  summary["total_s"] = secondsSince(t_start);
  io::writeFileAtomically(a.out + ".config.yaml", spec.effectiveYaml());
  writeJson(a.out + ".build.json", summary);
  outputs->commit();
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
  sidecarOutputs(
      outputFile(cmd->add_option(
                     "--out", args->out,
                     "Output map: an lhmp-discrete file, a YAML manifest (sequences; one "
                     "<stem>.<i>.lhmp per interval next to it) or an lhmp-stef file; its folder is "
                     "created if missing"),
                 true)
          ->required(),
      {suffixed("config", ".config.yaml"), suffixed("build summary", ".build.json")});
  args->data.add(*cmd);
  args->run.add(*cmd);
  cmd->callback([args] { run(*args); });
}

}  // namespace lhmp::app
