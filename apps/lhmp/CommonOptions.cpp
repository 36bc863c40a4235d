#include "CommonOptions.hpp"

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string_view>

#include "Progress.hpp"
#include "lhmp/io/DataCache.hpp"
#include "lhmp/io/Manifest.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/io/YamlUtil.hpp"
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
  radius_option = addChecked(cmd, "--radius", radius_m,
                             "Lookup radius of discrete maps [m] (default 1.0)", Rule::positive());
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
             Rule::atLeast(1e-3).because("1 ms"));
  addChecked(cmd, "--block-modulus", block_modulus,
             "test = blocks whose index is divisible by this (default 5)", Rule::atLeast(2));
  cmd.add_option("--block-side", block_side, "train | test: the side of the time-block split kept");
  addChecked(cmd, "--bounds", bounds,
             "Keep samples and trajectory points inside XMIN XMAX YMIN YMAX [m], edges included "
             "(a trajectory that leaves and comes back is cut into two)",
             Rule::finite())
      ->expected(4);
  sgan_frame_step_option = addChecked(cmd, "--sgan-frame-step", sgan_frame_step,
                                      "sgan: frame ids per annotation step (10)", Rule::atLeast(1));
  sgan_step_s_option = addChecked(
      cmd, "--sgan-step-s", sgan_step_s,
      "sgan: seconds per annotation step (0.4; t = frame * step_s / frame_step)", Rule::positive());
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
  // A cache holds its samples as packed (their times already in seconds): the sgan options of
  // the read would be ignored silently (a cache packed at 0.4 s read with --sgan-step-s 4).
  for (const auto* opt : {sgan_frame_step_option, sgan_step_s_option})
    if (opt && opt->count() > 0)
      for (const auto& f : files)
        if (io::isDataCache(f))
          throw InvalidArgument(opt->get_name() + " applies when sgan files are read or packed; " +
                                f + " is a data cache (lhmp pack), whose times were set then");
  o.validate();
  return o;
}

Dataset DataArgs::load() const {
  Dataset ds = io::loadDataset(files, options());
  if (ds.trajectory_gaps > 0)
    info() << "data: " << ds.trajectory_gaps << " gap(s) over " << ds.trajectory_gap_s
           << " s inside a person's track (an id reused later, or a track lost): cut there into "
              "separate trajectories\n";
  if (ds.trajectory_bounds_cuts > 0)
    info() << "data: " << ds.trajectory_bounds_cuts
           << " time(s) a trajectory leaves --bounds and comes back: cut there into separate "
              "trajectories\n";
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
             Rule::closed(0, 1024).because("0 = all cores"));
}

namespace {

/// The options outputFile() marked: checkOutputs compares them with every other option.
std::set<const CLI::Option*>& outputOptions() {
  static std::set<const CLI::Option*> options;
  return options;
}

std::map<const CLI::Option*, std::vector<Sidecar>>& sidecarRegistry() {
  static std::map<const CLI::Option*, std::vector<Sidecar>> sidecars;
  return sidecars;
}

/// The image an occupancy YAML names (relative to the YAML's folder), or "" when it names none
/// or does not parse (the command itself then says why).
std::string occupancyImage(const std::string& yaml_path) {
  try {
    const YAML::Node n = io::loadYamlFile(yaml_path);
    if (!n.IsMap() || !n["image"] || !n["image"].IsScalar()) return "";
    const std::filesystem::path image(n["image"].as<std::string>());
    return (image.is_absolute() ? image : std::filesystem::path(yaml_path).parent_path() / image)
        .string();
  } catch (const std::exception&) {
    return "";
  }
}

// The map files a manifest input lists (resolved against its folder); none for other files.
std::vector<std::string> manifestFiles(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string ext = fs::path(path).extension().string();
  if (ext != ".yaml" && ext != ".yml") return {};
  try {
    std::ifstream in(path, std::ios::binary);
    std::string head(4096, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    if (!io::hasManifestMagic(head) && !io::looksLikeManifest(head)) return {};
    std::vector<std::string> out;
    for (const auto& e : io::readManifest(path).maps) {
      const fs::path f(e.file);
      out.push_back((f.is_absolute() ? f : fs::path(path).parent_path() / f).string());
    }
    return out;
  } catch (const std::exception&) {
    return {};  // an unreadable manifest is refused where it is loaded
  }
}

/// An output must not be an input of the same command (--out the --data file, --json the
/// --forecaster model), nor another output: the command would replace the file it reads, or
/// write two results into one file. Compared by identity (std::filesystem::equivalent) where the
/// output exists, else by the normalised absolute path.
void checkOutputs(const CLI::App& cmd) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto same = io::sameFile;
  const auto options = cmd.get_options();
  const auto given = [&cmd](const std::string& flag) {
    const CLI::Option* o = cmd.get_option_no_throw(flag);
    return o && o->count() > 0;
  };
  for (const CLI::Option* out : options) {
    if (!outputOptions().count(out)) continue;
    for (const std::string& value : out->results()) {
      if (value.empty()) continue;
      // The value itself, then the files written beside it and named from it.
      std::vector<std::pair<std::string, std::string>> written{{value, out->get_name()}};
      const auto sc = sidecarRegistry().find(out);
      if (sc != sidecarRegistry().end())
        for (const Sidecar& s : sc->second)
          if (s.unless.empty() || !given(s.unless))
            written.emplace_back(s.name(value), out->get_name() + "'s " + s.what);
      for (const auto& [o, label] : written) {
        const bool sidecar = o != value;
        for (const CLI::Option* other : options) {
          if (other == out && !sidecar) continue;
          const bool is_output = outputOptions().count(other) > 0;
          for (const std::string& v : other->results()) {
            if (v.empty() || (!is_output && !fs::is_regular_file(v, ec))) continue;
            if (other == out && v == value) continue;
            if (same(o, v))
              throw InvalidArgument((sidecar ? label + " '" + o + "' (named from " +
                                                   out->get_name() + " = '" + value + "')"
                                             : out->get_name() + " = '" + o + "';") +
                                    " is also " + other->get_name() +
                                    (is_output
                                         ? ": two outputs cannot share one file"
                                         : ": an output must not overwrite the command's input"));
            // A manifest names its maps, and view reads a --plan CSV's summary beside it
            // (PLAN.json): inputs too (--json over a listed map replaced it, exit 0).
            std::vector<std::string> read_too = manifestFiles(v);
            if (other->get_name() == "--plan")
              read_too.push_back(fs::path(v).replace_extension(".json").string());
            for (const std::string& f : read_too)
              if (fs::is_regular_file(f, ec) && same(o, f))
                throw InvalidArgument(label + " = '" + o + "'; is read through " +
                                      other->get_name() + " " + v +
                                      ": an output must not overwrite the command's input");
            // An occupancy YAML names its image: an input too (a --png over it broke the map).
            if (other->get_name() == "--occupancy") {
              const std::string image = occupancyImage(v);
              if (!image.empty() && fs::is_regular_file(image, ec) && same(o, image))
                throw InvalidArgument(label + " = '" + o + "'; is the image of --occupancy " + v +
                                      ": an output must not overwrite the command's input");
            }
          }
        }
      }
    }
  }
}

bool numericType(const std::string& type) {
  return type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0 || type.rfind("FLOAT", 0) == 0;
}

}  // namespace

CLI::Option* outputFile(CLI::Option* option, bool creates_directory) {
  const std::string flag = option->get_name();
  outputOptions().insert(option);
  return option->each([flag, creates_directory](const std::string& v) {
    namespace fs = std::filesystem;
    const fs::path p(v);
    std::error_code ec;
    if (v.empty()) throw InvalidArgument(flag + " = ''; needs a file name");
    if (v == "-")
      throw InvalidArgument(flag + " = '-'; names a file here, not standard output (give " +
                            "/dev/stdout for that)");
    if (fs::is_directory(p, ec))
      throw InvalidArgument(flag + " = '" + v + "'; is a directory, not a file");
    const fs::path dir = p.parent_path();
    if (!creates_directory && !dir.empty() && !fs::is_directory(dir, ec))
      throw InvalidArgument(flag + " = '" + v + "'; its directory '" + dir.string() +
                            "' does not exist");
    // Writable, checked now rather than after the work (a read-only folder failed a training at
    // its end). A device or FIFO is written in place; a regular file beside itself (a symbolic
    // link: beside the file it points to).
    const auto st = fs::status(p, ec);
    if (fs::exists(st) && !fs::is_regular_file(st)) {
      if (::access(v.c_str(), W_OK) != 0)
        throw InvalidArgument(flag + " = '" + v + "'; cannot be written: " + std::strerror(errno));
      return;
    }
    fs::path folder = dir.empty() ? fs::path(".") : dir;
    if (fs::is_symlink(fs::symlink_status(p, ec)) && fs::exists(st)) {
      const fs::path target = fs::canonical(p, ec);
      if (!ec) folder = target.parent_path();
    }
    if (fs::is_directory(folder, ec) && ::access(folder.c_str(), W_OK | X_OK) != 0)
      throw InvalidArgument(flag + " = '" + v + "'; its directory '" + folder.string() +
                            "' is not writable: " + std::strerror(errno));
  });
}

void createOutputFolder(const std::string& flag, const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec)
    throw IoError(
        validate::message(flag, validate::show(path),
                          "cannot create its folder '" + parent.string() + "': " + ec.message()));
}

CLI::Option* sidecarOutputs(CLI::Option* option, std::vector<Sidecar> sidecars) {
  auto& list = sidecarRegistry()[option];
  for (auto& s : sidecars) list.push_back(std::move(s));
  return option;
}

Sidecar suffixed(std::string what, std::string suffix, std::string unless) {
  return {std::move(what), [suffix](const std::string& out) { return out + suffix; },
          std::move(unless)};
}

void addCommonFlags(CLI::App& app) {
  const std::string quiet_help =
      "No progress and no informational messages on stderr (errors and results still show)";
  // `lhmp --quiet build ...` and `lhmp build ... --quiet` alike.
  app.add_flag("--quiet", quietFlag(), quiet_help);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    sub->add_flag("--quiet", quietFlag(), quiet_help);
    // Every numeric option: CLI11 reads an empty value ('--threads ""') as 0, past the option's
    // own rule (a modulus of 0 divided by zero), and an unsigned one reads -1 as 2^64 - 1.
    for (CLI::Option* opt : sub->get_options()) {
      const std::string type = opt->get_type_name();
      if (!numericType(type)) continue;
      const bool is_unsigned = type.rfind("UINT", 0) == 0;
      const std::string flag = opt->get_name();
      opt->each([flag, is_unsigned](const std::string& v) {
        const std::size_t first = v.find_first_not_of(" \t");
        if (first == std::string::npos)
          throw InvalidArgument(flag + " = '" + v + "'; must be a number");
        if (is_unsigned && v[first] == '-')
          throw InvalidArgument(flag + " = " + v + "; must be ≥ 0");
        // CLI11 reads a decimal beyond 2^64 - 1 as 2^64 - 1 (--seed 2^64 ran as seed 2^64 - 1).
        if (is_unsigned) {
          const std::size_t last = v.find_last_not_of(" \t");
          const std::string_view digits(v.data() + first, last + 1 - first);
          std::uint64_t value = 0;
          const auto [ptr, ec] =
              std::from_chars(digits.data(), digits.data() + digits.size(), value);
          if (ec == std::errc::result_out_of_range)
            throw InvalidArgument(flag + " = " + v + "; must be at most 18446744073709551615");
        }
      });
    }
    // Last of the subcommand's options, and run whether given or not: every other option's
    // values are in by then (CLI11 runs the option callbacks in the order they were added,
    // before the subcommand's own callback runs the command).
    sub->add_option(
           "--lhmp-check-outputs",
           [sub](const CLI::results_t&) {
             checkOutputs(*sub);
             return true;
           },
           "")
        ->group("")
        ->expected(0, 1)
        ->force_callback();
  }
}

void writeJson(const std::string& path, const std::string& json_text) {
  io::writeFileAtomically(path, json_text + "\n");
}

void writeJson(const std::string& path, const nlohmann::json& json) {
  writeJson(path, json.dump(2, ' ', false, nlohmann::json::error_handler_t::replace));
}

}  // namespace lhmp::app
