#include "lhmp/cliff/CliffConfig.hpp"

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::cliff {

namespace {

const io::Fields<CliffBuildConfig>& configFields() {
  using C = CliffBuildConfig;
  static const auto f =
      io::Fields<C>("")
          .choice("type", &C::type, "cliff: a batch CLiFF-map; online-cliff: Online CLiFF",
                  io::Choices<std::string>{{"cliff", "cliff"}, {"online-cliff", "online-cliff"}})
          .section(&C::cliff, CliffMapOptions::fields())
          .section(&C::online, OnlineCliffOptions::fields())
          .writtenIf([](const C& c) { return c.type == "online-cliff"; })
          .section(&C::sequence, SequenceOptions::fields());
  return f;
}

}  // namespace

void CliffBuildConfig::validate() const {
  validate::require(type == "cliff" || type == "online-cliff", "type", type,
                    "must be one of cliff, online-cliff");
  cliff.validate();
  if (type == "online-cliff") {
    online.validate();
    if (!sequence)
      throw InvalidArgument(validate::message(
          "sequence", "(absent)", "must be given for type online-cliff (one batch per interval)"));
  }
  if (sequence) sequence->validate();
}

CliffBuildConfig loadCliffBuildConfig(const std::string& path) {
  const YAML::Node root = io::loadYamlFile(path);
  io::requireMap(root, path, "(root)");
  CliffBuildConfig c;
  io::ConfigMarks marks;
  configFields().read(root, path, c, &marks);
  c.online.map = c.cliff;
  io::checkWithMarks([&] { c.validate(); }, path, marks);
  return c;
}

std::string toYaml(const CliffBuildConfig& c) { return configFields().toYaml(c); }

}  // namespace lhmp::cliff
