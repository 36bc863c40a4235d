#pragma once
// Flow-aware path planning with OMPL (issue #6): RRT* (default) or InformedRRT* on SE(2) with
// Reeds–Shepp curves or on R², over an occupancy map inflated by the robot radius, minimising the
// FlowObjective. Seeded (ompl::RNG::setSeed before anything is created) and iteration- or
// time-terminated.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/planner/FlowObjective.hpp"

namespace lhmp::io {
template <class S>
class Fields;
}

namespace lhmp::planner {

enum class StateSpaceKind { kReedsShepp, kR2 };
enum class PlannerKind { kRrtStar, kInformedRrtStar };

/// Every setting of a plan; in-class values are the defaults (configs/atc/plan.yaml,
/// docs/planner.md).
struct PlannerOptions {
  StateSpaceKind state_space = StateSpaceKind::kReedsShepp;  ///< "reeds_shepp" | "r2"
  double turning_radius_m = 0.5;                             ///< Reeds–Shepp, as published
  PlannerKind planner = PlannerKind::kRrtStar;               ///< "rrtstar" | "informed_rrtstar"
  unsigned iterations = 5000;  ///< stop after this many planner iterations (0 = no limit)
  double time_limit_s = 0.0;   ///< stop after this wall time (0 = no limit); one of the two > 0
  double range_m = 3.0;        ///< longest tree edge (RRT* range)
  double goal_bias = 0.05;
  double rewire_factor = 1.1;
  /// Neighbours by k-nearest (true) or by the shrinking RRT* radius capped at range_m (false, the
  /// default: k-nearest links far-apart states early on, and every such edge costs a long
  /// Reeds–Shepp evaluation).
  bool k_nearest = false;
  double robot_radius_m = 0.3;           ///< occupancy inflation
  double collision_resolution_m = 0.05;  ///< collision-check step along motions
  std::uint32_t seed = 42;               ///< ompl::RNG seed (> 0)
  double output_step_m = 0.1;            ///< spacing of the returned path states
  // Objective.
  FlowCostKind cost = FlowCostKind::kDtc;  ///< "dtc" | "upstream" | "intensity"
  std::optional<double> w_c;               ///< MoD weight; unset = defaultFlowWeight(cost)
  double w_d = 1.0;
  double w_q = 1.0;
  double v_max_mps = 0.5;
  double dtc_cap = 10.0;
  double cost_resolution_m = 0.2;
  TimeMode time_mode = TimeMode::kFixed;  ///< "fixed" | "straight_line"
  /// Cell size of the MoD cost table the planner reads (CostGrid); 0 = query the map on every
  /// piece (exact, slow). Reported metrics always query the map exactly.
  double cost_cache_m = 0.25;
  int cost_cache_heading_bins = 64;
  int threads = 0;  ///< threads for building the table (0 = all cores)

  double effectiveWc() const { return w_c ? *w_c : defaultFlowWeight(cost); }
  /// Throws InvalidArgument "key = value; rule".
  void validate() const;
  /// Its keys (flat: the file is one mapping), docs and rules (lhmp/io/ConfigBinding.hpp).
  static const io::Fields<PlannerOptions>& fields();
};

/// Reads a planner YAML (flat keys named as the fields above; unknown keys are errors; absent keys
/// keep their defaults). Throws IoError / ParseError / InvalidArgument naming the file and key.
PlannerOptions loadPlannerOptions(const std::string& yaml_path);
/// The effective options as YAML text (written next to outputs).
std::string toYaml(const PlannerOptions& options);

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

struct PlanRequest {
  Pose2 start;
  Pose2 goal;
  double time_s = 0.0;  ///< T in the map's time base (epoch seconds for ATC)
};

/// One named start/goal query of a pairs file.
struct NamedRequest {
  std::string name;
  PlanRequest request;
};

/// Reads a pairs file: `pairs:` a list of {name, start: [x, y, yaw], goal: [x, y, yaw], time}
/// (yaw optional, default 0; time in the map's time base). Unknown keys are errors. Throws
/// IoError / ParseError / InvalidArgument naming the file, the entry and the key.
std::vector<NamedRequest> loadPlanPairs(const std::string& yaml_path);

/// The outcome of one plan. Metrics are evaluated on the returned path's pieces with the same
/// objective (so mod_cost is meaningful for a w_c = 0 run too).
struct PlanResult {
  bool solved = false;  ///< an exact solution was found
  std::string status;   ///< OMPL's status text ("Exact solution", "Approximate solution", ...)
  std::vector<Pose2> waypoints;  ///< the planner's path states
  std::vector<Pose2> path;       ///< waypoints interpolated at output_step_m
  double length_m = 0.0;
  double mod_cost = 0.0;               ///< ∫ c_mod ds along the path (unweighted)
  double total_cost = 0.0;             ///< objective cost of the path
  double against_flow_fraction = 0.0;  ///< share of length against the dominant heading
  double time_s = 0.0;                 ///< planning wall time
  unsigned iterations = 0;
  double first_solution_time_s = -1.0;  ///< −1 if none
  unsigned first_solution_iteration = 0;
  double first_solution_cost = -1.0;
  double cost_grid_s = 0.0;      ///< time spent tabulating the MoD cost (part of time_s)
  bool all_states_free = false;  ///< every returned path state passes the (inflated) free test
};

class FlowPlanner {
 public:
  /// occupancy: the raw map (inflated here by options.robot_radius_m). map may be null only if
  /// w_c = 0 (mod_cost and against_flow_fraction are then 0). Throws InvalidArgument on bad
  /// options or a cost the map cannot answer.
  FlowPlanner(const occupancy::OccupancyMap& occupancy, std::shared_ptr<const MapOfDynamics> map,
              const PlannerOptions& options);

  /// Plans one query. Throws InvalidArgument if the start or goal is off the map or not free
  /// (naming the point, the map and the robot radius). Not thread-safe (OMPL's global seed).
  PlanResult plan(const PlanRequest& request) const;

  const occupancy::OccupancyMap& occupancy() const { return occupancy_; }
  const PlannerOptions& options() const { return options_; }
  const std::shared_ptr<const FlowCost>& flowCost() const { return flow_; }

 private:
  occupancy::OccupancyMap occupancy_;  // inflated
  std::shared_ptr<const FlowCost> flow_;
  PlannerOptions options_;
  double bx0_, bx1_, by0_, by1_;  // sampling bounds: bounding box of free cells
};

}  // namespace lhmp::planner
