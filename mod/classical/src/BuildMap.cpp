#include "lhmp/classical/BuildMap.hpp"

#include "lhmp/io/MapIO.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::classical {

BuildOutput BuildSpec::output() const {
  if (type == "stef") return BuildOutput::kStef;
  if (type == "cliff" && !cliff.sequence) return BuildOutput::kCliffMap;
  return BuildOutput::kSequence;
}

std::string BuildSpec::effectiveYaml() const {
  return type == "stef" ? stef::toYaml(stef) : cliff::toYaml(cliff);
}

BuildSpec chooseBuild(const std::string& type, const std::optional<std::string>& config_path,
                      const BuildInputNames& names) {
  BuildSpec spec;
  spec.type = type;
  if (type != "cliff" && type != "online-cliff" && type != "stef")
    throw InvalidArgument(names.type + " " + type + "; must be cliff, online-cliff or stef");
  if (!config_path) {
    // No config: one static CLiFF-map with the shipped defaults (docs/classical.md).
    if (type != "cliff")
      throw InvalidArgument(names.type + " " + type + " needs " + names.config + " (only " +
                            names.type + " cliff has defaults)");
    spec.defaults = true;
    spec.cliff.validate();
  } else if (type == "cliff" || type == "online-cliff") {
    spec.cliff = cliff::loadCliffBuildConfig(*config_path);
    if (spec.cliff.type != type)
      throw InvalidArgument(*config_path + ": type = '" + spec.cliff.type + "' does not match " +
                            names.type + " " + type);
  } else {
    spec.stef = stef::loadStefConfig(*config_path);
  }
  return spec;
}

BuiltMap buildMap(const BuildSpec& spec, const std::vector<VelocitySample>& samples, int threads,
                  const ProgressFn& progress) {
  BuiltMap out;
  switch (spec.output()) {
    case BuildOutput::kStef:
      out.stef.emplace(stef::buildStefMap(samples, spec.stef, threads, progress));
      break;
    case BuildOutput::kCliffMap:
      out.locations = cliff::buildCliffMap(samples, spec.cliff.cliff, threads, nullptr, progress);
      break;
    case BuildOutput::kSequence:
      out.sequence = spec.type == "cliff"
                         ? cliff::buildCliffSequence(samples, spec.cliff.cliff,
                                                     *spec.cliff.sequence, threads, progress)
                         : cliff::buildOnlineCliffSequence(samples, spec.cliff.online,
                                                           *spec.cliff.sequence, threads, progress);
      break;
  }
  return out;
}

void writeBuiltMap(const std::string& path, const BuildSpec& spec, const BuiltMap& map) {
  switch (spec.output()) {
    case BuildOutput::kStef:
      stef::writeStef(path, *map.stef);
      break;
    case BuildOutput::kCliffMap:
      io::writeLhmpDiscrete(path, map.locations);
      break;
    case BuildOutput::kSequence:
      cliff::writeDiscreteSequence(path, *spec.cliff.sequence, map.sequence);
      break;
  }
}

}  // namespace lhmp::classical
