#pragma once
// Flow-aware path planning with OMPL (issue #6): RRT* (default), InformedRRT*, BIT*, ABIT*, or the
// guide path's A* refined by a local optimiser (issue #36, astar_refine) on SE(2) with Reeds–Shepp
// curves or on R², over an occupancy map inflated by the robot radius, minimising the
// FlowObjective. Seeded (ompl::RNG::setSeed before anything is created) and iteration- or
// time-terminated (astar_refine is deterministic and terminates by itself).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/occupancy/OccupancyMap.hpp"
#include "lhmp/planner/FlowObjective.hpp"
#include "lhmp/planner/SpaceTimeCost.hpp"

namespace ompl::base {
class SpaceInformation;
class StateSpace;
}  // namespace ompl::base

namespace lhmp::io {
template <class S>
class Fields;
}

namespace lhmp::planner {

enum class StateSpaceKind { kReedsShepp, kR2 };
/// kAstarRefine: the grid A* of guidePath() over the same objective, shortcut by a dynamic
/// programme over its nodes (state-space motions of at most range_m between them) and refined by
/// coordinate descent on the waypoints (x, y, yaw) with steps refine_step_m / 2^r for
/// refine_rounds rounds; every accepted change lowers the objective and keeps the motions valid.
enum class PlannerKind { kRrtStar, kInformedRrtStar, kBitStar, kAbitStar, kAstarRefine };
/// "rrtstar" | "informed_rrtstar" | "bitstar" | "abitstar" | "astar_refine".
std::string toString(PlannerKind kind);
/// How RRT* draws its samples: uniformly over the free bounding box (OMPL's default sampler), or
/// with probability sampler_bias near a grid-search guide path (A* over the same objective on an
/// R² grid of guide_cell_m, as the DijkstraSampler of the ROS mod planners), else uniformly.
enum class SamplerKind { kUniform, kGuidePath };
/// "uniform" | "guide_path".
std::string toString(SamplerKind kind);

/// The people term (issue #36, docs/planner.md "People"): section `people` of a planner config.
/// The planner reads weight; the layers that build the field from predictions (the app, Python)
/// read radius_m and horizon_s.
struct PeopleOptions {
  double weight = 2.0;      ///< w_p: weight of ∫ P ds (0: people play no part)
  double radius_m = 1.0;    ///< kernel radius of the rollout density [m]
  double horizon_s = 30.0;  ///< predict people this far ahead of T; P = 0 after T + horizon_s [s]
};

/// Every setting of a plan; in-class values are the defaults (configs/atc/plan.yaml,
/// docs/planner.md).
struct PlannerOptions {
  StateSpaceKind state_space = StateSpaceKind::kReedsShepp;  ///< "reeds_shepp" | "r2"
  double turning_radius_m = 0.5;                             ///< Reeds–Shepp, as published
  /// "rrtstar" | "informed_rrtstar" | "bitstar" | "abitstar" | "astar_refine" (the shipped
  /// configs/atc/plan.yaml uses astar_refine; the in-class default stays RRT*).
  PlannerKind planner = PlannerKind::kRrtStar;
  unsigned iterations = 5000;  ///< stop after this many planner iterations (0 = no limit; BIT*:
                               ///< batches; astar_refine: ignored)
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
  FlowCostKind cost = FlowCostKind::kUpstream;  ///< "dtc" | "upstream" | "intensity"
  DtcTrust dtc_trust = DtcTrust::kNone;         ///< DTC's factor: "none" | "pq" | "intensity"
  std::optional<double> w_c;                    ///< MoD weight; unset = defaultFlowWeight(cost)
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
  // Sampling (RRT* only; InformedRRT* keeps its informed sampler).
  SamplerKind sampler = SamplerKind::kGuidePath;
  double sampler_bias = 0.5;   ///< share of samples drawn near the guide path
  double guide_cell_m = 0.5;   ///< cell of the guide path's grid search [m]
  double guide_sigma_m = 1.0;  ///< spread of the samples around the guide path [m]
  // astar_refine.
  double refine_span_m = 6.0;  ///< longest shortcut of the DP over the guide nodes (guide arc) [m]
  double refine_step_m = 0.4;  ///< first descent step in x and y [m] (yaw: refine_step_m rad)
  int refine_rounds = 4;       ///< descent rounds, each with half the previous step
  PeopleOptions people;        ///< section `people`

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
  /// This query's MoD weight instead of the options' (e.g. 0: the plain shortest path on the same
  /// planner); unset = options.effectiveWc().
  std::optional<double> w_c;
  /// People near the robot (issue #36): a space-time cost field P(x, y, t) added as
  /// options.people.weight · ∫ P ds with t = time_s + arc length / v_max. Null (or weight 0): the
  /// flow-only objective exactly.
  std::shared_ptr<const SpaceTimeCost> people;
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
  double cost_grid_s = 0.0;      ///< time spent tabulating the MoD cost (part of time_s; 0 when
                                 ///< the planner had the table of this time window already)
  double guide_s = 0.0;          ///< time of the guide path's grid search (part of time_s)
  double search_s = 0.0;         ///< RRT* time (time_s − cost_grid_s − guide_s)
  bool all_states_free = false;  ///< every returned path state passes the (inflated) free test
  /// ∫ c_mod ds with each piece queried at T + arc length from the start / v_max (the time the
  /// robot gets there at v_max), whatever time_mode the search used.
  double mod_cost_timed = 0.0;
  /// ∫ P ds of the people field along the path at T + arc length / v_max (0 without people).
  double people_cost = 0.0;
  /// against_flow_fraction with each piece weighted by the observed-motion intensity at its end
  /// (FlowCost::intensityWeight: CLiFF's p, or 1 on maps without one); 0 if the weights sum to 0.
  double against_flow_fraction_weighted = 0.0;
  double guide_length_m = 0.0;  ///< length of the guide path (0 without one)
  /// Best objective cost after each improvement, as (iteration, cost) (the planner's own cost,
  /// read from the cost table when there is one).
  std::vector<std::pair<unsigned, double>> cost_curve;
  /// The path's pieces (at cost_resolution_m), each with its direction against the flow (1), along
  /// it (0) or where the map has no information (−1), as against_flow_fraction counts them.
  struct Piece {
    double x0, y0, x1, y1;
    int against;
  };
  std::vector<Piece> pieces;
};

/// One map, many queries: the planner keeps the inflated occupancy, the state space with its
/// validity checker and the MoD cost table of each time window it was asked about (fixed time
/// mode: one table per query time T; straight_line: per T and start), and answers start/goal
/// queries on them without rebuilding.
class FlowPlanner {
 public:
  /// occupancy: the raw map (inflated here by options.robot_radius_m). map may be null only if
  /// w_c = 0 (mod_cost and against_flow_fraction are then 0). Throws InvalidArgument on bad
  /// options, a cost the map cannot answer, an implausible occupancy map (resolution below 1 mm
  /// or more than 1e5 m a side, origin beyond ±1e8 m; naming its source and key) or grids too
  /// fine for it (checkGrids()).
  FlowPlanner(const occupancy::OccupancyMap& occupancy, std::shared_ptr<const MapOfDynamics> map,
              const PlannerOptions& options);
  ~FlowPlanner();
  FlowPlanner(const FlowPlanner&) = delete;
  FlowPlanner& operator=(const FlowPlanner&) = delete;

  /// Plans one query. Throws InvalidArgument if the start or goal is off the map or not free
  /// (naming the point, the map and the robot radius). A goal within 1e-3 (state-space distance)
  /// of the start is solved at once: the start alone (and the goal if it differs), length 0, no
  /// iterations. Not thread-safe (OMPL's global seed and the planner's table cache).
  PlanResult plan(const PlanRequest& request) const;

  /// The cost table for a query at time T from (start_x, start_y) (built now, or the kept one);
  /// nullptr when the options use none (cost_cache_m 0 or no map). build_s: seconds spent building
  /// (0 if kept). Tables of up to kMaxTables time windows are kept (oldest dropped first).
  std::shared_ptr<const CostGrid> costTable(double time_s, double start_x_m, double start_y_m,
                                            double* build_s = nullptr) const;
  static constexpr std::size_t kMaxTables = 8;

  /// The grid-search guide path from start to goal (x, y, heading of the next step) over the
  /// objective w_d·length + w_c·∫c_mod ds (+ w_p·∫P ds with the request's people, timed by the
  /// arc length along the search tree) on a grid of options.guide_cell_m; empty if the goal
  /// cannot be reached on the grid.
  std::vector<Pose2> guidePath(const PlanRequest& request) const;
  /// The same with the edges' collision checks every check_step_m (guidePath(): min(0.1 m, half a
  /// cell); astar_refine: collision_resolution_m, the step its motions are checked at).
  std::vector<Pose2> guidePath(const PlanRequest& request, double check_step_m) const;

  const occupancy::OccupancyMap& occupancy() const { return occupancy_; }
  const PlannerOptions& options() const { return options_; }
  const std::shared_ptr<const FlowCost>& flowCost() const { return flow_; }

 private:
  struct Impl;
  /// Refuses options whose grids over this map would be too fine (collision step, guide grid,
  /// cost table), naming the key, the value and the smallest value this map allows.
  void checkGrids() const;
  occupancy::OccupancyMap occupancy_;  // inflated
  std::shared_ptr<const FlowCost> flow_;
  PlannerOptions options_;
  double bx0_, bx1_, by0_, by1_;  // sampling bounds: bounding box of free cells
  std::unique_ptr<Impl> impl_;    // state space, space information, table cache
};

}  // namespace lhmp::planner
