#include "CommonOptions.hpp"

#include <filesystem>

#include "Progress.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::app {

void MapArgs::add(CLI::App& cmd, bool required) {
  auto* o = cmd.add_option(
      "--map", path, "Map file: our format, a published CLiFF-map, a model or a YAML manifest");
  if (required) o->required();
  cmd.add_option(
      "--map-format", format, "Map file format (default: detect). Known: " + [] {
        std::string s;
        for (const auto& n : io::mapFormatNames()) s += (s.empty() ? "" : ", ") + n;
        return s;
      }());
  addChecked(cmd, "--radius", radius_m, "Lookup radius of discrete maps [m] (default 1.0)",
             Rule::positive());
}

std::shared_ptr<const MapOfDynamics> MapArgs::load() const {
  io::MapLoadOptions opt;
  opt.radius_m = radius_m;
  return io::loadMap(path, format, opt);
}

void DataArgs::add(CLI::App& cmd, bool required) {
  auto* o = cmd.add_option("--data", files,
                           "Recording files (plain or .gz, or .lhmpd data caches from lhmp pack)");
  if (required) o->required();
  cmd.add_option("--data-format", format, "atc (default) | sgan | csv");
  cmd.add_option("--persons", persons, "all (default) | train | test: held-out split by person id");
  addChecked(cmd, "--person-modulus", person_modulus,
             "test = persons whose id is divisible by this (default 10)", Rule::atLeast(1));
  addChecked(cmd, "--time-blocks", time_block_s,
             "Time-block split: blocks of S seconds, block = floor(t / S) in the data's time base "
             "(needs --block-side; intersects with --persons)",
             Rule::positive());
  addChecked(cmd, "--block-modulus", block_modulus,
             "test = blocks whose index is divisible by this (default 5)", Rule::atLeast(2));
  cmd.add_option("--block-side", block_side, "train | test: the side of the time-block split kept");
  addChecked(cmd, "--bounds", bounds, "Keep samples inside XMIN XMAX YMIN YMAX [m], edges included",
             Rule::finite())
      ->expected(4);
  addChecked(cmd, "--sgan-frame-step", sgan_frame_step, "sgan: frame ids per annotation step (10)",
             Rule::atLeast(1));
  addChecked(cmd, "--sgan-step-s", sgan_step_s,
             "sgan: seconds per annotation step (0.4; t = frame * step_s / frame_step)",
             Rule::positive());
}

io::DataOptions DataArgs::options() const {
  io::DataOptions o;
  o.format = io::parseDataFormat(format);
  o.persons = io::parsePersonSelection(persons);
  o.person_modulus = person_modulus;
  if (time_block_s) {
    if (block_side.empty())
      throw InvalidArgument("--time-blocks needs --block-side train|test (the side to keep)");
    o.time_block_s = *time_block_s;
    o.block_side = io::parseBlockSide(block_side);
  } else if (!block_side.empty()) {
    throw InvalidArgument("--block-side = " + block_side + "; needs --time-blocks S");
  }
  o.block_modulus = block_modulus;
  if (!bounds.empty()) {
    if (bounds.size() != 4) throw InvalidArgument("--bounds takes 4 values: XMIN XMAX YMIN YMAX");
    o.bounds = Bounds{bounds[0], bounds[1], bounds[2], bounds[3]};
  }
  o.sgan_frame_step = sgan_frame_step;
  o.sgan_step_s = sgan_step_s;
  o.validate();
  return o;
}

Dataset DataArgs::load() const {
  Dataset ds = io::loadDataset(files, options());
  if (ds.trajectory_gaps > 0)
    info() << "data: " << ds.trajectory_gaps << " gap(s) over " << ds.trajectory_gap_s
           << " s inside a person's track (an id reused later, or a track lost): cut there into "
              "separate trajectories\n";
  return ds;
}

Dataset DataArgs::loadSamples() const {
  io::DataOptions o = options();
  o.trajectories = false;
  return io::loadDataset(files, o);
}

void RunArgs::add(CLI::App& cmd) {
  addChecked(cmd, "--seed", seed, "Random seed (default 42)", Rule::nonNegative());
  addChecked(cmd, "--threads", threads, "Worker threads (default 0 = all cores)",
             Rule::nonNegative().because("0 = all cores"));
}

CLI::Option* outputFile(CLI::Option* option, bool creates_directory) {
  const std::string flag = option->get_name();
  return option->each([flag, creates_directory](const std::string& v) {
    namespace fs = std::filesystem;
    const fs::path p(v);
    std::error_code ec;
    if (fs::is_directory(p, ec))
      throw InvalidArgument(flag + " = '" + v + "'; is a directory, not a file");
    const fs::path dir = p.parent_path();
    if (!creates_directory && !dir.empty() && !fs::is_directory(dir, ec))
      throw InvalidArgument(flag + " = '" + v + "'; its directory '" + dir.string() +
                            "' does not exist");
  });
}

void addCommonFlags(CLI::App& app) {
  const std::string quiet_help =
      "No progress and no informational messages on stderr (errors and results still show)";
  // `lhmp --quiet build ...` and `lhmp build ... --quiet` alike.
  app.add_flag("--quiet", quietFlag(), quiet_help);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    sub->add_flag("--quiet", quietFlag(), quiet_help);
}

void writeJson(const std::string& path, const std::string& json_text) {
  io::writeFileAtomically(path, json_text + "\n");
}

}  // namespace lhmp::app
