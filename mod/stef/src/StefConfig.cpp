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
  StefOptions stef;
};

const io::Fields<StefBuildFile>& fileFields() {
  using F = StefBuildFile;
  static const auto f = io::Fields<F>("")
                            .field("type", &F::type, "map type (stef)")
                            .section(&F::stef, StefOptions::fields());
  return f;
}

}  // namespace

StefOptions loadStefConfig(const std::string& path) {
  const YAML::Node root = io::loadYamlFile(path);
  io::requireMap(root, path, "(root)");
  StefBuildFile file;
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

std::string toYaml(const StefOptions& o) { return fileFields().toYaml(StefBuildFile{"stef", o}); }

}  // namespace lhmp::stef
