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
          .choice("preset", &C::preset,
                  "the defaults: lhmp (ours) or authors_python (online-mod); keys override",
                  io::Choices<std::string>{{"lhmp", "lhmp"}, {"authors_python", "authors_python"}})
          .section(&C::cliff, CliffMapOptions::fields())
          .section(&C::online, OnlineCliffOptions::fields())
          .writtenIf([](const C& c) { return c.type == "online-cliff"; })
          .section(&C::sequence, SequenceOptions::fields());
  return f;
}

}  // namespace

void applyCliffPreset(CliffBuildConfig& c, const std::string& preset) {
  if (preset == "lhmp") {
    const CliffBuildConfig d;
    c.cliff = d.cliff;
    c.online = d.online;
  } else if (preset == "authors_python") {
    // online-mod (test-bai-cpu/online-mod): config_atc.yaml and the code it drives; each line
    // names the option's source in docs/classical.md.
    CliffMapOptions& m = c.cliff;
    m = CliffMapOptions{};
    m.grid_step_m = 1.0;                       // step: 1
    m.radius_m = 1.0;                          // radius: 1 (distances <= radius)
    m.min_samples = 1;                         // every location with data is fitted
    m.grid_extent = GridExtent::kBoundingBox;  // batch_process_data.py _create_grid_centers
    m.heading_decimals = 3;                    // process_new_batch: round(mod(angle, 2π), 3)
    CliffFitOptions& f = m.fit;
    f.bandwidth = BandwidthRule::kOriginSpread;  // mean_shift.py isotropic bandwidth
    f.mode_merge = ModeMerge::kAbsolute;  // mean_shift.py _fit_parallel, _prune_cluster_step1
    f.group_distance = 1.0;               // group_distance_tolerance: 1
    f.min_cluster_size = 5;               // too_few_data_thres: 5
    f.mean_shift_tolerance = 1e-5;        // convergence_thres_ms: 1e-5
    f.mean_shift_max_iterations = 100;    // max_iter_ms: 100
    f.em_init = EmInit::kModeDecade;      // expectation_maximization.py start
    f.em_data = EmData::kClustered;       // mod_build_base.py pruned_data_after_ms
    f.em_stop = EmStop::kSum;             // summed log-likelihood
    f.em_tolerance = 1e-5;                // convergence_thres_em: 1e-5
    f.em_max_iterations = 100;            // max_iter_em: 100
    f.zero_below_eps = true;              // r[r < eps] = 0
    f.min_variance = 1e-4;                // variances below 1e-4 removed
    f.max_condition = 1e10;               // condition numbers above 1e10 removed
    OnlineCliffOptions& o = c.online;
    o = OnlineCliffOptions{};
    o.decay = 0.5;                                             // decay_rate: 0.5
    o.novelty_threshold = 0.1;                                 // combine_thres: 0.1
    o.min_eigenvalue = 1e-12;                                  // no repair there; ours only floors
    o.fit_state = OnlineCliffOptions::FitState::kParameters;   // build_cliff / combine_cliff
    o.empty_cells = OnlineCliffOptions::EmptyCells::kKeep;     // GridData keeps importance_value
    o.state_decimals = 5;                                      // rows rounded to 5 decimals
    o.motion_ratio = OnlineCliffOptions::MotionRatio::kCount;  // motion_ratio = len(data)
  } else {
    throw InvalidArgument(validate::message(
        "preset", validate::show(preset),
        std::string("must be one of ") + kCliffPresets + " (CLiFF and Online CLiFF presets)"));
  }
  c.preset = preset;
}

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
  io::applyPresetKey(root, path, [&](const std::string& name) { applyCliffPreset(c, name); });
  io::ConfigMarks marks;
  configFields().read(root, path, c, &marks);
  c.online.map = c.cliff;
  io::checkWithMarks([&] { c.validate(); }, path, marks);
  return c;
}

std::string toYaml(const CliffBuildConfig& c) { return configFields().toYaml(c); }

}  // namespace lhmp::cliff
