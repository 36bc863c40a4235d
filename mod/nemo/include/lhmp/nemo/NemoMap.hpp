#pragma once
// A trained NeMo model as a map of dynamics (docs/nemo.md): answers every (x, y, t) inside its
// normalisation bounds (edges included) with a J-component semi-wrapped mixture, and reports "no
// information" (std::nullopt) outside them. (The reference code extrapolates the feature grid
// linearly outside the bounds; far outside, that grows without limit: a rollout sampling speeds
// there flew off to 1e23 m and the network returned NaN.) A seed ensemble of K members
// (training.ensemble_members) answers with the equal-weight mixture of the K members' mixtures
// (K·J components). Const methods are thread-safe.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lhmp/mod/MapOfDynamics.hpp"
#include "lhmp/nemo/ModelFile.hpp"
#include "lhmp/nemo/Network.hpp"

namespace lhmp::nemo {

class NemoMap : public MapOfDynamics {
 public:
  /// Takes a validated model. threads: workers for batch queries (0 = all cores).
  explicit NemoMap(NemoModel model, int threads = 0);

  std::string typeName() const override { return "nemo"; }
  /// True if the model carries its coverage (trained by lhmp train since coverage exists).
  bool hasIntensity() const override { return model_.coverage.has_value(); }
  const NemoModel& model() const { return model_; }
  const Network<float>& network() const { return net_; }

  /// Values of head output per point: 6J, times K for a K-member ensemble (member-major).
  int headDim() const;

  /// Head outputs (headDim() per point, point-major) for many points. Points that share a time
  /// share the time branch. Used by the batch query and by logLikelihoodBatch().
  std::vector<float> headOutputs(const std::vector<QueryPoint>& points) const;

  /// log max(p(v_i | points[i]), 1e−12) for every point, as logLikelihood() but batched; points
  /// outside the bounds get log 1e−12 (the "not found" score). Throws InvalidArgument if the sizes
  /// differ or a value is not finite.
  std::vector<double> logLikelihoodBatch(const std::vector<QueryPoint>& points,
                                         const std::vector<Velocity>& velocities) const;

  /// True if (x, y) lies inside the normalisation bounds (edges included): where the map answers.
  bool inBounds(double x_m, double y_m) const;

  /// The mixture encoded by one point's head output (headDim() values; an ensemble's members'
  /// weights scaled by 1/K); std::nullopt if no component has a positive finite weight.
  std::optional<Mixture> decode(const float* out) const;

 private:
  std::optional<Mixture> doQuery(double x_m, double y_m, double t_s) const override;
  // Appends one network's components (6J head values) with their weights times scale, skipping
  // non-finite ones and weights that underflow to 0.
  void appendComponents(const float* out, double scale, std::vector<MixtureComponent>& comps) const;
  // Runs the network over points in time-sorted sub-batches on all workers; fn gets the original
  // indices of a sub-batch's points and their head outputs (headDim() per point).
  void forEachSubBatch(
      const std::vector<QueryPoint>& points,
      const std::function<void(const std::size_t* idx, int m, const float* out)>& fn) const;
  // forEachSubBatch over the points inside the bounds only; fn gets each one's index in `points`
  // and its head output. Points outside are skipped (no information there).
  void forEachInBounds(const std::vector<QueryPoint>& points,
                       const std::function<void(std::size_t index, const float* out)>& fn) const;
  std::vector<std::optional<Mixture>> doQueryBatch(
      const std::vector<QueryPoint>& points) const override;
  // The model's coverage inside the bounds: the cell's count over the reference count (the 95th
  // percentile of the non-empty cells' counts), capped at 1 (Coverage::value); std::nullopt for
  // a model without coverage or outside the bounds.
  std::optional<double> doIntensity(double x_m, double y_m, double t_s) const override;

  NemoModel model_;
  Network<float> net_;
  std::vector<AlignedFloats> members_;  // each member's parameters, aligned (see AlignedFloats)
  int threads_;
};

/// Loads a model file (or a checkpoint's best parameters) as a map.
std::shared_ptr<NemoMap> loadNemoMap(const std::string& path, int threads = 0);

/// Registers the "nemo" map format with lhmp::io (sniffed by the file's magic), so loadMap() and
/// `lhmp eval-nll --map MODEL` read model files. Safe to call more than once.
void registerMapFormats();

}  // namespace lhmp::nemo
