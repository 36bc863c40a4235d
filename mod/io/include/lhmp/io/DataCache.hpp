#pragma once
// The binary recording cache (`lhmp pack`, docs/formats.md ".lhmpd"): the samples of one or more
// recordings as read (velocities already derived), columnar, little-endian, checksummed, read back
// memory-mapped or streamed with pread (DataCache::streamSamples, what every reader uses). Every
// --data option reads it like a recording; it is known by its magic line, not by its name.
//
// Layout (version 2): bytes 0-11 the magic line "lhmp-data 2\n", 4 zero bytes; a 112-byte header
// of little-endian u64/u32 fields (endianness probe 0x0102030405060708, rows, segments, source
// format, column count 6, payload offset and size, the XXH64 checksum, a u32 of flags at byte 72:
// bit 0 = velocities differentiated from positions); the payload at offset 128: the first row of
// every source file (u64 × segments), then the columns t [s], person_id (i64), x, y [m],
// speed [m/s], heading [rad] (f64 × rows each, 8-byte aligned). The checksum covers the whole
// file: XXH64 of the 128 header bytes with its own field (bytes 64-71) as zeros followed by the
// XXH64s (u64) of the segment table and of each column (so that a reader can verify the rows in
// the one pass that streams them).
// Version 1 (the same layout, the checksum over the payload only) is refused with a message
// saying how to pack again: its flags and format fields could not be verified.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lhmp/io/DataReaders.hpp"
#include "lhmp/mod/Data.hpp"

namespace lhmp::io {

/// The cache's magic line, without its version and newline.
inline constexpr const char* kDataCacheMagic = "lhmp-data";
/// The version this build writes and reads.
inline constexpr int kDataCacheVersion = 2;

/// True if the file begins with the cache's magic ("lhmp-data " then a version); false for any
/// other file, and for one that cannot be opened (the reader then reports that).
bool isDataCache(const std::string& path);

/// The row count its header states (unverified: for reserving memory), 0 if unreadable.
std::size_t dataCacheRows(const std::string& path);

/// Writes samples as a cache, atomically. segment_starts: the first row of each source file
/// (ascending, first 0; empty: one segment). source_format: sgan keeps trajectories per segment.
/// velocities_from_positions: the readers differentiated the velocities (Trajectory's flag).
void writeDataCache(const std::string& path, const std::vector<VelocitySample>& samples,
                    const std::vector<std::uint64_t>& segment_starts, DataFormat source_format,
                    bool velocities_from_positions = false);

/// A cache opened read-only and memory-mapped. The constructor checks the magic, the version, the
/// sizes against the file's length and (Verify::kOnOpen) the checksum, and throws ParseError naming
/// the file and what is wrong (IoError if it cannot be opened).
class DataCache {
 public:
  /// kOnOpen: the constructor reads the whole file once to verify it. kWhileReading: forEachBlock
  /// verifies the rows as it streams them (one pass over the file, not two) and throws at the end
  /// of the read; nothing else may be read before that.
  enum class Verify { kOnOpen, kWhileReading };
  explicit DataCache(const std::string& path, Verify verify = Verify::kOnOpen);
  ~DataCache();
  DataCache(const DataCache&) = delete;
  DataCache& operator=(const DataCache&) = delete;

  std::size_t size() const { return rows_; }
  const double* t_s() const { return col(0); }
  const std::int64_t* person_id() const { return reinterpret_cast<const std::int64_t*>(col(1)); }
  const double* x_m() const { return col(2); }
  const double* y_m() const { return col(3); }
  const double* speed_mps() const { return col(4); }
  const double* heading_rad() const { return col(5); }
  VelocitySample sample(std::size_t i) const {
    return VelocitySample{t_s()[i], person_id()[i], x_m()[i],
                          y_m()[i], speed_mps()[i], heading_rad()[i]};
  }
  /// First row of each source file (ascending; the first is 0).
  const std::vector<std::uint64_t>& segments() const { return segments_; }
  DataFormat sourceFormat() const { return format_; }
  /// True if the velocities were differentiated from positions (flag bit 0, or an sgan source).
  bool velocitiesFromPositions() const {
    return (flags_ & 1u) != 0 || format_ == DataFormat::kSgan;
  }
  const std::string& path() const { return path_; }
  /// Lets the kernel drop this process's pages of rows [begin, end) (they are read again from the
  /// page cache if touched): a streaming reader keeps its resident memory small.
  void release(std::size_t begin, std::size_t end) const;
  /// fn(segment, begin, end) for consecutive blocks of at most block_rows rows (rounded up to a
  /// multiple of 4) covering every row in order, split at the segment starts (an empty segment
  /// gets one call with begin == end); after each call the block is hashed (while still in the
  /// CPU's cache), and the pages of what was hashed are dropped in batches of 65 536 rows.
  /// At the end throws ParseError naming the file if the checksum does not match (the blocks were
  /// passed by then: callers must not act on them before forEachBlock returns).
  using BlockFn = std::function<void(std::size_t segment, std::size_t begin, std::size_t end)>;
  void forEachBlock(std::size_t block_rows, const BlockFn& fn) const;
  /// The rows as samples, in order, the way the readers (loadDataset, forEachSample) stream a
  /// cache: fn(segment, samples, n) for consecutive runs of at most min(block_rows, 1024) rows,
  /// split at the segment starts (an empty segment gets one call with n == 0). The columns are
  /// read in blocks of block_rows rows (rounded up to a multiple of 4) with pread(2) into a buffer,
  /// not through the mapping (in the VM of docs/benchmarks.md, faulting mapped pages in and
  /// dropping them again cost more than the copy: "Evaluation at scale"), so the columns' pages
  /// never count in the process's resident memory; each block is hashed right after it is read,
  /// before fn sees any of it. samples is valid during the call only. Throws ParseError naming the
  /// file if it has become shorter than when it was opened (IoError if reading fails) and, at the
  /// end, if the checksum of what was read does not match: callers must not act on the samples
  /// before streamSamples returns.
  using SamplesFn =
      std::function<void(std::size_t segment, const VelocitySample* samples, std::size_t n)>;
  void streamSamples(std::size_t block_rows, const SamplesFn& fn) const;

 private:
  // n bytes at offset into dst, with pread (short reads continued).
  void readAt(unsigned char* dst, std::size_t n, std::size_t offset) const;
  const double* col(int c) const {
    return reinterpret_cast<const double*>(columns_) + static_cast<std::size_t>(c) * rows_;
  }
  std::string path_;
  int fd_ = -1;  // kept open for streamSamples
  void* map_ = nullptr;
  std::size_t map_bytes_ = 0;
  const unsigned char* columns_ = nullptr;
  std::size_t rows_ = 0;
  std::vector<std::uint64_t> segments_;
  DataFormat format_ = DataFormat::kAtc;
  std::uint32_t flags_ = 0;
  std::uint64_t stored_checksum_ = 0;
  unsigned char header_[128] = {};
};

}  // namespace lhmp::io
