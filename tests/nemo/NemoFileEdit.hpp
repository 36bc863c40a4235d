#pragma once
// Test helper: rewrite the JSON header of a NeMo file (model or checkpoint) and recompute its
// sizes and checksum, the payload kept byte for byte: an edited file that passes the CRC.

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

namespace lhmp::nemo::testing {

template <class Edit>
void editNemoHeader(const std::string& path, Edit edit) {
  constexpr std::size_t kPrefix = 28;  // magic, version, total size, header length
  std::string s;
  {
    std::ifstream in(path, std::ios::binary);
    s.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::uint64_t hlen = 0;
  std::memcpy(&hlen, s.data() + 20, 8);
  nlohmann::json h = nlohmann::json::parse(s.substr(kPrefix, hlen));
  edit(h);
  const std::string text = h.dump(1);
  std::string out =
      s.substr(0, kPrefix) + text + s.substr(kPrefix + hlen, s.size() - 4 - kPrefix - hlen);
  const std::uint64_t total = out.size() + 4, new_hlen = text.size();
  std::memcpy(&out[12], &total, 8);
  std::memcpy(&out[20], &new_hlen, 8);
  const auto crc = static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(out.data()), static_cast<uInt>(out.size())));
  out.append(reinterpret_cast<const char*>(&crc), 4);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << out;
}

}  // namespace lhmp::nemo::testing
