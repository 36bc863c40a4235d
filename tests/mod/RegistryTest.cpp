#include <gtest/gtest.h>

#include <functional>

#include "lhmp/mod/Error.hpp"
#include "lhmp/mod/Parallel.hpp"
#include "lhmp/mod/Registry.hpp"

namespace lhmp {
namespace {

TEST(Registry, ThrowsOnDuplicateAndUnknownAndListsKnownNames) {
  Registry<std::function<int()>> r("backend");
  r.add("cliff", [] { return 1; });
  r.add("nemo", [] { return 2; });
  EXPECT_EQ(r.get("nemo")(), 2);
  EXPECT_THROW(r.add("cliff", [] { return 3; }), InvalidArgument);
  try {
    r.get("stef");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("known: cliff, nemo"), std::string::npos) << e.what();
  }
}

TEST(Parallel, ChunksCoverTheRangeOnceAndRethrow) {
  std::vector<int> hits(1001, 0);
  parallelChunks(hits.size(), 3, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) ++hits[i];
  });
  for (int h : hits) EXPECT_EQ(h, 1);
  EXPECT_THROW(parallelChunks(10, 2,
                              [&](std::size_t b, std::size_t, int) {
                                if (b > 0) throw InvalidArgument("boom");
                              }),
               InvalidArgument);
}

}  // namespace
}  // namespace lhmp
