#pragma once
// An OMPL optimization objective over a map of dynamics (docs/planner.md). Each motion s1 → s2
// is split into pieces of at most cost_resolution_m (along the state space's own interpolation,
// e.g. the Reeds–Shepp curve); a piece a → b with direction α = atan2(y_b − y_a, x_b − x_a) costs
//     w_d·|ab| + w_q·sin²(Δyaw/2) + w_c·c_mod(b, α, t_b)·|ab|
// The MoD term is weighted by length, so its total does not depend on the resolution (the
// published code summed it per piece). Δyaw is 0 on R². The time t_b is the fixed request time T,
// or T + |b − start| / v_max (straight-line distance, path-independent so RRT* rewiring stays
// valid). The objective is not symmetric.
// With a people field P (SpaceTimeCost, issue #36) each piece also costs w_p·P(b, t_b)·|ab| with
// t_b = T + (arc length from the start to b) / v_max: exact where the caller knows the arc length
// to s1 (motionCostFrom, breakdown with arc0), and approximated by the straight-line distance from
// the start to s1 in OMPL's motionCost() (rewiring changes a state's arc length).

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/SpaceInformation.h>

#include <functional>
#include <memory>

#include "lhmp/planner/CostGrid.hpp"
#include "lhmp/planner/FlowCost.hpp"
#include "lhmp/planner/SpaceTimeCost.hpp"

namespace lhmp::planner {

enum class TimeMode { kFixed, kStraightLine };
/// "fixed" | "straight_line".
std::string toString(TimeMode mode);
TimeMode parseTimeMode(const std::string& name);

struct ObjectiveOptions {
  double w_d = 1.0;                ///< weight of length [1/m]
  double w_q = 1.0;                ///< weight of the yaw-change term
  double w_c = 0.0;                ///< weight of the MoD term (0: plain shortest path)
  double cost_resolution_m = 0.2;  ///< longest piece a motion is split into
  TimeMode time_mode = TimeMode::kFixed;
  double time_s = 0.0;     ///< T, in the map's time base
  double start_x_m = 0.0;  ///< start position, for kStraightLine
  double start_y_m = 0.0;
  /// People (issue #36): a space-time cost field and its weight w_p; null or 0: no people term.
  std::shared_ptr<const SpaceTimeCost> people;
  double people_weight = 0.0;
  double v_max_mps = 0.5;  ///< robot speed for the people term's time along the path
  bool hasPeople() const { return people && people_weight > 0.0; }
  /// Throws InvalidArgument naming the field.
  void validate() const;
};

/// The parts of a motion's (or a path's) cost.
struct CostBreakdown {
  double length_m = 0.0;          ///< Σ |ab|
  double yaw_term = 0.0;          ///< Σ sin²(Δyaw/2)
  double mod_cost = 0.0;          ///< Σ c_mod·|ab| (unweighted)
  double against_length_m = 0.0;  ///< Σ |ab| where |α − dominant heading at b| > 90°
  double people_cost = 0.0;       ///< Σ P(b, t_b)·|ab| (unweighted; 0 without people)
  double total = 0.0;  ///< w_d·length + w_q·yaw_term + w_c·mod_cost + w_p·people_cost
  CostBreakdown& operator+=(const CostBreakdown& o);
};

class FlowObjective : public ompl::base::OptimizationObjective {
 public:
  /// The state space must be SE(2) (incl. Reeds–Shepp / Dubins) or 2-D real vector. flow may be
  /// null only if options.w_c == 0 (breakdown() then reports mod_cost 0). Throws InvalidArgument.
  FlowObjective(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<const FlowCost> flow,
                const ObjectiveOptions& options);

  ompl::base::Cost stateCost(const ompl::base::State*) const override { return identityCost(); }
  ompl::base::Cost motionCost(const ompl::base::State* s1,
                              const ompl::base::State* s2) const override;
  /// w_d · straight-line distance: admissible since the other terms are ≥ 0 and Σ|ab| ≥ |s1 s2|.
  ompl::base::Cost motionCostHeuristic(const ompl::base::State* s1,
                                       const ompl::base::State* s2) const override;
  bool isSymmetric() const override { return false; }

  /// The pieces of s1 → s2 summed by part (the same pieces motionCost() sums; breakdown().total
  /// equals motionCost() when no cost grid is set). Always queries the map exactly.
  CostBreakdown breakdown(const ompl::base::State* s1, const ompl::base::State* s2) const;
  /// The same with the people term's time from the arc length arc0 [m] of the path up to s1.
  CostBreakdown breakdown(const ompl::base::State* s1, const ompl::base::State* s2,
                          double arc0) const;

  /// motionCost() (the table when set) with the people term timed from the arc length arc0 of
  /// the path up to s1; *length (if given) receives the motion's length Σ|ab|.
  double motionCostFrom(const ompl::base::State* s1, const ompl::base::State* s2, double arc0,
                        double* length = nullptr) const;

  /// Calls visit(ax, ay, ayaw, bx, by, byaw) for each piece a → b of s1 → s2, the same pieces
  /// motionCost() and breakdown() sum.
  void pieces(
      const ompl::base::State* s1, const ompl::base::State* s2,
      const std::function<void(double, double, double, double, double, double)>& visit) const;

  /// Makes motionCost() read the MoD term from a precomputed table (see CostGrid) instead of
  /// querying the map; breakdown() keeps querying the map exactly. nullptr switches it off.
  /// bilinear: read it with CostGrid::costBilinear (astar_refine) instead of the nearest cell.
  void setCostGrid(std::shared_ptr<const CostGrid> grid, bool bilinear = false) {
    grid_ = std::move(grid);
    grid_bilinear_ = bilinear;
  }

  /// The map query time at (x, y): T, or T + |(x, y) − start| / v_max.
  double timeAt(double x, double y) const;

  /// Position and yaw of a state (yaw 0 on R²).
  void pose(const ompl::base::State* s, double& x, double& y, double& yaw) const;
  const ObjectiveOptions& options() const { return options_; }

 private:
  // The flow and people cost of s1 → s2 (the table for the MoD term when set); arc0 < 0: the
  // straight-line distance from the start to s1.
  double cost(const ompl::base::State* s1, const ompl::base::State* s2, double arc0,
              double* length) const;
  template <class Visit>
  void forEachPiece(const ompl::base::State* s1, const ompl::base::State* s2, Visit&& visit) const;
  std::shared_ptr<const FlowCost> flow_;
  std::shared_ptr<const CostGrid> grid_;
  bool grid_bilinear_ = false;
  double gridCost(double x, double y, double alpha) const {
    return grid_bilinear_ ? grid_->costBilinear(x, y, alpha) : grid_->cost(x, y, alpha);
  }
  ObjectiveOptions options_;
  bool se2_ = false;
  bool reeds_shepp_ = false;
  double rs_turning_radius_ = 1.0;
};

}  // namespace lhmp::planner
