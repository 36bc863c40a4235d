// Small helpers shared by the benchmarks: the machine's CPU model for the JSON, and the median.
#pragma once

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

namespace lhmp::bench {

// The "model name" line of /proc/cpuinfo, or "unknown" where there is none.
inline std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

// The median of v (the mean of the middle two for an even count); v must not be empty.
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace lhmp::bench
