#include "lhmp/nemo/Update.hpp"

// The replay buffer of online NeMo updates (Update.hpp): the samples of earlier batches kept in
// balanced, seeded shares, and the replay file beside a model.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Angles.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Format.hpp"

namespace lhmp::nemo {
namespace {

constexpr const char* kReplayMagic = "# lhmp-nemo-replay";
constexpr int kReplayVersion = 1;
constexpr const char* kReplayColumns = "batch,t,person_id,x,y,speed,heading";

std::mt19937_64 replayRng(std::uint64_t seed, int batch) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(batch), 0x7e9u};
  return std::mt19937_64(seq);
}

// Uniform integer in [0, n) from the raw 64-bit output (portable across standard libraries).
std::uint64_t uniformBelow(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t limit = max - max % n;
  std::uint64_t r;
  do r = rng();
  while (r >= limit);
  return r % n;
}

}  // namespace

void ReplayBuffer::add(const std::vector<VelocitySample>& batch_samples, std::uint64_t seed) {
  if (capacity < 0) throw InvalidArgument("replay buffer: capacity < 0");
  const int nb = batches + 1;
  // What each batch could keep: the old batches what they hold, the new one all its samples.
  std::vector<std::size_t> avail(nb, 0), share(nb, 0);
  for (int b : batch)
    if (b >= 0 && b < batches) ++avail[b];
  avail[batches] = batch_samples.size();
  // Equal shares, filled up to the capacity (a batch with fewer samples leaves the rest to the
  // others); a remainder goes to the oldest batches.
  std::size_t left = static_cast<std::size_t>(capacity);
  std::vector<int> open;
  for (int b = 0; b < nb; ++b)
    if (avail[b] > 0) open.push_back(b);
  while (left > 0 && !open.empty()) {
    const std::size_t each = left / open.size();
    if (each == 0) {
      for (int b : open) {
        if (left == 0) break;
        ++share[b];
        --left;
      }
      break;
    }
    std::vector<int> still;
    for (int b : open) {
      const std::size_t give = std::min(each, avail[b] - share[b]);
      share[b] += give;
      left -= give;
      if (share[b] < avail[b]) still.push_back(b);
    }
    open.swap(still);
  }
  // The new batch in a seeded random order: any prefix of it is a uniform subsample.
  std::vector<std::size_t> order(batch_samples.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto rng = replayRng(seed, batches);
  for (std::size_t i = order.size(); i > 1; --i)
    std::swap(order[i - 1], order[uniformBelow(rng, i)]);
  std::vector<VelocitySample> kept;
  std::vector<int> kept_batch;
  std::vector<std::size_t> taken(nb, 0);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const int b = batch[i];
    if (b >= 0 && b < batches && taken[b] < share[b]) {
      ++taken[b];
      kept.push_back(samples[i]);
      kept_batch.push_back(b);
    }
  }
  for (std::size_t i = 0; i < share[batches]; ++i) {
    kept.push_back(batch_samples[order[i]]);
    kept_batch.push_back(batches);
  }
  samples.swap(kept);
  batch.swap(kept_batch);
  seen += batch_samples.size();
  batches = nb;
}

std::string replayPathFor(const std::string& model_path) { return model_path + ".replay"; }

void saveReplay(const std::string& path, const ReplayBuffer& r) {
  std::string out;
  out.reserve(64 * (r.size() + 4));
  out += std::string(kReplayMagic) + " " + std::to_string(kReplayVersion) + "\n";
  out += "# capacity " + std::to_string(r.capacity) + " batches " + std::to_string(r.batches) +
         " seen " + std::to_string(r.seen) + " samples " + std::to_string(r.size()) + "\n";
  out += std::string(kReplayColumns) + "\n";
  for (std::size_t i = 0; i < r.size(); ++i) {
    const auto& s = r.samples[i];
    out += std::to_string(r.batch[i]) + "," + formatNumber(s.t_s) + "," +
           std::to_string(s.person_id) + "," + formatNumber(s.x_m) + "," + formatNumber(s.y_m) +
           "," + formatNumber(s.speed_mps) + "," + formatNumber(s.heading_rad) + "\n";
  }
  io::writeFileAtomically(path, out);
}

ReplayBuffer loadReplay(const std::string& path) {
  io::LineReader in(path);
  std::string line;
  auto fail = [&](const std::string& m) -> ParseError {
    return ParseError(io::where(path, in.lineNumber()) + m);
  };
  if (!in.next(line) || line.rfind(kReplayMagic, 0) != 0)
    throw ParseError(path + ": not a NeMo replay file (the first line must be '" +
                     std::string(kReplayMagic) + " " + std::to_string(kReplayVersion) + "')");
  {
    std::istringstream ss(line.substr(std::string(kReplayMagic).size()));
    int version = 0;
    if (!(ss >> version) || version != kReplayVersion)
      throw fail("replay file version '" + line.substr(std::string(kReplayMagic).size()) +
                 "' is not supported (this build reads version " + std::to_string(kReplayVersion) +
                 ")");
  }
  ReplayBuffer r;
  std::size_t declared = 0;
  {
    if (!in.next(line)) throw fail("missing the '# capacity C batches B seen N samples S' line");
    std::istringstream ss(line);
    std::string hash, k1, k2, k3, k4;
    long long cap = -1, batches = -1, seen = -1, n = -1;
    if (!(ss >> hash >> k1 >> cap >> k2 >> batches >> k3 >> seen >> k4 >> n) || hash != "#" ||
        k1 != "capacity" || k2 != "batches" || k3 != "seen" || k4 != "samples" || cap < 0 ||
        batches < 0 || seen < 0 || n < 0 || n > cap)
      throw fail("expected '# capacity C batches B seen N samples S' with 0 <= S <= C, got '" +
                 line + "'");
    constexpr long long kIntMax = std::numeric_limits<int>::max();
    if (cap > kIntMax || batches > kIntMax)
      throw fail("capacity " + std::to_string(cap) + " and batches " + std::to_string(batches) +
                 " must be at most " + std::to_string(kIntMax));
    r.capacity = static_cast<int>(cap);
    r.batches = static_cast<int>(batches);
    r.seen = static_cast<std::uint64_t>(seen);
    declared = static_cast<std::size_t>(n);
  }
  if (!in.next(line) || line != kReplayColumns)
    throw fail("expected the column line '" + std::string(kReplayColumns) + "'");
  // The header is unverified until the samples are counted: reserve no more than a modest size
  // (the vectors grow as needed beyond it).
  r.samples.reserve(std::min<std::size_t>(declared, std::size_t{1} << 14));
  r.batch.reserve(std::min<std::size_t>(declared, std::size_t{1} << 14));
  while (in.next(line)) {
    if (line.empty()) continue;
    const auto f = io::splitFields(line, ",");
    if (f.size() != 7) throw fail("expected 7 fields, got " + std::to_string(f.size()));
    const std::size_t ln = in.lineNumber();
    const double b = io::parseFiniteDouble(f[0], path, ln, 1, "batch");
    if (b != std::floor(b) || b < 0 || b >= r.batches)
      throw fail("field 1 (batch) = " + std::string(f[0]) + "; must be an integer in [0, " +
                 std::to_string(r.batches) + ")");
    VelocitySample s;
    s.t_s = io::parseFiniteDouble(f[1], path, ln, 2, "t");
    // saveReplay writes the id as a plain integer: nothing else is one (std::stoll read "1e3" as 1
    // and threw std::out_of_range on "1e30").
    io::parseFiniteDouble(f[2], path, ln, 3, "person_id");
    const auto id = std::from_chars(f[2].data(), f[2].data() + f[2].size(), s.person_id);
    if (id.ec != std::errc() || id.ptr != f[2].data() + f[2].size())
      throw fail("field 3 (person_id) = " + std::string(f[2]) + "; must be an integer");
    s.x_m = io::parseFiniteDouble(f[3], path, ln, 4, "x");
    s.y_m = io::parseFiniteDouble(f[4], path, ln, 5, "y");
    s.speed_mps = io::parseFiniteDouble(f[5], path, ln, 6, "speed");
    if (s.speed_mps < 0.0) throw fail("field 6 (speed) = " + std::string(f[5]) + "; must be >= 0");
    s.heading_rad = io::parseFiniteDouble(f[6], path, ln, 7, "heading");
    if (!(s.heading_rad >= 0.0 && s.heading_rad < kTwoPi))
      throw fail("field 7 (heading) = " + std::string(f[6]) + "; must be in [0, 2pi)");
    r.samples.push_back(s);
    r.batch.push_back(static_cast<int>(b));
  }
  if (r.size() != declared)
    throw ParseError(path + ": the header declares " + std::to_string(declared) +
                     " samples, the file holds " + std::to_string(r.size()) +
                     " (truncated or edited?)");
  return r;
}

}  // namespace lhmp::nemo
