#include "lhmp/io/DataCache.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"

namespace lhmp::io {
namespace {

constexpr std::size_t kHeaderBytes = 128;
constexpr std::uint64_t kEndianProbe = 0x0102030405060708ull;
constexpr int kColumns = 6;

// Header fields (offsets from the file's start).
constexpr std::size_t kOffProbe = 16, kOffRows = 24, kOffSegments = 32, kOffFormat = 40,
                      kOffColumns = 44, kOffPayload = 48, kOffPayloadBytes = 56, kOffCrc = 64,
                      kOffFlags = 72;

std::string magicLine() {
  return std::string(kDataCacheMagic) + " " + std::to_string(kDataCacheVersion) + "\n";
}

template <class T>
void put(std::string& buf, std::size_t off, T v) {
  std::memcpy(&buf[off], &v, sizeof v);  // little-endian hosts only (checked by the probe)
}
template <class T>
T get(const unsigned char* p, std::size_t off) {
  T v;
  std::memcpy(&v, p + off, sizeof v);
  return v;
}

// XXH64 (Yann Collet's xxHash, 64-bit, seed 0) of a buffer: a checksum fast enough (several GB/s)
// that verifying every read costs little next to using the data; zlib's CRC-32 runs at under
// 1 GB/s here and would cap the cache at about 15 M rows/s.
constexpr std::uint64_t kP1 = 11400714785074694791ull, kP2 = 14029467366897019727ull,
                        kP3 = 1609587929392839161ull, kP4 = 9650029242287828579ull,
                        kP5 = 2870177450012600261ull;
inline std::uint64_t rotl(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
inline std::uint64_t round1(std::uint64_t acc, std::uint64_t in) {
  return rotl(acc + in * kP2, 31) * kP1;
}
inline std::uint64_t merge(std::uint64_t acc, std::uint64_t v) {
  return (acc ^ round1(0, v)) * kP1 + kP4;
}

class Xxh64 {
 public:
  // Whole 32-byte stripes only, except in finish().
  void stripes(const unsigned char* p, std::size_t n) {
    for (; n >= 32; p += 32, n -= 32) {
      v_[0] = round1(v_[0], get<std::uint64_t>(p, 0));
      v_[1] = round1(v_[1], get<std::uint64_t>(p, 8));
      v_[2] = round1(v_[2], get<std::uint64_t>(p, 16));
      v_[3] = round1(v_[3], get<std::uint64_t>(p, 24));
      total_ += 32;
    }
  }
  // Stripes of K hashes over n bytes each (n a multiple of 32) in one loop. One hash at a time
  // waits on its lanes' multiply chains (8-17 GB/s in a micro-benchmark on the 2-vCPU VM of
  // docs/benchmarks.md); the six columns interleaved, 24 independent lanes in AVX-512's vector
  // registers (a 64-bit multiply per lane), ran at 26-42 GB/s. Without AVX-512: two at a time in
  // general registers (24 lanes do not fit the 16).
  template <int K>
  [[gnu::noinline]] static void stripesOf(Xxh64* h, const unsigned char* const* p, std::size_t n) {
#if defined(__AVX512DQ__) && defined(__AVX512VL__)
    typedef std::uint64_t Lanes __attribute__((vector_size(32)));
    Lanes v[K];
    for (int k = 0; k < K; ++k) std::memcpy(&v[k], h[k].v_, 32);
    for (std::size_t o = 0; o + 32 <= n; o += 32) {
#pragma GCC unroll 8
      for (int k = 0; k < K; ++k) {
        Lanes in;
        std::memcpy(&in, p[k] + o, 32);
        const Lanes a = v[k] + in * kP2;
        v[k] = ((a << 31) | (a >> 33)) * kP1;  // round1, lane by lane
      }
    }
    for (int k = 0; k < K; ++k) std::memcpy(h[k].v_, &v[k], 32);
#else
    for (int k0 = 0; k0 < K; k0 += 2) {
      const int m = std::min(2, K - k0);
      std::uint64_t v[2][4] = {};
      for (int k = 0; k < m; ++k)
        for (int j = 0; j < 4; ++j) v[k][j] = h[k0 + k].v_[j];
      for (std::size_t o = 0; o + 32 <= n; o += 32)
        for (int k = 0; k < m; ++k)
          for (int j = 0; j < 4; ++j)
            v[k][j] = round1(v[k][j], get<std::uint64_t>(p[k0 + k] + o, 8 * j));
      for (int k = 0; k < m; ++k)
        for (int j = 0; j < 4; ++j) h[k0 + k].v_[j] = v[k][j];
    }
#endif
    for (int k = 0; k < K; ++k) h[k].total_ += n / 32 * 32;
  }
  std::uint64_t finish(const unsigned char* p, std::size_t n) {
    stripes(p, n - n % 32);
    p += n - n % 32;
    n %= 32;
    total_ += n;
    std::uint64_t h;
    if (total_ >= 32) {
      h = rotl(v_[0], 1) + rotl(v_[1], 7) + rotl(v_[2], 12) + rotl(v_[3], 18);
      for (const auto v : v_) h = merge(h, v);
    } else {
      h = kP5;
    }
    h += total_;
    for (; n >= 8; p += 8, n -= 8)
      h = rotl(h ^ round1(0, get<std::uint64_t>(p, 0)), 27) * kP1 + kP4;
    if (n >= 4) {
      h = rotl(h ^ (static_cast<std::uint64_t>(get<std::uint32_t>(p, 0)) * kP1), 23) * kP2 + kP3;
      p += 4, n -= 4;
    }
    for (; n > 0; ++p, --n) h = rotl(h ^ (*p * kP5), 11) * kP1;
    h ^= h >> 33;
    h *= kP2;
    h ^= h >> 29;
    h *= kP3;
    h ^= h >> 32;
    return h;
  }

 private:
  std::uint64_t v_[4] = {kP1 + kP2, kP2, 0, 0ull - kP1};
  std::uint64_t total_ = 0;
};

// Pages of [p, p + n) this process may drop (it keeps the ones the range only partly covers).
void releasePages(const unsigned char* p, std::size_t n) {
  static const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  const auto a = reinterpret_cast<std::uintptr_t>(p), e = a + n;
  const std::uintptr_t lo = (a + page - 1) / page * page, hi = e / page * page;
  if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_DONTNEED);
}

// Version 2's checksum: XXH64 of the 128 header bytes (the checksum field as zeros) followed by
// the XXH64s (u64, little-endian) of the segment table and of each of the six columns. Hashing the
// columns separately lets a reader verify the rows while it streams them, in one pass over the
// file (each column is read in order).
std::uint64_t combineChecksum(const unsigned char* header, const std::uint64_t part[1 + kColumns]) {
  unsigned char h[kHeaderBytes];
  std::memcpy(h, header, kHeaderBytes);
  std::memset(h + kOffCrc, 0, 8);
  Xxh64 hash;
  hash.stripes(h, kHeaderBytes);
  return hash.finish(reinterpret_cast<const unsigned char*>(part), (1 + kColumns) * 8);
}

// XXH64 of n bytes, in blocks whose pages are dropped after hashing (release true), so that
// verifying a mapped file does not make it resident.
std::uint64_t hashRegion(const unsigned char* p, std::size_t n, bool release) {
  Xxh64 hash;
  constexpr std::size_t kBlock = std::size_t{1} << 22;  // a multiple of 32
  std::size_t done = 0;
  for (; n - done > kBlock; done += kBlock) {
    hash.stripes(p + done, kBlock);
    if (release) releasePages(p + done, kBlock);
  }
  const std::uint64_t h = hash.finish(p + done, n - done);
  if (release) releasePages(p + done, n - done);
  return h;
}

std::string mismatch(std::uint64_t stored, std::uint64_t computed) {
  char msg[160];
  std::snprintf(msg, sizeof msg,
                "data cache checksum mismatch (stored XXH64 %016llx, computed %016llx): the file "
                "is corrupt",
                static_cast<unsigned long long>(stored), static_cast<unsigned long long>(computed));
  return msg;
}

}  // namespace

bool isDataCache(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  char head[10] = {};
  const std::size_t n = std::fread(head, 1, sizeof head, f);
  std::fclose(f);
  return n == sizeof head && std::memcmp(head, "lhmp-data ", sizeof head) == 0;
}

std::size_t dataCacheRows(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return 0;
  unsigned char head[kOffRows + 8] = {};
  const std::size_t n = std::fread(head, 1, sizeof head, f);
  struct stat st {};
  const bool sized = ::fstat(fileno(f), &st) == 0;
  std::fclose(f);
  if (n != sizeof head || !sized) return 0;
  const auto rows = get<std::uint64_t>(head, kOffRows);
  // Never more rows than the file can hold (48 bytes each): loadDataset reserves memory for them
  // before the cache is verified.
  return rows <= static_cast<std::uint64_t>(st.st_size) / (kColumns * 8)
             ? static_cast<std::size_t>(rows)
             : 0;
}

void writeDataCache(const std::string& path, const std::vector<VelocitySample>& samples,
                    const std::vector<std::uint64_t>& segment_starts, DataFormat source_format,
                    bool velocities_from_positions) {
  std::vector<std::uint64_t> seg = segment_starts;
  if (seg.empty()) seg.push_back(0);
  if (seg.front() != 0) throw InvalidArgument(path + ": the first segment must start at row 0");
  for (std::size_t k = 1; k < seg.size(); ++k)
    if (seg[k] < seg[k - 1] || seg[k] > samples.size())
      throw InvalidArgument(path + ": segment starts must be ascending and within the rows");
  const std::size_t rows = samples.size();
  const std::size_t payload_bytes = seg.size() * 8 + static_cast<std::size_t>(kColumns) * rows * 8;
  std::string buf(kHeaderBytes + payload_bytes, '\0');
  const std::string magic = magicLine();
  std::memcpy(&buf[0], magic.data(), magic.size());
  put<std::uint64_t>(buf, kOffProbe, kEndianProbe);
  put<std::uint64_t>(buf, kOffRows, rows);
  put<std::uint64_t>(buf, kOffSegments, seg.size());
  put<std::uint32_t>(buf, kOffFormat, static_cast<std::uint32_t>(source_format));
  put<std::uint32_t>(buf, kOffColumns, kColumns);
  put<std::uint64_t>(buf, kOffPayload, kHeaderBytes);
  put<std::uint64_t>(buf, kOffPayloadBytes, payload_bytes);
  put<std::uint32_t>(buf, kOffFlags, velocities_from_positions ? 1u : 0u);
  unsigned char* h = reinterpret_cast<unsigned char*>(&buf[0]);
  unsigned char* p = h + kHeaderBytes;
  std::memcpy(p, seg.data(), seg.size() * 8);
  double* c = reinterpret_cast<double*>(p + seg.size() * 8);
  for (std::size_t i = 0; i < rows; ++i) {
    const VelocitySample& s = samples[i];
    c[i] = s.t_s;
    std::memcpy(&c[rows + i], &s.person_id, 8);
    c[2 * rows + i] = s.x_m;
    c[3 * rows + i] = s.y_m;
    c[4 * rows + i] = s.speed_mps;
    c[5 * rows + i] = s.heading_rad;
  }
  // Version 2: the whole header, the segment table and every column (combineChecksum).
  std::uint64_t part[1 + kColumns];
  part[0] = hashRegion(p, seg.size() * 8, false);
  for (int k = 0; k < kColumns; ++k)
    part[1 + k] = hashRegion(reinterpret_cast<const unsigned char*>(c + k * rows), rows * 8, false);
  put<std::uint64_t>(buf, kOffCrc, combineChecksum(h, part));
  writeFileAtomically(path, buf);
}

DataCache::DataCache(const std::string& path, Verify verify) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path + ": cannot open (" + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    throw IoError(path + ": cannot stat (" + std::strerror(errno) + ")");
  }
  const std::size_t bytes = static_cast<std::size_t>(st.st_size);
  if (bytes < kHeaderBytes) {
    ::close(fd);
    throw ParseError(path + ": data cache truncated: " + std::to_string(bytes) +
                     " bytes, shorter than the " + std::to_string(kHeaderBytes) + "-byte header");
  }
  void* m = ::mmap(nullptr, bytes, PROT_READ, MAP_PRIVATE, fd, 0);
  if (m == MAP_FAILED) {
    const int err = errno;
    ::close(fd);
    throw IoError(path + ": cannot map (" + std::strerror(err) + ")");
  }
  fd_ = fd;
  map_ = m;
  map_bytes_ = bytes;
  const auto* b = static_cast<const unsigned char*>(m);
  auto fail = [&](const std::string& what) {
    ::munmap(map_, map_bytes_);
    map_ = nullptr;
    ::close(fd_);
    fd_ = -1;
    throw ParseError(path + ": " + what);
  };
  if (std::memcmp(b, "lhmp-data ", 10) != 0)
    fail("not an lhmp data cache (no 'lhmp-data' magic line)");
  const char* nl = static_cast<const char*>(std::memchr(b, '\n', 16));
  if (!nl) fail("data cache magic line is malformed");
  const std::string version(reinterpret_cast<const char*>(b) + 10,
                            nl - reinterpret_cast<const char*>(b) - 10);
  if (version == "1")
    fail(
        "data cache version 1, whose header the checksum does not cover; this build reads "
        "version " +
        std::to_string(kDataCacheVersion) +
        " only: pack the recordings again (lhmp pack RECORDINGS --out " + path + ")");
  if (version != std::to_string(kDataCacheVersion))
    fail("data cache version '" + version + "'; this build reads version " +
         std::to_string(kDataCacheVersion) + " (pack the recordings again with this lhmp: lhmp " +
         "pack RECORDINGS --out " + path + ")");
  if (get<std::uint64_t>(b, kOffProbe) != kEndianProbe)
    fail("data cache has the wrong byte order or a damaged header");
  const auto rows = get<std::uint64_t>(b, kOffRows);
  const auto nseg = get<std::uint64_t>(b, kOffSegments);
  const auto fmt = get<std::uint32_t>(b, kOffFormat);
  const auto ncol = get<std::uint32_t>(b, kOffColumns);
  const auto off = get<std::uint64_t>(b, kOffPayload);
  const auto pbytes = get<std::uint64_t>(b, kOffPayloadBytes);
  if (ncol != kColumns || off != kHeaderBytes || fmt > 2 || nseg == 0 || rows > (1ull << 40) ||
      nseg > (1ull << 32) || pbytes != nseg * 8 + kColumns * rows * 8)
    fail("data cache header is damaged (rows " + std::to_string(rows) + ", segments " +
         std::to_string(nseg) + ", payload " + std::to_string(pbytes) + " bytes)");
  if (off + pbytes != bytes)
    fail("data cache truncated or padded: the header promises " + std::to_string(off + pbytes) +
         " bytes (" + std::to_string(rows) + " rows), the file has " + std::to_string(bytes));
  stored_checksum_ = get<std::uint64_t>(b, kOffCrc);
  std::memcpy(header_, b, kHeaderBytes);
  rows_ = rows;
  columns_ = b + off + nseg * 8;
  // Verified on open in blocks whose pages are then dropped again, so that opening a cache does
  // not make the whole file resident; or by forEachBlock while it streams the rows.
  if (verify == Verify::kOnOpen) {
    std::uint64_t part[1 + kColumns];
    part[0] = hashRegion(b + off, nseg * 8, true);
    for (int c = 0; c < kColumns; ++c)
      part[1 + c] = hashRegion(reinterpret_cast<const unsigned char*>(col(c)), rows * 8, true);
    const std::uint64_t computed = combineChecksum(header_, part);
    if (computed != stored_checksum_) fail(mismatch(stored_checksum_, computed));
  }
  format_ = static_cast<DataFormat>(fmt);
  flags_ = get<std::uint32_t>(b, kOffFlags);
  segments_.resize(nseg);
  std::memcpy(segments_.data(), b + off, nseg * 8);
  for (std::size_t k = 0; k < nseg; ++k)
    if ((k == 0 && segments_[k] != 0) || (k > 0 && segments_[k] < segments_[k - 1]) ||
        segments_[k] > rows)
      fail("data cache segment table is damaged");
}

void DataCache::release(std::size_t begin, std::size_t end) const {
  if (end <= begin) return;
  for (int c = 0; c < kColumns; ++c)
    releasePages(reinterpret_cast<const unsigned char*>(col(c) + begin), (end - begin) * 8);
}

void DataCache::forEachBlock(std::size_t block_rows, const BlockFn& fn) const {
  if (block_rows == 0) block_rows = 1;
  block_rows = (block_rows + 3) / 4 * 4;  // whole 32-byte stripes of every column
  Xxh64 hash[kColumns];
  std::size_t hashed = 0;  // rows hashed in every column: a multiple of 4
  // Each block is hashed right after fn has read it, while it is still in the CPU's cache; its
  // pages are dropped in larger batches (fewer madvise calls).
  constexpr std::size_t kReleaseRows = std::size_t{1} << 16;
  std::size_t released = 0;
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    const std::size_t begin = segments_[k];
    const std::size_t end = k + 1 < segments_.size() ? segments_[k + 1] : rows_;
    if (begin == end) fn(k, begin, end);  // an empty source file is still a source
    for (std::size_t b = begin; b < end; b += block_rows) {
      const std::size_t e = std::min(end, b + block_rows);
      fn(k, b, e);
      const std::size_t upto = e / 4 * 4;
      if (upto > hashed) {
        for (int c = 0; c < kColumns; ++c)
          hash[c].stripes(reinterpret_cast<const unsigned char*>(col(c) + hashed),
                          (upto - hashed) * 8);
        hashed = upto;
      }
      if (hashed - std::min(hashed, released) >= kReleaseRows) {
        release(released, hashed);
        released = hashed;
      }
    }
  }
  std::uint64_t part[1 + kColumns];
  part[0] = hashRegion(reinterpret_cast<const unsigned char*>(columns_) - segments_.size() * 8,
                       segments_.size() * 8, false);
  for (int c = 0; c < kColumns; ++c)
    part[1 + c] = hash[c].finish(reinterpret_cast<const unsigned char*>(col(c) + hashed),
                                 (rows_ - hashed) * 8);
  release(released, rows_);
  const std::uint64_t computed = combineChecksum(header_, part);
  if (computed != stored_checksum_)
    throw ParseError(path_ + ": " + mismatch(stored_checksum_, computed));
}

void DataCache::readAt(unsigned char* dst, std::size_t n, std::size_t offset) const {
  while (n > 0) {
    const ssize_t got = ::pread(fd_, dst, n, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw IoError(path_ + ": read failed (" + std::strerror(errno) + ")");
    if (got == 0)
      throw ParseError(path_ + ": data cache truncated while it was read: it ends before byte " +
                       std::to_string(offset + n) + " (it had " + std::to_string(map_bytes_) +
                       " bytes when opened)");
    dst += got, n -= static_cast<std::size_t>(got), offset += static_cast<std::size_t>(got);
  }
}

void DataCache::streamSamples(std::size_t block_rows, const SamplesFn& fn) const {
  block_rows = std::max<std::size_t>(4, (block_rows + 3) / 4 * 4);  // whole 32-byte stripes
  const std::size_t cap = std::min(block_rows, (rows_ + 3) / 4 * 4);
  // The samples are made and passed on in runs of at most 1 024 rows (48 KiB, while the CPU's
  // cache holds them) out of the block of columns read.
  const std::size_t run = std::min<std::size_t>(cap, 1024);
  std::vector<double> staged(static_cast<std::size_t>(kColumns) * cap);
  std::vector<VelocitySample> samples(run);
  Xxh64 hash[kColumns];
  std::uint64_t part[1 + kColumns];
  part[0] = hashRegion(reinterpret_cast<const unsigned char*>(segments_.data()),
                       segments_.size() * 8, false);  // the bytes read and checked on open
  bool finished = false;
  const std::size_t columns_at = kHeaderBytes + segments_.size() * 8;
  std::size_t lo = 0, hi = 0;  // the rows in `staged`
  // Reads and hashes the next block (rows hi .. hi + cap) of every column.
  auto next_block = [&] {
    lo = hi;
    hi = std::min(rows_, lo + cap);
    const std::size_t n = hi - lo;
    const unsigned char* col[kColumns];
    for (int c = 0; c < kColumns; ++c) {
      auto* dst = reinterpret_cast<unsigned char*>(staged.data() + c * cap);
      readAt(dst, n * 8, columns_at + (static_cast<std::size_t>(c) * rows_ + lo) * 8);
      col[c] = dst;
    }
    if (hi < rows_) {  // n is a multiple of 4: whole stripes
      Xxh64::stripesOf<kColumns>(hash, col, n * 8);
    } else {
      for (int c = 0; c < kColumns; ++c) part[1 + c] = hash[c].finish(col[c], n * 8);
      finished = true;
    }
  };
  // fn(k, samples of rows [b, e)), b and e within the block read.
  auto pass = [&](std::size_t k, std::size_t b, std::size_t e) {
    for (; b < e; b += run) {
      const std::size_t n = std::min(run, e - b), i0 = b - lo;
      const double *t = staged.data() + i0, *id = t + cap, *x = t + 2 * cap, *y = t + 3 * cap,
                   *v = t + 4 * cap, *h = t + 5 * cap;
      VelocitySample* out = samples.data();
      for (std::size_t i = 0; i < n; ++i) {
        out[i].t_s = t[i];
        std::memcpy(&out[i].person_id, id + i, 8);
        out[i].x_m = x[i];
        out[i].y_m = y[i];
        out[i].speed_mps = v[i];
        out[i].heading_rad = h[i];
      }
      fn(k, out, n);
    }
  };
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    const std::size_t begin = segments_[k];
    const std::size_t end = k + 1 < segments_.size() ? segments_[k + 1] : rows_;
    if (begin == end) fn(k, samples.data(), 0);  // an empty source file is still a source
    for (std::size_t b = begin; b < end;) {
      if (b == hi) next_block();
      const std::size_t e = std::min(end, hi);
      pass(k, b, e);
      b = e;
    }
  }
  if (!finished)  // no rows
    for (int c = 0; c < kColumns; ++c) part[1 + c] = hash[c].finish(nullptr, 0);
  const std::uint64_t computed = combineChecksum(header_, part);
  if (computed != stored_checksum_)
    throw ParseError(path_ + ": " + mismatch(stored_checksum_, computed));
}

DataCache::~DataCache() {
  if (map_) ::munmap(map_, map_bytes_);
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace lhmp::io
