#pragma once
// The first line of our discrete map format (docs/formats.md), shared by its reader and writer
// (MapIO.cpp) and the format detection (MapFormats.cpp).

namespace lhmp::io::detail {

inline constexpr const char* kDiscreteMagic = "# lhmp-discrete-map";
inline constexpr int kDiscreteVersion = 1;

}  // namespace lhmp::io::detail
