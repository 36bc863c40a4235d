// lhmp import-torch's mapping (TorchImport.hpp) without torch: synthetic state_dicts with the
// official key names. The numbers against PyTorch itself are checked by torch_golden_test.py.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "lhmp/mod/Error.hpp"
#include "lhmp/nemo/Network.hpp"
#include "lhmp/nemo/TorchImport.hpp"

namespace lhmp::nemo {
namespace {

using ::testing::HasSubstr;

// A state_dict of the config's official model with value(key, flat index) everywhere.
TensorFile stateDict(const NetworkConfig& c, bool v2) {
  TensorFile f;
  auto add = [&](const std::string& name, std::vector<std::int64_t> shape) {
    NamedTensor t;
    t.name = name;
    t.dtype = "float32";
    t.shape = shape;
    std::int64_t n = 1;
    for (auto d : shape) n *= d;
    t.values.resize(n);
    for (std::int64_t i = 0; i < n; ++i)
      t.values[i] = static_cast<float>(f.tensors.size() * 1000 + i % 997) * 1e-3f;
    f.tensors.push_back(t);
  };
  add("feature_grid", {c.grid_height, c.grid_width, c.grid_features});
  if (c.time_encoding == TimeEncoding::kNone) {  // MoDGMMFeatureModel
    add("net.0.weight", {c.spatial_hidden, 2 + c.grid_features});
    add("net.0.bias", {c.spatial_hidden});
    add("net.3.weight", {c.spatial_hidden});
    add("net.3.bias", {c.spatial_hidden});
    add("net.4.weight", {c.spatial_out, c.spatial_hidden});
    add("net.4.bias", {c.spatial_out});
    add("net.7.weight", {c.spatial_out});
    add("net.7.bias", {c.spatial_out});
    add("net.8.weight", {6 * c.components, c.spatial_out});
    add("net.8.bias", {6 * c.components});
  } else if (c.usesFilm()) {
    add("xy_net.0.weight", {c.spatial_hidden, 2 + c.grid_features});
    add("xy_net.0.bias", {c.spatial_hidden});
    if (v2) {
      add("xy_net.3.weight", {c.spatial_hidden});
      add("xy_net.3.bias", {c.spatial_hidden});
    }
    add(v2 ? "xy_net.4.weight" : "xy_net.2.weight", {c.spatial_out, c.spatial_hidden});
    add(v2 ? "xy_net.4.bias" : "xy_net.2.bias", {c.spatial_out});
    if (v2) {
      add("xy_net.7.weight", {c.spatial_out});
      add("xy_net.7.bias", {c.spatial_out});
    }
    add("net.0.linear.weight", {c.siren_hidden, 1});
    add("net.0.linear.bias", {c.siren_hidden});
    add("net.1.linear.weight", {c.spatial_out, c.siren_hidden});
    add("net.1.linear.bias", {c.spatial_out});
    if (v2) {
      add("net.3.weight", {c.spatial_out});
      add("net.3.bias", {c.spatial_out});
    }
    add("film.0.weight", {2 * c.spatial_out, c.spatial_out});
    add("film.0.bias", {2 * c.spatial_out});
    add("head.weight", {6 * c.components, c.spatial_out});
    add("head.bias", {6 * c.components});
  } else {
    const bool grid = c.time_encoding == TimeEncoding::kGrid;
    const int ft = grid ? c.time_grid_features : 2 * c.fourier_frequencies;
    if (grid) add("time_grid", {c.time_grid_bins, c.time_grid_features});
    add("net.0.weight", {c.spatial_hidden, 3 + c.grid_features + ft});
    add("net.0.bias", {c.spatial_hidden});
    add("net.2.weight", {c.spatial_out, c.spatial_hidden});
    add("net.2.bias", {c.spatial_out});
    add("net.4.weight", {6 * c.components, c.spatial_out});
    add("net.4.bias", {6 * c.components});
  }
  return f;
}

NemoConfig small(TimeEncoding enc, bool layer_norm = false) {
  NemoConfig cfg;
  cfg.network.grid_height = 4;
  cfg.network.grid_width = 5;
  cfg.network.grid_features = 3;
  cfg.network.spatial_hidden = 7;
  cfg.network.spatial_out = 6;
  cfg.network.siren_hidden = 5;
  cfg.network.time_encoding = enc;
  cfg.network.time_grid_bins = 4;
  cfg.network.time_grid_features = 2;
  cfg.network.fourier_frequencies = 3;
  cfg.network.components = 2;
  cfg.network.layer_norm = layer_norm;
  return cfg;
}

// The static MoDGMMFeatureModel's config (configs/atc/nemo_feature_static.yaml, small sizes).
NemoConfig smallStatic() {
  NemoConfig cfg = small(TimeEncoding::kNone, true);
  cfg.network.grid_index = GridIndex::kUnit;
  cfg.normalization.time_mode = TimeMode::kStatic;
  return cfg;
}

std::string importError(const TensorFile& sd, const NemoConfig& cfg) {
  try {
    importOfficialStateDict(sd, cfg, "ckpt.pt");
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no error)";
}

int count(const std::string& s, const std::string& needle) {
  int n = 0;
  for (auto i = s.find(needle); i != std::string::npos; i = s.find(needle, i + 1)) ++n;
  return n;
}

const NamedTensor& get(const TensorFile& f, const std::string& key) {
  const NamedTensor* t = f.find(key);
  if (!t) throw std::runtime_error("no " + key);
  return *t;
}

TEST(TorchImport, SirenLayoutTransposesLinearWeightsAndCopiesTheGrid) {
  const NemoConfig cfg = small(TimeEncoding::kSiren);
  const TensorFile sd = stateDict(cfg.network, false);
  const NemoModel m = importOfficialStateDict(sd, cfg, "ckpt.pt");
  const ParamLayout L(cfg.network);
  ASSERT_EQ(m.params.size(), L.total);
  // Grid [H, W, C] C order = ours (row y, column x, feature).
  const auto& g = get(sd, "feature_grid").values;
  for (std::size_t i = 0; i < g.size(); ++i) ASSERT_EQ(m.params[L.grid + i], g[i]);
  // Linear [out, in] row-major → column-major: ours (o, i) at o + out·i is torch's o·in + i.
  const auto& w = get(sd, "film.0.weight").values;
  for (int o = 0; o < L.film.out; ++o)
    for (int i = 0; i < L.film.in; ++i)
      ASSERT_EQ(m.params[L.film.w + o + static_cast<std::size_t>(L.film.out) * i],
                w[static_cast<std::size_t>(o) * L.film.in + i]);
  const auto& hb = get(sd, "head.bias").values;
  for (int o = 0; o < L.head.out; ++o) ASSERT_EQ(m.params[L.head.b + o], hb[o]);
  const auto& s1 = get(sd, "net.0.linear.weight").values;
  for (int o = 0; o < L.siren1.out; ++o) ASSERT_EQ(m.params[L.siren1.w + o], s1[o]);
  EXPECT_THAT(m.info_json, HasSubstr("MoDGMMSirenHybridModel"));
}

TEST(TorchImport, FourierFirstLayerColumnsAreReordered) {
  // Official input [x, y, t, f_s (3), sin f0..f2, cos f0..f2]; ours [x, y, t, sin f0, cos f0,
  // sin f1, cos f1, sin f2, cos f2, f_s (3)].
  const NemoConfig cfg = small(TimeEncoding::kFourier);
  const TensorFile sd = stateDict(cfg.network, false);
  const NemoModel m = importOfficialStateDict(sd, cfg, "ckpt.pt");
  const ParamLayout L(cfg.network);
  const auto& w = get(sd, "net.0.weight").values;
  const int in = L.sp1.in, out = L.sp1.out;
  ASSERT_EQ(in, 3 + 6 + 3);
  const int torch_col[12] = {0, 1, 2, 6, 9, 7, 10, 8, 11, 3, 4, 5};
  for (int o = 0; o < out; ++o)
    for (int i = 0; i < in; ++i)
      ASSERT_EQ(m.params[L.sp1.w + o + static_cast<std::size_t>(out) * i],
                w[static_cast<std::size_t>(o) * in + torch_col[i]])
          << "column " << i;
}

TEST(TorchImport, TimeGridFirstLayerColumnsAreReordered) {
  const NemoConfig cfg = small(TimeEncoding::kGrid);
  const TensorFile sd = stateDict(cfg.network, false);
  const NemoModel m = importOfficialStateDict(sd, cfg, "ckpt.pt");
  const ParamLayout L(cfg.network);
  const auto& w = get(sd, "net.0.weight").values;
  const int in = L.sp1.in, out = L.sp1.out;
  ASSERT_EQ(in, 3 + 2 + 3);
  const int torch_col[8] = {0, 1, 2, 6, 7, 3, 4, 5};
  for (int o = 0; o < out; ++o)
    for (int i = 0; i < in; ++i)
      ASSERT_EQ(m.params[L.sp1.w + o + static_cast<std::size_t>(out) * i],
                w[static_cast<std::size_t>(o) * in + torch_col[i]]);
  const auto& tg = get(sd, "time_grid").values;
  for (std::size_t i = 0; i < tg.size(); ++i) ASSERT_EQ(m.params[L.time_grid + i], tg[i]);
}

TEST(TorchImport, V2LayerNormsLandInTheirSlots) {
  const NemoConfig cfg = small(TimeEncoding::kSiren, true);
  const TensorFile sd = stateDict(cfg.network, true);
  const NemoModel m = importOfficialStateDict(sd, cfg, "ckpt.pt");
  const ParamLayout L(cfg.network);
  const auto& g = get(sd, "net.3.weight").values;
  const auto& b = get(sd, "xy_net.7.bias").values;
  for (int i = 0; i < L.ln_t.n; ++i) ASSERT_EQ(m.params[L.ln_t.g + i], g[i]);
  for (int i = 0; i < L.ln2.n; ++i) ASSERT_EQ(m.params[L.ln2.b + i], b[i]);
}

TEST(TorchImport, WrongShapeNamesKeyShapesAndConfigKeys) {
  NemoConfig cfg = small(TimeEncoding::kSiren);
  TensorFile sd = stateDict(cfg.network, false);
  cfg.network.grid_features = 4;  // the checkpoint has 3
  try {
    importOfficialStateDict(sd, cfg, "best.pt");
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    const std::string msg = e.what();
    EXPECT_THAT(msg, HasSubstr("best.pt: "));
    EXPECT_THAT(msg, HasSubstr("key 'feature_grid': expected shape [4, 5, 4] = "
                               "[network.grid_height, network.grid_width, network.grid_features]"
                               ", found [4, 5, 3]"));
    EXPECT_THAT(msg,
                HasSubstr("key 'xy_net.0.weight': expected shape [7, 6] = "
                          "[network.spatial_hidden, 2 + network.grid_features], found [7, 5]"));
  }
}

TEST(TorchImport, MissingAndUnexpectedKeysAndTheVariantHint) {
  // A v2 checkpoint against a config without LayerNorm.
  const NemoConfig cfg = small(TimeEncoding::kSiren, false);
  const TensorFile sd = stateDict(cfg.network, true);
  try {
    importOfficialStateDict(sd, cfg, "best.pt");
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    const std::string msg = e.what();
    EXPECT_THAT(msg, HasSubstr("does not fit MoDGMMSirenHybridModel (the config's "
                               "network.time_encoding = siren, network.layer_norm = false)"));
    EXPECT_THAT(msg, HasSubstr("missing key 'xy_net.2.weight' (expected shape [6, 7]"));
    EXPECT_THAT(msg, HasSubstr("unexpected key 'net.3.weight' (shape [6])"));
    EXPECT_THAT(msg, HasSubstr("the keys and shapes are those of MoDGMMSirenHybridModel_v2: set "
                               "network.time_encoding: siren, network.layer_norm: true"));
  }
  // A Fourier checkpoint against a time-grid config.
  const NemoConfig grid = small(TimeEncoding::kGrid);
  try {
    importOfficialStateDict(stateDict(small(TimeEncoding::kFourier).network, false), grid, "x.pt");
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing key 'time_grid'"));
    EXPECT_THAT(e.what(), HasSubstr("set network.time_encoding: fourier"));
  }
}

TEST(TorchImport, StaticFeatureModelLayerNormsAndHeadLandInTheirSlots) {
  const NemoConfig cfg = smallStatic();
  const TensorFile sd = stateDict(cfg.network, false);
  const NemoModel m = importOfficialStateDict(sd, cfg, "feature_best.pt");
  const ParamLayout L(cfg.network);
  EXPECT_EQ(L.input_dim, 2 + cfg.network.grid_features);  // [x̂, ŷ, f_s]: no time column
  EXPECT_EQ(L.film.out, 0);
  EXPECT_EQ(m.params.size(), L.total);
  const auto& w0 = get(sd, "net.0.weight").values;                  // [7, 5]: (o, i) at o * 5 + i
  EXPECT_EQ(m.params[L.sp1.w + 2 * L.sp1.out + 4], w0[4 * 5 + 2]);  // column 2 = f_s[0]
  EXPECT_EQ(m.params[L.ln1.g + 3], get(sd, "net.3.weight").values[3]);
  EXPECT_EQ(m.params[L.ln1.b + 6], get(sd, "net.3.bias").values[6]);
  EXPECT_EQ(m.params[L.sp2.b + 5], get(sd, "net.4.bias").values[5]);
  EXPECT_EQ(m.params[L.ln2.g + 1], get(sd, "net.7.weight").values[1]);
  const auto& h = get(sd, "net.8.weight").values;  // [12, 6]
  EXPECT_EQ(m.params[L.head.w + 4 * L.head.out + 11], h[11 * 6 + 4]);
  EXPECT_EQ(m.params[L.head.b + 11], get(sd, "net.8.bias").values[11]);
  EXPECT_THAT(m.info_json, HasSubstr("MoDGMMFeatureModel"));
  EXPECT_EQ(officialModelFor(cfg.network), OfficialModel::kFeature);
  EXPECT_EQ(guessOfficialModel(sd), OfficialModel::kFeature);
}

TEST(TorchImport, StaticFeatureModelNeedsItsLookupLayerNormAndAStaticTimeMode) {
  const TensorFile sd = stateDict(smallStatic().network, false);
  NemoConfig cfg = smallStatic();
  cfg.network.grid_index = GridIndex::kCentered;
  EXPECT_THAT(importError(sd, cfg), HasSubstr("MoDGMMFeatureModel needs network.layer_norm: true, "
                                              "network.grid_index: unit"));
  cfg = smallStatic();
  cfg.network.layer_norm = false;
  EXPECT_THAT(importError(sd, cfg), HasSubstr("needs network.layer_norm: true"));
  cfg = smallStatic();
  cfg.normalization.time_mode = TimeMode::kDay;
  EXPECT_THAT(importError(sd, cfg),
              HasSubstr("normalization.time_mode = day; network.time_encoding = none has no time "
                        "input"));
  // The other classes index their grid centred: a unit config is refused for them.
  NemoConfig siren = small(TimeEncoding::kSiren);
  siren.network.grid_index = GridIndex::kUnit;
  EXPECT_THAT(importError(stateDict(small(TimeEncoding::kSiren).network, false), siren),
              HasSubstr("MoDGMMSirenHybridModel needs network.layer_norm: false, "
                        "network.grid_index: centered"));
}

TEST(TorchImport, ConcatenatedModelsWithLayerNormAreRefusedNotLeftWithZeroGains) {
  // The official time-grid and Fourier classes have no LayerNorm; a config with one used to
  // import with its gains left 0 (every output the LayerNorm bias) instead of an error.
  for (const TimeEncoding enc : {TimeEncoding::kGrid, TimeEncoding::kFourier}) {
    const NemoConfig cfg = small(enc, true);
    EXPECT_THAT(importError(stateDict(small(enc).network, false), cfg),
                HasSubstr("needs network.layer_norm: false"))
        << toString(enc);
  }
}

TEST(TorchImport, HintsNameOnlyAClassWhoseKeysAndShapesFit) {
  // The static model's keys (net.0, net.3, net.4, net.7, net.8) against the main model's config:
  // the hint is MoDGMMFeatureModel with its own sizes, never MoDGMMFeatureFFModel (whose net.0 /
  // net.4 names it shares, with other shapes).
  NemoConfig feature = smallStatic();
  feature.network.grid_height = 6;
  feature.network.grid_width = 6;
  const TensorFile fsd = stateDict(feature.network, false);
  std::string msg = importError(fsd, small(TimeEncoding::kSiren));
  EXPECT_THAT(msg, HasSubstr("the keys and shapes are those of MoDGMMFeatureModel: set "
                             "network.time_encoding: none, network.layer_norm: true, "
                             "network.grid_index: unit, network.grid_height: 6, "
                             "network.grid_width: 6, normalization.time_mode: static"));
  EXPECT_EQ(count(msg, "the keys and shapes are those of"), 1) << msg;
  EXPECT_THAT(msg, ::testing::Not(HasSubstr("MoDGMMFeatureFFModel")));
  msg = importError(fsd, small(TimeEncoding::kFourier));
  EXPECT_THAT(msg, HasSubstr("the keys and shapes are those of MoDGMMFeatureModel"));
  EXPECT_EQ(count(msg, "the keys and shapes are those of"), 1) << msg;

  // The main model's state_dict against the static config: MoDGMMSirenHybridModel only.
  msg = importError(stateDict(small(TimeEncoding::kSiren).network, false), smallStatic());
  EXPECT_THAT(msg, HasSubstr("does not fit MoDGMMFeatureModel"));
  EXPECT_THAT(msg, HasSubstr("the keys and shapes are those of MoDGMMSirenHybridModel: set "
                             "network.time_encoding: siren, network.layer_norm: false, "
                             "network.grid_index: centered"));
  EXPECT_EQ(count(msg, "the keys and shapes are those of"), 1) << msg;

  // The right class with other sizes: the hint names the sizes to set.
  NemoConfig big = small(TimeEncoding::kFourier);
  big.network.grid_features = 5;
  big.network.fourier_frequencies = 2;
  msg = importError(stateDict(big.network, false), small(TimeEncoding::kFourier));
  EXPECT_THAT(msg, HasSubstr("the keys and shapes are those of MoDGMMFeatureFFModel: set "
                             "network.time_encoding: fourier, network.layer_norm: false, "
                             "network.grid_features: 5, network.fourier_frequencies: 2"));

  // Keys of the static model whose shapes fit no class (a head of 7 rows): no hint at all.
  TensorFile broken = fsd;
  for (auto& t : broken.tensors)
    if (t.name == "net.8.weight") {
      t.shape = {7, feature.network.spatial_out};
      t.values.resize(7 * feature.network.spatial_out);
    }
  msg = importError(broken, small(TimeEncoding::kSiren));
  EXPECT_THAT(msg, HasSubstr("does not fit MoDGMMSirenHybridModel"));
  EXPECT_EQ(count(msg, "the keys and shapes are those of"), 0) << msg;
  EXPECT_EQ(guessOfficialModel(broken), std::nullopt);
  EXPECT_TRUE(fittingOfficialModels(broken, NetworkConfig{}).empty());
}

TEST(TorchImport, RefusesTheConcatModeOfTheHybridModel) {
  // mode = "concat": no film.* keys and the head reads [h_xy, h_t] (2 × spatial_out features).
  const NemoConfig cfg = small(TimeEncoding::kSiren);
  TensorFile sd = stateDict(cfg.network, false);
  std::vector<NamedTensor> kept;
  for (auto& t : sd.tensors)
    if (t.name.rfind("film.", 0) != 0) kept.push_back(t);
  sd.tensors = kept;
  NamedTensor* head = nullptr;
  for (auto& t : sd.tensors)
    if (t.name == "head.weight") head = &t;
  ASSERT_NE(head, nullptr);
  head->shape = {6 * cfg.network.components, 2 * cfg.network.spatial_out};
  head->values.assign(6 * cfg.network.components * 2 * cfg.network.spatial_out, 0.5f);
  try {
    importOfficialStateDict(sd, cfg, "concat.pt");
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing key 'film.0.weight'"));
    EXPECT_THAT(e.what(),
                HasSubstr("key 'head.weight': expected shape [12, 6] = "
                          "[6 × network.components, network.spatial_out], found [12, 12]"));
    EXPECT_THAT(e.what(), HasSubstr("mode = \"concat\""));
  }
}

TEST(TorchImport, RefusesOtherSirenFrequenciesAndNonFiniteValues) {
  NemoConfig cfg = small(TimeEncoding::kSiren);
  TensorFile sd = stateDict(cfg.network, false);
  cfg.network.siren_omega_first = 20;
  EXPECT_THROW(
      {
        try {
          importOfficialStateDict(sd, cfg, "b.pt");
        } catch (const InvalidArgument& e) {
          EXPECT_THAT(e.what(), HasSubstr("network.siren_omega_first = 20"));
          throw;
        }
      },
      InvalidArgument);
  cfg.network.siren_omega_first = 30;
  sd.tensors[3].values[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(
      {
        try {
          importOfficialStateDict(sd, cfg, "b.pt");
        } catch (const InvalidArgument& e) {
          EXPECT_THAT(e.what(),
                      HasSubstr("key '" + sd.tensors[3].name + "': value 1 is not finite"));
          throw;
        }
      },
      InvalidArgument);
}

TEST(TorchImport, GuessesTheOfficialClassFromTheKeys) {
  EXPECT_EQ(guessOfficialModel(stateDict(small(TimeEncoding::kSiren).network, false)),
            OfficialModel::kSirenHybrid);
  EXPECT_EQ(guessOfficialModel(stateDict(small(TimeEncoding::kSiren, true).network, true)),
            OfficialModel::kSirenHybridV2);
  EXPECT_EQ(guessOfficialModel(stateDict(small(TimeEncoding::kGrid).network, false)),
            OfficialModel::kTimeGrid);
  EXPECT_EQ(guessOfficialModel(stateDict(small(TimeEncoding::kFourier).network, false)),
            OfficialModel::kFourier);
  EXPECT_EQ(guessOfficialModel(stateDict(smallStatic().network, false)), OfficialModel::kFeature);
  EXPECT_EQ(guessOfficialModel(TensorFile{}), std::nullopt);
}

std::string tensorFileBytes(const std::string& header, const std::string& payload) {
  std::string s = "LHMPTNSR";
  const std::uint64_t n = header.size();
  s.append(reinterpret_cast<const char*>(&n), 8);
  return s + header + payload;
}

TEST(TorchImport, ReadsTensorFilesAndRejectsBrokenOnes) {
  const auto dir = std::filesystem::temp_directory_path() / "lhmp_torch_import_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "t.tensors").string();
  const float vals[3] = {1.5f, -2.0f, 3.25f};
  const std::string payload(reinterpret_cast<const char*>(vals), sizeof(vals));
  auto write = [&](const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; };
  write(tensorFileBytes(R"({"format":"lhmp-tensors","version":1,"container":"model",)"
                        R"("tensors":[{"name":"a","dtype":"float64","shape":[1,3],"offset":0,)"
                        R"("count":3}]})",
                        payload));
  const TensorFile f = readTensorFile(path);
  ASSERT_EQ(f.tensors.size(), 1u);
  EXPECT_EQ(f.container, "model");
  EXPECT_EQ(f.tensors[0].dtype, "float64");
  EXPECT_EQ(f.tensors[0].shape, (std::vector<std::int64_t>{1, 3}));
  EXPECT_EQ(f.tensors[0].values, (std::vector<float>{1.5f, -2.0f, 3.25f}));

  write(tensorFileBytes(R"({"format":"lhmp-tensors","version":1,"tensors":[{"name":"a",)"
                        R"("shape":[2,2],"offset":0,"count":3}]})",
                        payload));
  EXPECT_THROW(
      {
        try {
          readTensorFile(path);
        } catch (const ParseError& e) {
          EXPECT_THAT(e.what(), HasSubstr("tensor 'a' has shape [2, 2] but 3 values"));
          throw;
        }
      },
      ParseError);
  write(tensorFileBytes(R"({"format":"lhmp-tensors","version":1,"tensors":[{"name":"a",)"
                        R"("shape":[3],"offset":8,"count":3}]})",
                        payload));
  EXPECT_THROW(readTensorFile(path), ParseError);
  write("PK\x03\x04 a zip");
  EXPECT_THROW(readTensorFile(path), ParseError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lhmp::nemo
