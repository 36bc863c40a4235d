#pragma once
// The first line of our discrete map format (docs/formats.md), shared by its reader and writer
// (MapIO.cpp) and the format detection (MapFormats.cpp).

namespace lhmp::io::detail {

inline constexpr const char* kDiscreteMagic = "# lhmp-discrete-map";
/// Written: version 2, whose last record `E,<locations>,<components>` makes a file cut at a
/// location boundary detectable. Read: 2 and 1 (no end record).
inline constexpr int kDiscreteVersion = 2;

}  // namespace lhmp::io::detail
