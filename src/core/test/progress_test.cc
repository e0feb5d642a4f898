#include "core/progress.h"

#include <gtest/gtest.h>

namespace hindsight {
namespace {

TEST(FormatDurationTest, PicksUnitsByMagnitude) {
  EXPECT_EQ(FormatDuration(12.34), "12.3s");
  EXPECT_EQ(FormatDuration(185), "3m05s");
  EXPECT_EQ(FormatDuration(3720), "1h02m");
  EXPECT_EQ(FormatDuration(-1), "--");
}

TEST(ProgressTest, CountsWorkWhenDisplayIsOff) {
  Progress p("test", 10, "items", /*enabled=*/0);
  p.Advance(3);
  p.Advance();
  EXPECT_EQ(p.done(), 4u);
  p.Finish();
  p.Finish();  // idempotent
}

}  // namespace
}  // namespace hindsight
