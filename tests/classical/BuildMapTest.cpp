// The choice of a classical map builder (lhmp::classical, shared by `lhmp build` and the Python
// build_map): which builder a type and a config choose, the errors in the caller's names, and a
// built map written as the builders' own writers write it.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "lhmp/classical/BuildMap.hpp"
#include "lhmp/io/DataReaders.hpp"
#include "lhmp/io/MapIO.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::classical {
namespace {

std::string source(const std::string& rel) { return std::string(LHMP_SOURCE_DIR) + "/" + rel; }

std::string errorOf(const std::string& type, const std::optional<std::string>& cfg,
                    const BuildInputNames& names = {}) {
  try {
    chooseBuild(type, cfg, names);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(ChooseBuild, WithoutAConfigOnlyCliffBuildsOneStaticMapWithTheDefaults) {
  const BuildSpec s = chooseBuild("cliff", std::nullopt);
  EXPECT_TRUE(s.defaults);
  EXPECT_EQ(s.output(), BuildOutput::kCliffMap);
  EXPECT_EQ(s.effectiveYaml(), cliff::toYaml(cliff::CliffBuildConfig{}));
  EXPECT_EQ(errorOf("stef", std::nullopt),
            "--type stef needs --config (only --type cliff has defaults)");
  EXPECT_EQ(errorOf("online-cliff", std::nullopt, {"type", "config"}),
            "type online-cliff needs config (only type cliff has defaults)");
  // An unknown type is named as such, with or without a config (it was told to give a config).
  EXPECT_EQ(errorOf("bogus", std::nullopt, {"type", "config"}),
            "type bogus; must be cliff, online-cliff or stef");
}

TEST(ChooseBuild, TheConfigDecidesBetweenAStaticMapAndASequence) {
  const BuildSpec hourly = chooseBuild("cliff", source("configs/atc/cliff_hourly.yaml"));
  EXPECT_FALSE(hourly.defaults);
  EXPECT_EQ(hourly.output(), BuildOutput::kSequence);
  EXPECT_EQ(chooseBuild("online-cliff", source("configs/atc/online_cliff.yaml")).output(),
            BuildOutput::kSequence);
  const BuildSpec heading = chooseBuild("stef", source("configs/atc/stef.yaml"));
  EXPECT_EQ(heading.output(), BuildOutput::kStef);
  EXPECT_EQ(heading.effectiveYaml(),
            stef::toYaml(stef::loadStefConfig(source("configs/atc/stef.yaml"))));
}

TEST(ChooseBuild, RefusesAnUnknownTypeAndAConfigOfAnotherType) {
  EXPECT_EQ(errorOf("foo", source("configs/atc/stef.yaml")),
            "--type foo; must be cliff, online-cliff or stef");
  EXPECT_EQ(errorOf("online-cliff", source("configs/atc/cliff_hourly.yaml"), {"type", "config"}),
            source("configs/atc/cliff_hourly.yaml") +
                ": type = 'cliff' does not match type online-cliff");
}

TEST(BuildMap, AStaticCliffMapIsWrittenAsTheBuilderAndWriterGiveIt) {
  // The shipped ATC hour (data/atc), as lhmp build reads it.
  io::DataOptions o;
  const auto samples = io::loadDataset({source("data/atc/atc-1024-20_train.csv.gz")}, o).samples;
  const BuildSpec spec = chooseBuild("cliff", std::nullopt);
  const BuiltMap built = buildMap(spec, samples, 2);
  ASSERT_FALSE(built.locations.empty());
  EXPECT_TRUE(built.sequence.empty());
  EXPECT_FALSE(built.stef);
  const auto dir = std::filesystem::temp_directory_path() / "lhmp_classical_build_test";
  std::filesystem::create_directories(dir);
  writeBuiltMap((dir / "a.lhmp").string(), spec, built);
  io::writeLhmpDiscrete((dir / "b.lhmp").string(),
                        cliff::buildCliffMap(samples, spec.cliff.cliff, 2));
  EXPECT_EQ(io::readWholeFile((dir / "a.lhmp").string()),
            io::readWholeFile((dir / "b.lhmp").string()));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lhmp::classical
