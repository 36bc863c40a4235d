// The config-binding layer (lhmp/io/ConfigBinding.hpp) on a small options struct: defaults kept,
// unknown keys list the known ones, every rule's message shape, enum errors list the choices,
// toYaml reads back to the same struct, and the JSON visit and docs rows.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lhmp/io/ConfigBinding.hpp"
#include "lhmp/io/YamlUtil.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::io {
namespace {

using ::testing::HasSubstr;

enum class Colour { kRed, kGreen };

struct Inner {
  int count = 3;
  double rate = 0.5;
};

struct Opts {
  double step_s = 0.4;
  int order = 2;
  unsigned iterations = 100;
  std::uint64_t seed = 42;
  bool flag = false;
  std::string name = "plain";
  Colour colour = Colour::kRed;
  std::vector<double> horizons_s = {1.0, 2.5};
  double x = 0.0, y = 0.0, yaw = 0.0;
  std::optional<double> weight;
  double tolerance = 1e-5;
  Inner inner;
};

double weightShown(const Opts& o) { return o.weight.value_or(7.0); }

const Fields<Inner>& innerFields() {
  static const auto f = Fields<Inner>("inner")
                            .field("count", &Inner::count, "how many", Rule::atLeast(1))
                            .field("rate", &Inner::rate, "a rate", Rule::closedOpen(0, 1));
  return f;
}

const Fields<Opts>& optsFields() {
  static const auto f =
      Fields<Opts>("opts")
          .field("step_s", &Opts::step_s, "time step [s]", Rule::positive())
          .field("order", &Opts::order, "order", Rule::closed(0, 8))
          .field("iterations", &Opts::iterations, "iterations")
          .field("seed", &Opts::seed, "seed")
          .field("flag", &Opts::flag, "a switch")
          .field("name", &Opts::name, "a name")
          .choice("colour", &Opts::colour, "the colour",
                  Choices<Colour>{{"red", Colour::kRed}, {"green", Colour::kGreen}})
          .field("horizons_s", &Opts::horizons_s, "horizons [s]", Rule::positive())
          .tuple("origin", {&Opts::x, &Opts::y, &Opts::yaw}, "origin", {"x", "y", "yaw"},
                 {Rule::finite(), Rule::finite(), Rule::equalTo(0).because("no rotation")})
          .field("weight", &Opts::weight, "weight (unset: 7)", Rule::nonNegative(), &weightShown)
          .group(Fields<Opts>("solver").field("tolerance", &Opts::tolerance, "tolerance",
                                              Rule::positive()))
          .section(&Opts::inner, innerFields());
  return f;
}

Opts readOpts(const std::string& text, ConfigMarks* marks = nullptr) {
  Opts o;
  optsFields().read(loadYamlString(text, "t.yaml")["opts"], "t.yaml", o, marks);
  return o;
}

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ConfigBinding, AbsentKeysKeepTheStructsValues) {
  Opts o;
  o.order = 5;
  optsFields().read(loadYamlString("opts:\n  step_s: 0.1\n", "t.yaml")["opts"], "t.yaml", o);
  EXPECT_EQ(o.step_s, 0.1);
  EXPECT_EQ(o.order, 5);  // the caller's value, not the in-class default
  EXPECT_EQ(o.inner.count, 3);
  const Opts d = readOpts("other: 1\n");  // no opts section: every default
  EXPECT_EQ(d.horizons_s, Opts{}.horizons_s);
  EXPECT_NO_THROW(optsFields().check(d));
}

TEST(ConfigBinding, ReadsEveryKind) {
  const Opts o = readOpts(
      "opts:\n  step_s: 0.25\n  order: 8\n  iterations: 1e3\n  seed: 18446744073709551615\n"
      "  flag: true\n  name: a b\n  colour: green\n  horizons_s: [1, 2]\n  origin: [1, -2, 0]\n"
      "  weight: 3\n  solver:\n    tolerance: 1e-9\n  inner:\n    count: 4\n");
  EXPECT_EQ(o.step_s, 0.25);
  EXPECT_EQ(o.order, 8);
  EXPECT_EQ(o.iterations, 1000u);  // an integral number is an integer
  EXPECT_EQ(o.seed, 18446744073709551615ull);
  EXPECT_TRUE(o.flag);
  EXPECT_EQ(o.name, "a b");
  EXPECT_EQ(o.colour, Colour::kGreen);
  EXPECT_EQ(o.horizons_s, (std::vector<double>{1, 2}));
  EXPECT_EQ(o.y, -2.0);
  EXPECT_EQ(o.weight, 3.0);
  EXPECT_EQ(o.tolerance, 1e-9);
  EXPECT_EQ(o.inner.count, 4);
}

TEST(ConfigBinding, UnknownKeyListsTheKnownKeysWithFileAndLine) {
  const std::string m = messageOf([] { readOpts("opts:\n  step_s: 1\n  stepp: 2\n"); });
  EXPECT_THAT(m, HasSubstr("t.yaml:3: unknown key 'opts.stepp'; known keys: step_s, order, "
                           "iterations, seed, flag, name, colour, horizons_s, origin, weight, "
                           "solver, inner"));
  EXPECT_THAT(messageOf([] { readOpts("opts:\n  inner:\n    cnt: 1\n"); }),
              HasSubstr("t.yaml:3: unknown key 'opts.inner.cnt'; known keys: count, rate"));
  EXPECT_THAT(messageOf([] { readOpts("opts:\n  solver: {tol: 1}\n"); }),
              HasSubstr("unknown key 'opts.solver.tol'; known keys: tolerance"));
  EXPECT_THROW(readOpts("opts:\n  stepp: 2\n"), ParseError);
}

TEST(ConfigBinding, TypeErrorsNameKeyValueAndType) {
  EXPECT_THAT(messageOf([] { readOpts("opts:\n  step_s: fast\n"); }),
              HasSubstr("t.yaml:2: opts.step_s = 'fast'; must be a number"));
  EXPECT_THAT(messageOf([] { readOpts("opts:\n  order: 2.5\n"); }),
              HasSubstr("opts.order = '2.5'; must be an integer"));
  EXPECT_THAT(messageOf([] { readOpts("opts:\n  iterations: -1\n"); }),
              HasSubstr("opts.iterations = '-1'; must be a non-negative integer"));
  EXPECT_THAT(messageOf([] { readOpts("opts:\n  order: 99999999999\n"); }),
              HasSubstr("opts.order = '99999999999'; must be an integer"));
  EXPECT_THAT(messageOf([] { readOpts("opts:\n  flag: maybe\n"); }),
              HasSubstr("opts.flag = 'maybe'; must be true or false"));
  EXPECT_THAT(messageOf([] { readOpts("opts:\n  horizons_s: 3\n"); }),
              HasSubstr("opts.horizons_s = '3'; must be a list of numbers"));
  EXPECT_THAT(messageOf([] { readOpts("opts:\n  origin: [1, 2]\n"); }),
              HasSubstr("opts.origin = (a list); must be a list [x, y, yaw]"));
  EXPECT_THAT(messageOf([] { readOpts("opts:\n  inner: 3\n"); }),
              HasSubstr("t.yaml:2: opts.inner = '3'; must be a mapping of keys to values"));
  EXPECT_THROW(readOpts("opts:\n  order: two\n"), ParseError);
}

TEST(ConfigBinding, EnumErrorsListTheChoices) {
  try {
    readOpts("opts:\n  colour: blue\n");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("t.yaml:2: opts.colour = 'blue'; must be one of red, green"));
  }
}

TEST(ConfigBinding, EachRuleHasTheSameMessageShape) {
  const auto checked = [](auto set) {
    Opts o;
    set(o);
    return messageOf([&] { optsFields().check(o); });
  };
  EXPECT_EQ(checked([](Opts& o) { o.step_s = -0.1; }),
            "opts.step_s = -0.1; must be finite and > 0");
  EXPECT_EQ(checked([](Opts& o) { o.step_s = std::numeric_limits<double>::infinity(); }),
            "opts.step_s = inf; must be finite and > 0");
  EXPECT_EQ(checked([](Opts& o) { o.order = 9; }), "opts.order = 9; must be in [0, 8]");
  EXPECT_EQ(checked([](Opts& o) {
              o.horizons_s = {1, -2};
            }),
            "opts.horizons_s = [1, -2]; each must be finite and > 0");
  EXPECT_EQ(checked([](Opts& o) { o.x = std::nan(""); }), "opts.origin[0] = nan; must be finite");
  EXPECT_EQ(checked([](Opts& o) { o.yaw = 0.5; }), "opts.origin[2] = 0.5; must be 0 (no rotation)");
  EXPECT_EQ(checked([](Opts& o) { o.weight = -1; }), "opts.weight = -1; must be finite and >= 0");
  EXPECT_EQ(checked([](Opts& o) { o.tolerance = 0; }),
            "opts.solver.tolerance = 0; must be finite and > 0");
  EXPECT_EQ(checked([](Opts& o) { o.inner.count = 0; }), "opts.inner.count = 0; must be >= 1");
  EXPECT_EQ(checked([](Opts& o) { o.inner.rate = 1; }), "opts.inner.rate = 1; must be in [0, 1)");
  EXPECT_EQ(checked([](Opts& o) { o.colour = static_cast<Colour>(7); }),
            "opts.colour = ?; must be one of red, green");
  EXPECT_EQ(Rule::greaterThan(1).orInfinite().text(), "must be > 1");
  EXPECT_TRUE(Rule::greaterThan(1).orInfinite().ok(std::numeric_limits<double>::infinity()));
  EXPECT_EQ(Rule::openClosed(0, 1).text(), "must be in (0, 1]");
  EXPECT_EQ(Rule::atLeast(1).because("OMPL ignores 0").text(true), "must be >= 1 (OMPL ignores 0)");
  EXPECT_TRUE(Rule().ok(std::nan("")));
  EXPECT_FALSE(Rule::closed(0, 1).ok(std::nan("")));
}

TEST(ConfigBinding, ValidateMessagesGainTheLineOfTheKey) {
  ConfigMarks marks;
  const Opts o = readOpts("opts:\n  order: 1\n  inner:\n    rate: 3\n", &marks);
  const std::string m =
      messageOf([&] { checkWithMarks([&] { optsFields().check(o); }, "t.yaml", marks); });
  EXPECT_EQ(m, "t.yaml:4: opts.inner.rate = 3; must be in [0, 1)");
  Opts d;
  d.step_s = 0;  // not in the file: no line
  EXPECT_EQ(messageOf([&] { checkWithMarks([&] { optsFields().check(d); }, "t.yaml", marks); }),
            "t.yaml: opts.step_s = 0; must be finite and > 0");
}

TEST(ConfigBinding, RequiredKeysMustBePresent) {
  struct Map {
    std::string image;
    double resolution = 0.05;
  };
  const auto f = Fields<Map>("")
                     .field("image", &Map::image, "image file")
                     .required()
                     .field("resolution", &Map::resolution, "m per pixel", Rule::positive())
                     .required();
  Map m;
  EXPECT_THAT(messageOf([&] { f.read(loadYamlString("image: a.png\n", "m.yaml"), "m.yaml", m); }),
              HasSubstr("m.yaml: missing key 'resolution'"));
  EXPECT_NO_THROW(f.read(loadYamlString("image: a.png\nresolution: 1\n", "m.yaml"), "m.yaml", m));
  EXPECT_THAT(messageOf([&] { f.read(loadYamlString("- 1\n", "m.yaml"), "m.yaml", m); }),
              HasSubstr("the top level = (a list); must be a mapping"));
}

TEST(ConfigBinding, ToYamlReadsBackToTheSameStruct) {
  Opts o;
  o.step_s = 0.1;
  o.order = 7;
  o.iterations = 0;
  o.seed = 18446744073709551615ull;
  o.flag = true;
  o.name = "with: colon # and hash";
  o.colour = Colour::kGreen;
  o.horizons_s = {0.1, 1e-300, 60};
  o.x = -3.25;
  o.tolerance = std::numeric_limits<double>::infinity();
  o.inner.rate = 1.0 / 3.0;
  const std::string y = "opts:\n" + optsFields().toYaml(o, 2);
  const Opts back = readOpts(y);
  EXPECT_EQ(optsFields().toYaml(back), optsFields().toYaml(o)) << y;
  EXPECT_EQ(back.name, o.name);
  EXPECT_EQ(back.seed, o.seed);
  EXPECT_EQ(back.horizons_s, o.horizons_s);
  EXPECT_EQ(back.inner.rate, o.inner.rate);
  EXPECT_EQ(back.tolerance, o.tolerance);
  EXPECT_EQ(back.weight, 7.0);  // the derived value is written out
  EXPECT_THAT(y, HasSubstr("  step_s: 0.1\n"));
  EXPECT_THAT(y, HasSubstr("  solver:\n    tolerance: .inf\n"));
  EXPECT_THAT(y, HasSubstr("  inner:\n    count: 3\n"));
}

TEST(ConfigBinding, VisitAndDocsRows) {
  std::vector<std::string> keys;
  Opts o;
  optsFields().visit(o, [&](const std::vector<std::string>& path, const ConfigValue& v) {
    std::string k;
    for (const auto& p : path) k += (k.empty() ? "" : ".") + p;
    keys.push_back(k);
    if (k == "opts.colour") {
      EXPECT_EQ(std::get<std::string>(v), "red");
    }
    if (k == "opts.order") {
      EXPECT_EQ(std::get<long long>(v), 2);
    }
    if (k == "opts.weight") {
      EXPECT_EQ(std::get<double>(v), 7.0);
    }
  });
  EXPECT_EQ(keys.front(), "opts.step_s");
  EXPECT_EQ(keys.back(), "opts.inner.rate");
  EXPECT_EQ(keys.size(), 13u);
  const std::string d = optsFields().docs();
  EXPECT_THAT(d, HasSubstr("| `opts.step_s` | number | `0.4` | must be finite and > 0 | time "
                           "step [s] |\n"));
  EXPECT_THAT(d, HasSubstr("| `opts.colour` | text | `red` | one of red, green | the colour |"));
  EXPECT_THAT(d, HasSubstr("| `opts.inner.count` | integer | `3` | must be >= 1 | how many |"));
}

// yaml-cpp keeps a key given twice and answers lookups with the first: `{dt_s: 1.0, dt_s: 0.4}`
// read as 1.0 and a second section was ignored whole. The loader every config goes through
// refuses both, naming the file, both lines and the key.
TEST(YamlLoader, EmptyEndlessAndHugeFilesAreNoConfig) {
  // An empty file, or only comments, ran every default silently (a config cut to nothing).
  const auto dir = std::filesystem::temp_directory_path() / "lhmp_yaml_loader";
  std::filesystem::create_directories(dir);
  const std::string p = (dir / "c.yaml").string();
  for (const std::string text : {"", "# only a comment\n", "---\n...\n", "%%%\n"}) {
    { std::ofstream(p) << text; }
    try {
      loadYamlFile(p);
      ADD_FAILURE() << "'" << text << "' loaded as a config";
    } catch (const ParseError& e) {
      EXPECT_THAT(e.what(), HasSubstr("c.yaml: an empty YAML file (no keys")) << text;
    }
  }
  { std::ofstream(p) << "a: 1\n"; }
  EXPECT_TRUE(loadYamlFile(p)["a"]);
  // A UTF-8 byte-order mark is skipped.
  {
    std::ofstream(p) << "\xEF\xBB\xBF"
                     << "a: 1\n";
  }
  EXPECT_EQ(loadYamlFile(p)["a"].as<int>(), 1);
  // More than 16 MiB: refused before parsing (a 100 MB list took 3.8 GB); /dev/zero: a line
  // longer than LineReader's limit (it ran to the memory limit).
  {
    std::ofstream o(p);
    o << "a:\n";
    const std::string row = "  - 123456789\n";
    for (std::size_t n = 0; n < (std::size_t{17} << 20) / row.size(); ++n) o << row;
  }
  try {
    loadYamlFile(p);
    ADD_FAILURE() << "a 17 MiB config loaded";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("c.yaml: larger than 16 MiB"));
  }
  if (std::filesystem::exists("/dev/zero")) {
    try {
      loadYamlFile("/dev/zero");
      ADD_FAILURE() << "/dev/zero loaded";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("/dev/zero"));
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(YamlLoader, AFolderIsNotAnEmptyConfig) {
  // A folder opened and read as nothing: every key at its default (`lhmp train --config /tmp`
  // trained 100 epochs of the defaults, exit 0).
  const auto dir = std::filesystem::temp_directory_path();
  try {
    loadYamlFile(dir.string());
    ADD_FAILURE() << "a folder loaded as a config";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(": is a directory, not a YAML file"), std::string::npos)
        << e.what();
  }
}

TEST(YamlLoader, AKeyGivenTwiceInOneMappingIsRefused) {
  const auto load = [](const std::string& text) {
    return messageOf([&] { loadYamlString(text, "c.yaml"); });
  };
  EXPECT_EQ(load("predictor: {dt_s: 1.0, dt_s: 0.4}\n"),
            "c.yaml:1: key 'predictor.dt_s' appears twice in this mapping (also line 1, "
            "column 13)");
  EXPECT_EQ(load("predictor:\n  dt_s: 1.0\n  observe_s: 4\n  dt_s: 0.4\n"),
            "c.yaml:4: key 'predictor.dt_s' appears twice in this mapping (also line 2)");
  EXPECT_EQ(load("predictor:\n  dt_s: 1.0\n# a comment\npredictor:\n  dt_s: 0.4\n"),
            "c.yaml:4: key 'predictor' appears twice in this mapping (also line 1)");
  EXPECT_EQ(load("forecaster:\n  model: {hidden: [8]}\n  model: {hidden: [16]}\n"),
            "c.yaml:3: key 'forecaster.model' appears twice in this mapping (also line 2)");
  // Inside a list, quoted or not (one key to yaml-cpp's lookup), null keys.
  EXPECT_EQ(load("maps:\n  - {file: a.csv}\n  - file: b.csv\n    'file': c.csv\n"),
            "c.yaml:4: key 'maps[1].file' appears twice in this mapping (also line 3)");
  EXPECT_THAT(load("~: 1\nnull: 2\n"), HasSubstr("c.yaml:2: key 'null' appears twice"));
  EXPECT_THROW(loadYamlString("a: 1\na: 1\n", "c.yaml"), ParseError);
  // The same key in different mappings, anchors and aliases, and a complex key (not compared) are
  // fine.
  const YAML::Node ok = loadYamlString(
      "a: &x {dt_s: 1, b: {dt_s: 2}}\nc: *x\nlist: [{dt_s: 1}, {dt_s: 2}]\n? [1, 2]\n: 3\n"
      "d: {a: 1}\n",
      "c.yaml");
  EXPECT_EQ(ok["c"]["b"]["dt_s"].as<int>(), 2);
  EXPECT_EQ(ok["list"][1]["dt_s"].as<int>(), 2);
  // Files too: the message names the file.
  const std::string f = ::testing::TempDir() + "lhmp_duplicate_key.yaml";
  std::ofstream(f) << "opts:\n  step_s: 1\nopts:\n  step_s: 2\n";
  EXPECT_EQ(messageOf([&] { loadYamlFile(f); }),
            f + ":3: key 'opts' appears twice in this mapping (also line 1)");
}

}  // namespace
}  // namespace lhmp::io
