#pragma once
// Readers of pedestrian recordings (docs/formats.md). Every reader fails on malformed input with a
// ParseError naming the file, the line and the field.

#include <cstddef>
#include <functional>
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

/// Which side of a time-block split to keep (docs/formats.md, "Time blocks").
enum class BlockSide { kTrain, kTest };
BlockSide parseBlockSide(const std::string& name);  ///< "train" | "test"
std::string toString(BlockSide s);

struct DataOptions {
  DataFormat format = DataFormat::kAtc;
  /// Held-out split (docs/formats.md, "The person split"): kTest keeps persons whose id is
  /// divisible by person_modulus, kTrain the others.
  PersonSelection persons = PersonSelection::kAll;
  int person_modulus = 10;
  /// Time-block split (docs/formats.md, "Time blocks"): when set, a sample's block is
  /// floor(t / time_block_s) in the data's own time base; kTest keeps the blocks divisible by
  /// block_modulus, kTrain the others. Combined with the person selection as an intersection.
  std::optional<double> time_block_s;
  int block_modulus = 5;
  BlockSide block_side = BlockSide::kTrain;
  /// Keep only samples inside these bounds (edges included), and only the trajectories' points
  /// inside them: a trajectory that leaves the bounds and comes back is cut into its parts inside
  /// (Dataset::trajectory_bounds_cuts), one never inside is dropped.
  std::optional<Bounds> bounds;
  /// sgan: frame ids step by this much per annotation step (10 at 2.5 fps).
  int sgan_frame_step = 10;
  /// sgan: seconds per annotation step (0.4 s by the benchmark convention; ETH's true step is
  /// 0.667 s). Time is t = frame × sgan_step_s / sgan_frame_step.
  double sgan_step_s = 0.4;
  /// loadDataset: group the selected samples into per-person trajectories (false: leave
  /// Dataset::trajectories empty; training and NLL scoring need only the samples).
  bool trajectories = true;
  void validate() const;
};

/// The largest |x| or |y| a recording may hold [m]: 10^9 m (UTM northings and recordings in
/// millimetres fit many times over). Beyond it squared distances overflow, so a row there is a
/// ParseError naming the field, in every reader and in Python's sample and track arrays (before
/// 2026-12-25, one person at 1e300 m turned a horizon's mean ADE into NaN).
inline constexpr double kMaxCoordinateM = 1e9;

/// The largest |t| a recording may hold [s]: 10^11 s (the year 5138 in Unix seconds). Beyond it
/// a double no longer resolves the recordings' steps (and a row at 1e300 s made train-forecaster's
/// resampling loop for ever); times in milliseconds or nanoseconds are refused by it too, rather
/// than read as a thousand times slower walking.
inline constexpr double kMaxTimeS = 1e11;

/// The largest speed a recording's speed column may hold [m/s]: 10^3 m/s, a hundred times any
/// person's; speeds in mm/s or cm/s are refused by it rather than read as running. The largest
/// |heading| [rad]: 10^4 rad (headings in degrees, or unwrapped over many turns, still fit; at
/// 1e300 rad the wrapped angle is noise). Both a ParseError naming the field, in every reader and
/// in Python's arrays.
inline constexpr double kMaxSpeedMps = 1e3;
inline constexpr double kMaxHeadingRad = 1e4;

/// Reads and concatenates the files (in order), then applies the person selection and bounds;
/// a person's points more than kTrajectoryGapS apart become separate trajectories (Dataset), and
/// so do the parts of a trajectory inside the bounds. Data caches (`lhmp pack`, DataCache.hpp) are
/// read like recordings, known by their magic line. A person who appears twice at one time (two
/// rows of a file, or two files holding the same rows) is a ParseError naming both rows and the
/// person, for every format: "B.csv:9: person 7 appears twice at the same time, t = 12.5 s (also
/// A.csv:3)" (or "(also line 3)" within one file).
Dataset loadDataset(const std::vector<std::string>& files, const DataOptions& options);

/// How many samples a streaming read passed on and how many each selection dropped.
struct SampleCounts {
  std::size_t samples = 0;
  std::size_t excluded_by_bounds = 0, excluded_by_persons = 0, excluded_by_time_blocks = 0;
};

/// Called with consecutive chunks of samples; the pointer is valid during the call only.
using SampleChunkFn = std::function<void(const VelocitySample* samples, std::size_t n)>;

/// Streams the samples loadDataset would keep (same values, same order, same errors) through fn in
/// chunks of at most `chunk`, without holding the recording in memory (sgan files and generic CSV
/// without velocities are held one file at a time, for the finite differences). A file whose first
/// bytes are the data cache's magic line (DataCache.hpp, `lhmp pack`) is read as a cache whatever
/// options.format says. Throws like loadDataset (a person twice at one time: once every chunk was
/// passed); chunks passed before an error stay passed.
SampleCounts forEachSample(const std::vector<std::string>& files, const DataOptions& options,
                           const SampleChunkFn& fn, std::size_t chunk = 4096);

/// Reads the recordings in options.format (the format options only: no selection is applied) and
/// writes them as one data cache (DataCache.hpp) to out_path, atomically; the cache keeps the
/// source-file boundaries, so that sgan scenes keep their per-file trajectories. Refuses a person
/// twice at one time as loadDataset does.
void packRecordings(const std::vector<std::string>& files, const DataOptions& options,
                    const std::string& out_path);

/// True if the person id belongs to the selection.
bool selectPerson(std::int64_t person_id, PersonSelection sel, int modulus);

/// floor(t_s / block_s): the time block of a sample (block_s > 0).
std::int64_t timeBlockIndex(double t_s, double block_s);

/// True if time t_s belongs to the side: kTest = blocks divisible by modulus, kTrain the others.
bool selectTimeBlock(double t_s, double block_s, int modulus, BlockSide side);

}  // namespace lhmp::io
