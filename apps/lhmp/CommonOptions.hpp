#pragma once
// Options that mean the same in every subcommand (issue #2): --map/--map-format, the data options
// (--data, --data-format, --persons, --person-modulus, --bounds), --occupancy, --seed, --threads,
// and --quiet (every subcommand; Progress.hpp).

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/mod/Validate.hpp"

namespace lhmp::app {

struct MapArgs {
  std::string path;
  std::string format;  // "" = detect
  double radius_m = 1.0;
  const CLI::Option* radius_option = nullptr;  ///< set by add(); given: count() > 0
  /// Adds --map (required if `required`), --map-format and --radius.
  void add(CLI::App& cmd, bool required = true);
  bool radiusGiven() const { return radius_option && radius_option->count() > 0; }
  std::shared_ptr<const MapOfDynamics> load() const;
};

struct DataArgs {
  std::vector<std::string> files;
  std::string format = "atc";
  std::string persons = "all";
  int person_modulus = 10;
  std::optional<double> time_block_s;  // --time-blocks S
  int block_modulus = 5;
  std::string block_side;      // "" = not given
  std::vector<double> bounds;  // empty or 4 values: xmin xmax ymin ymax
  int sgan_frame_step = 10;
  double sgan_step_s = 0.4;
  const CLI::Option* sgan_frame_step_option = nullptr;  ///< set by add(); given: count() > 0
  const CLI::Option* sgan_step_s_option = nullptr;
  /// Adds --data (required if `required`), --data-format, --persons, --person-modulus,
  /// --time-blocks, --block-modulus, --block-side, --bounds, --sgan-frame-step, --sgan-step-s.
  void add(CLI::App& cmd, bool required = true);
  io::DataOptions options() const;
  Dataset load() const;
  /// load() without the per-person trajectories (for commands that use only the samples).
  Dataset loadSamples() const;
};

struct RunArgs {
  std::uint64_t seed = 42;
  int threads = 0;  // 0 = all cores
  void add(CLI::App& cmd);
};

/// Refuses, while parsing, an output file that cannot be written, before any work is done: an
/// existing directory, or a file in a directory that does not exist. Throws InvalidArgument
/// "--flag = 'path'; is a directory, not a file" / "...; its directory 'D' does not exist" (the
/// shape of every option error); with `creates_directory` (commands that create the folder, such
/// as build and calibrate) only the first. Returns `option`, for chaining (->required()).
CLI::Option* outputFile(CLI::Option* option, bool creates_directory = false);

/// Creates the folder of an output that may name a new one (build, calibrate --out); throws
/// IoError "--out = 'PATH'; cannot create its folder 'DIR': REASON".
void createOutputFolder(const std::string& flag, const std::string& path);

/// A file a command writes beside an output option's value, named from it (train's OUT.ckpt and
/// OUT.config.yaml, plan's STEM.effective.yaml): `name` derives it; `unless` is the flag that,
/// when given, names it instead (--checkpoint for OUT.ckpt), or "" if none.
struct Sidecar {
  std::string what;  ///< for the message, e.g. "its default checkpoint"
  std::function<std::string(const std::string&)> name;
  std::string unless;
};

/// Registers the sidecars of an output option (marked by outputFile()): the parse-time check
/// refuses a sidecar that names one of the command's inputs or outputs, as it refuses the option
/// itself. Returns `option`.
CLI::Option* sidecarOutputs(CLI::Option* option, std::vector<Sidecar> sidecars);

/// Sidecar: the output's name with `suffix` appended.
Sidecar suffixed(std::string what, std::string suffix, std::string unless = "");

/// Adds --quiet (no progress and no informational messages on stderr; errors and results still
/// show) to `app` and to every subcommand added so far. Call after all subcommands are added.
void addCommonFlags(CLI::App& app);

namespace detail {
template <class V>
struct ElementOf {
  using type = V;
};
template <class V, class A>
struct ElementOf<std::vector<V, A>> {
  using type = V;
};
template <class V>
struct ElementOf<std::optional<V>> {
  using type = V;
};
}  // namespace detail

/// Adds a numeric option whose every value is checked like a config key: a value the rule refuses
/// throws InvalidArgument "--flag = value; rule" (the shape of every config error) while parsing;
/// text that is not a number is left to CLI11's own conversion error. Vector options check each
/// value; std::optional options check the value they hold.
template <class V>
CLI::Option* addChecked(CLI::App& cmd, const std::string& name, V& variable,
                        const std::string& help, const Rule& rule) {
  using T = typename detail::ElementOf<V>::type;
  CLI::Option* opt = cmd.add_option(name, variable, help);
  opt->each([name, rule](const std::string& text) {
    T v{};
    if (!CLI::detail::lexical_cast(text, v)) return;
    validate::check(name, v, rule);
  });
  return opt;
}

/// Writes a JSON text atomically; the folder must exist.
void writeJson(const std::string& path, const std::string& json_text);
/// Writes a JSON value indented by 2, bytes that are not UTF-8 (a file or a title named in
/// Latin-1) replaced by U+FFFD instead of failing after the work ("[json.exception.type_error.316]
/// invalid UTF-8 byte").
void writeJson(const std::string& path, const nlohmann::json& json);

}  // namespace lhmp::app
