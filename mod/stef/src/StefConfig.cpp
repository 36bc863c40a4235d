#include "lhmp/stef/StefConfig.hpp"

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Validate.hpp"

namespace lhmp::stef {
namespace {

// The file as a whole: `type: stef` (optional) and the `stef:` section.
struct StefBuildFile {
  std::string type = "stef";
  std::string preset = "lhmp";
  StefOptions stef;
};

const io::Fields<StefBuildFile>& fileFields() {
  using F = StefBuildFile;
  static const auto f =
      io::Fields<F>("")
          .field("type", &F::type, "map type (stef)")
          .choice("preset", &F::preset,
                  "the defaults: lhmp (ours) or stefmap_ros (the STeF reference); keys override",
                  io::Choices<std::string>{{"lhmp", "lhmp"}, {"stefmap_ros", "stefmap_ros"}})
          .section(&F::stef, StefOptions::fields());
  return f;
}

}  // namespace

void applyStefPreset(StefOptions& o, const std::string& preset) {
  if (preset == "lhmp") {
    o = StefOptions{};
  } else if (preset == "stefmap_ros") {
    // sergimolina/stefmap_ros (src/stefmap_node_offline.py and the FreMEn array it feeds).
    o = StefOptions{};
    o.missing_intervals = StefOptions::MissingIntervals::kZero;  // whole grid sent per update
    o.duration = StefOptions::Duration::kGlobal;                 // one FreMEn array, one duration
    o.truncate_percent = true;                                   // predictions in whole percent
  } else {
    throw InvalidArgument(validate::message(
        "preset", validate::show(preset),
        "must be one of lhmp, stefmap_ros (STeF presets; authors_python is a CLiFF preset)"));
  }
}

StefOptions loadStefConfig(const std::string& path) {
  const YAML::Node root = io::loadYamlFile(path);
  io::requireMap(root, path, "(root)");
  StefBuildFile file;
  const std::string preset =
      io::applyPresetKey(root, path, [&](const std::string& n) { applyStefPreset(file.stef, n); });
  if (!preset.empty()) file.preset = preset;
  io::ConfigMarks marks;
  fileFields().read(root, path, file, &marks);
  io::checkWithMarks(
      [&] {
        validate::require(file.type == "stef", "type", file.type, "must be stef");
        file.stef.validate();
      },
      path, marks);
  return file.stef;
}

std::string toYaml(const StefOptions& o) {
  return fileFields().toYaml(StefBuildFile{"stef", "lhmp", o});
}

}  // namespace lhmp::stef
