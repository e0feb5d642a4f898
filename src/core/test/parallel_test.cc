#include "core/parallel.h"

#include <gtest/gtest.h>

#include <numeric>
#include <stdexcept>
#include <vector>

#include "core/error.h"

namespace hindsight {
namespace {

TEST(ParallelForTest, RunsEveryIndexExactlyOnce) {
  for (int threads : {1, 2, 7}) {
    std::vector<int> hits(1000, 0);
    ParallelFor(hits.size(), threads, [&](std::size_t i, int) { hits[i] += 1; });
    EXPECT_EQ(std::accumulate(hits.begin(), hits.end(), 0), 1000) << threads;
    for (int h : hits) ASSERT_EQ(h, 1);
  }
}

TEST(ParallelForTest, HandlesZeroCount) {
  int calls = 0;
  ParallelFor(0, 4, [&](std::size_t, int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelForTest, RethrowsTheBodysException) {
  EXPECT_THROW(ParallelFor(100, 2,
                           [](std::size_t i, int) {
                             if (i == 37) ThrowInvalid("bad index {}", i);
                           }),
               InvalidInput);
}

TEST(ParallelForTest, ReportsTheLowestFailingIndexWhateverTheThreadCount) {
  for (int threads : {1, 2, 4}) {
    try {
      ParallelFor(200, threads, [](std::size_t i, int) {
        if (i == 150 || i == 60 || i == 61) ThrowInvalid("index {}", i);
      });
      FAIL();
    } catch (const InvalidInput& e) {
      EXPECT_STREQ(e.what(), "index 60") << threads;
    }
  }
}

TEST(ParallelForTest, ResolvesAutomaticThreadCount) {
  EXPECT_GE(ResolveThreadCount(0), 1);
  EXPECT_EQ(ResolveThreadCount(3), 3);
}

}  // namespace
}  // namespace hindsight
