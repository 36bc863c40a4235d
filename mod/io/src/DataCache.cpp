#include "lhmp/io/DataCache.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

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
                      kOffColumns = 44, kOffPayload = 48, kOffPayloadBytes = 56, kOffCrc = 64;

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

// CRC-32 (zlib) of a buffer of any length.
std::uint32_t crc(const unsigned char* p, std::size_t n) {
  uLong c = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const std::size_t k = std::min<std::size_t>(n, 1u << 30);
    c = crc32(c, p, static_cast<uInt>(k));
    p += k;
    n -= k;
  }
  return static_cast<std::uint32_t>(c);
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

void writeDataCache(const std::string& path, const std::vector<VelocitySample>& samples,
                    const std::vector<std::uint64_t>& segment_starts, DataFormat source_format) {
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
  unsigned char* p = reinterpret_cast<unsigned char*>(&buf[kHeaderBytes]);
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
  put<std::uint32_t>(buf, kOffCrc, crc(p, payload_bytes));
  writeFileAtomically(path, buf);
}

DataCache::DataCache(const std::string& path) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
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
  ::close(fd);
  if (m == MAP_FAILED) throw IoError(path + ": cannot map (" + std::strerror(errno) + ")");
  map_ = m;
  map_bytes_ = bytes;
  const auto* b = static_cast<const unsigned char*>(m);
  auto fail = [&](const std::string& what) {
    ::munmap(map_, map_bytes_);
    map_ = nullptr;
    throw ParseError(path + ": " + what);
  };
  if (std::memcmp(b, "lhmp-data ", 10) != 0)
    fail("not an lhmp data cache (no 'lhmp-data' magic line)");
  const char* nl = static_cast<const char*>(std::memchr(b, '\n', 16));
  if (!nl) fail("data cache magic line is malformed");
  const std::string version(reinterpret_cast<const char*>(b) + 10,
                            nl - reinterpret_cast<const char*>(b) - 10);
  if (version != std::to_string(kDataCacheVersion))
    fail("data cache version '" + version + "'; this build reads version " +
         std::to_string(kDataCacheVersion) + " (pack the recordings again with this lhmp)");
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
  const std::uint32_t stored = get<std::uint32_t>(b, kOffCrc);
  const std::uint32_t computed = crc(b + off, pbytes);
  if (stored != computed) {
    char msg[160];
    std::snprintf(msg, sizeof msg,
                  "data cache checksum mismatch (stored CRC-32 %08x, computed %08x): the file is "
                  "corrupt",
                  stored, computed);
    fail(msg);
  }
  rows_ = rows;
  format_ = static_cast<DataFormat>(fmt);
  segments_.resize(nseg);
  std::memcpy(segments_.data(), b + off, nseg * 8);
  for (std::size_t k = 0; k < nseg; ++k)
    if ((k == 0 && segments_[k] != 0) || (k > 0 && segments_[k] < segments_[k - 1]) ||
        segments_[k] > rows)
      fail("data cache segment table is damaged");
  columns_ = b + off + nseg * 8;
}

DataCache::~DataCache() {
  if (map_) ::munmap(map_, map_bytes_);
}

}  // namespace lhmp::io
