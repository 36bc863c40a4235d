#include "lhmp/io/MapIO.hpp"

// The map formats (MapIO.hpp): the registry of formats, detection by content (then by extension)
// and loading a map of any known format.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "DiscreteFormat.hpp"
#include "lhmp/io/Manifest.hpp"
#include "lhmp/io/TextFile.hpp"
#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Registry.hpp"

namespace lhmp::io {
namespace {

using detail::kDiscreteMagic;

constexpr std::size_t kHeadBytes = 4096;  // what format detection reads of a file

std::string extensionOf(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

// The first line of the head holding something other than blanks (without "\r"); empty if none.
std::string_view firstContentLine(const std::string& head) {
  std::size_t start = head.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  while (start < head.size()) {
    std::size_t end = head.find('\n', start);
    if (end == std::string::npos) end = head.size();
    std::string_view line(head.data() + start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") != std::string_view::npos) return line;
    start = end + 1;
  }
  return {};
}

std::size_t firstLineFieldCount(const std::string& head) {
  const std::string_view line = firstContentLine(head);
  return line.empty() ? 0 : static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
}

// Content test of the published CSV layouts: the first line is `ncol` comma-separated finite
// numbers (no header, no magic: what the published files and our writers hold), the ratio columns
// (from 10 on) finite or NaN (an unknown p or q). A partial last line of the head is not judged.
bool isNumericCsvHead(const std::string& head, std::size_t ncol) {
  const std::string_view line = firstContentLine(head);
  if (line.empty()) return false;
  // A line running to the end of a full head may be cut there.
  if (line.data() + line.size() == head.data() + head.size() && head.size() >= kHeadBytes)
    return false;
  const auto fields = splitFields(line, ",");
  if (fields.size() != ncol) return false;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const auto f = fields[i];
    if (i >= 9 && (f == "NaN" || f == "nan")) continue;
    try {
      parseFiniteDouble(f, "", 0, 0, "");
    } catch (const ParseError&) {
      return false;
    }
  }
  return true;
}

// Content test of the Matlab SaveXML layout: markup first (after a byte order mark and blanks)
// and a <map> element in the head.
bool isCliffXmlHead(const std::string& head) {
  std::size_t b = head.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  b = head.find_first_not_of(" \t\r\n", b);
  if (b == std::string::npos || head[b] != '<') return false;
  for (std::size_t at = head.find("<map", b); at != std::string::npos;
       at = head.find("<map", at + 1)) {
    const char next = at + 4 < head.size() ? head[at + 4] : ' ';
    if (next == ' ' || next == '>' || next == '/' || next == '\t' || next == '\r' || next == '\n')
      return true;
  }
  return false;
}

std::shared_ptr<const MapOfDynamics> discreteLoader(const std::string& path,
                                                    const MapLoadOptions& o,
                                                    const std::string& format) {
  DiscreteMapOptions d;
  d.radius_m = o.radius_m;
  return std::make_shared<DiscreteMap>(readDiscreteLocations(path, format), d);
}

struct GlobalRegistry {
  std::mutex mutex;
  Registry<MapFormat> formats{"map format"};
  std::vector<std::string> order;  // detection order: registration order
};

GlobalRegistry& global() {
  static GlobalRegistry* g = [] {
    auto* r = new GlobalRegistry;
    auto add = [&](MapFormat f) {
      const std::string name = f.name;
      r->order.push_back(name);
      r->formats.add(name, std::move(f));
    };
    // Detection order (docs/formats.md): our formats by their magic first line, then the
    // registered backends (also by magic, inserted before "manifest"), the manifest's content
    // fallback (a top-level `type: sequence`), then the published formats by their layout. Only
    // if no content test accepts the file do the extension rules (detect_fallback) decide.
    add({"lhmp-discrete",
         "lhmp discrete map (docs/formats.md)",
         [](const std::string&, const std::string& h) { return h.rfind(kDiscreteMagic, 0) == 0; },
         [](const std::string& p, const MapLoadOptions& o) {
           return discreteLoader(p, o, "lhmp-discrete");
         },
         {}});
    add({"manifest", "YAML manifest of a time-indexed map sequence (configs/README.md)",
         [](const std::string&, const std::string& h) {
           return hasManifestMagic(h) || looksLikeManifest(h);
         },
         [](const std::string& p, const MapLoadOptions& o) { return loadManifest(p, o); },
         [](const std::string& p, const std::string&) {
           const auto e = extensionOf(p);
           return e == ".yaml" || e == ".yml";
         }});
    add({"cliff-xml", "CLiFF-map XML as written by the Matlab SaveXML",
         [](const std::string&, const std::string& h) { return isCliffXmlHead(h); },
         [](const std::string& p, const MapLoadOptions& o) {
           return discreteLoader(p, o, "cliff-xml");
         },
         [](const std::string& p, const std::string&) { return extensionOf(p) == ".xml"; }});
    add({"cliff-matlab-csv", "11-column CLiFF-LHMP/Matlab CSV (theta, rho order)",
         [](const std::string&, const std::string& h) { return isNumericCsvHead(h, 11); },
         [](const std::string& p, const MapLoadOptions& o) {
           return discreteLoader(p, o, "cliff-matlab-csv");
         },
         [](const std::string& p, const std::string& h) {
           return extensionOf(p) == ".csv" && firstLineFieldCount(h) == 11;
         }});
    add({"cliff-python-csv", "10-column Python/online CLiFF CSV (rho, theta order)",
         [](const std::string&, const std::string& h) { return isNumericCsvHead(h, 10); },
         [](const std::string& p, const MapLoadOptions& o) {
           return discreteLoader(p, o, "cliff-python-csv");
         },
         [](const std::string& p, const std::string& h) {
           return extensionOf(p) == ".csv" && firstLineFieldCount(h) == 10;
         }});
    return r;
  }();
  return *g;
}

std::string readHead(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open map file");
  std::string head(kHeadBytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

}  // namespace

void registerMapFormat(MapFormat format) {
  auto& g = global();
  std::lock_guard<std::mutex> lock(g.mutex);
  const std::string name = format.name;
  g.formats.add(name, std::move(format));
  // Registered backends (detected by their magic) are sniffed after our own magic formats and
  // before the manifest's content fallback and the published formats' layout rules.
  const auto at = std::find(g.order.begin(), g.order.end(), "manifest");
  g.order.insert(at, name);
}

std::vector<std::string> mapFormatNames() {
  auto& g = global();
  std::lock_guard<std::mutex> lock(g.mutex);
  return g.formats.names();
}

namespace {

void requireReadableFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw IoError(path + ": map file does not exist");
  if (std::filesystem::is_directory(path, ec)) throw IoError(path + ": is a directory");
}

// Caller holds g.mutex.
const MapFormat& detectLocked(GlobalRegistry& g, const std::string& path) {
  const std::string head = readHead(path);
  for (const auto& name : g.order) {
    const auto& f = g.formats.get(name);
    if (f.detect && f.detect(path, head)) return f;
  }
  for (const auto& name : g.order) {
    const auto& f = g.formats.get(name);
    if (f.detect_fallback && f.detect_fallback(path, head)) return f;
  }
  // A NeMo model or STeF map in a program that has not registered their formats (the CLI does;
  // a program of one's own links the backend and registers it).
  if (head.rfind("LHMPNEMO", 0) == 0 && !g.formats.contains("nemo"))
    throw ParseError(path +
                     ": a NeMo model, but this program has not registered the NeMo format: call "
                     "lhmp::nemo::registerMapFormats() first (lhmp/nemo/NemoMap.hpp, link "
                     "lhmp::nemo)");
  if (head.rfind("lhmp-stef", 0) == 0 && !g.formats.contains("lhmp-stef"))
    throw ParseError(path +
                     ": a STeF map, but this program has not registered the STeF format: call "
                     "lhmp::stef::registerMapFormats() first (lhmp/stef/StefMap.hpp, link "
                     "lhmp::stef)");
  throw ParseError(path + ": cannot tell the map format; pass --map-format (known: " +
                   g.formats.knownList() + ")");
}

}  // namespace

std::string detectMapFormat(const std::string& path) {
  requireReadableFile(path);
  auto& g = global();
  std::lock_guard<std::mutex> lock(g.mutex);
  return detectLocked(g, path).name;
}

std::shared_ptr<const MapOfDynamics> loadMap(const std::string& path, const std::string& format,
                                             const MapLoadOptions& options) {
  if (!(std::isfinite(options.radius_m) && options.radius_m > 0.0))
    throw InvalidArgument("radius = " + formatDouble(options.radius_m) + "; must be > 0");
  requireReadableFile(path);
  auto& g = global();
  MapFormat chosen;
  {
    std::lock_guard<std::mutex> lock(g.mutex);
    if (!format.empty() && format != "auto")
      chosen = g.formats.get(format);
    else
      chosen = detectLocked(g, path);
  }
  return chosen.load(path, options);
}

}  // namespace lhmp::io
