#pragma once
// Readers of pedestrian recordings (docs/formats.md). Every reader fails on malformed input with a
// ParseError naming the file, the line and the field.

#include <optional>
#include <string>
#include <vector>

#include "lhmp/mod/Data.hpp"

namespace lhmp::io {

enum class DataFormat {
  kAtc,   ///< `t, person_id, x, y, speed, heading` CSV, no header, plain or gzip (ATC 1 Hz files)
  kSgan,  ///< ETH/UCY sgan `frame ped x y`, tab/space separated; velocities by finite differences
  kCsv,   ///< generic CSV with a header naming columns (docs/formats.md)
};

/// Parses "atc" | "sgan" | "csv". Throws InvalidArgument listing the known names.
DataFormat parseDataFormat(const std::string& name);
std::string toString(DataFormat f);

enum class PersonSelection { kAll, kTrain, kTest };
PersonSelection parsePersonSelection(const std::string& name);

struct DataOptions {
  DataFormat format = DataFormat::kAtc;
  /// Held-out split (docs/formats.md, "The person split"): kTest keeps persons whose id is
  /// divisible by person_modulus, kTrain the others.
  PersonSelection persons = PersonSelection::kAll;
  int person_modulus = 10;
  /// Keep only samples inside these bounds (edges included); trajectories are not cut.
  std::optional<Bounds> bounds;
  /// sgan: frame ids step by this much per annotation step (10 at 2.5 fps).
  int sgan_frame_step = 10;
  /// sgan: seconds per annotation step (0.4 s by the benchmark convention; ETH's true step is
  /// 0.667 s). Time is t = frame × sgan_step_s / sgan_frame_step.
  double sgan_step_s = 0.4;
  void validate() const;
};

/// Reads and concatenates the files (in order), then applies the person selection and bounds.
Dataset loadDataset(const std::vector<std::string>& files, const DataOptions& options);

/// True if the person id belongs to the selection.
bool selectPerson(std::int64_t person_id, PersonSelection sel, int modulus);

}  // namespace lhmp::io
