#pragma once
// The forecaster file format (docs/forecaster.md), private to lhmp_predictor:
//
//   line 1  lhmp-forecaster                      (magic)
//   line 2  version 1
//   line 3  one JSON object: "file" ("model" | "checkpoint"), the header fields (kind, dt_s,
//           observe_points, horizon_steps, bounds [x_min, x_max, y_min, y_max], time_mode,
//           widths, map_type, map_hash, modes, map_times_s, map_zero; the mixture's "density"
//           only where it is not gaussian, "point_head" only where true, "map_path" only where
//           it is not cv), "params" (count) and "fnv" (FNV-1a of the float bytes);
//           a checkpoint adds "epoch", "step" and "fingerprint"
//   then    the float32 values, little-endian: the parameters (a checkpoint: parameters, Adam m,
//           Adam v)

#include <cstdint>
#include <string>
#include <vector>

#include "lhmp/predictor/Forecaster.hpp"

namespace lhmp::predictor {

struct ForecasterCheckpointState {
  std::string fingerprint;  ///< settings and data of the run that wrote it
  int epoch = 0;            ///< epochs done
  std::int64_t step = 0;    ///< Adam steps done
  std::vector<float> params, adam_m, adam_v;
};

/// A text fingerprint of the training settings (all but the epoch count: a run may be resumed to
/// train longer; the shuffle of epoch e does not depend on it), the header and the window count.
/// `windows_hash` (windowsHash): the training windows' bytes, so that a checkpoint of other data
/// with the same window count is refused too.
std::string trainingFingerprint(const ForecasterHeader& header, const ForecasterTraining& training,
                                std::size_t windows, const std::string& windows_hash = "");
/// FNV-1a of the windows' inputs, targets and masks, as 16 hex digits.
std::string windowsHash(const std::vector<float>& inputs, const std::vector<float>& targets,
                        const std::vector<float>& mask);
void saveForecasterCheckpoint(const ForecasterHeader& header, const ForecasterCheckpointState& st,
                              const std::string& path);
ForecasterCheckpointState loadForecasterCheckpoint(const std::string& path);

}  // namespace lhmp::predictor
