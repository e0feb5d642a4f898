#include "storage/id_list.h"

#include <gtest/gtest.h>

namespace hindsight {
namespace {

using Ids = std::vector<std::string>;

TEST(SplitIdListTest, SkipsEmptyItems) {
  EXPECT_EQ(SplitIdList("a,b,,c"), (Ids{"a", "b", "c"}));
  EXPECT_EQ(SplitIdList("one"), (Ids{"one"}));
  EXPECT_EQ(SplitIdList(""), Ids{});
  EXPECT_EQ(SplitIdList(",,"), Ids{});
  EXPECT_EQ(SplitIdList(",x,"), (Ids{"x"}));
}

TEST(QuoteSomeIdsTest, ShowsTheFirstFewQuoted) {
  EXPECT_EQ(QuoteSomeIds({}), "");
  EXPECT_EQ(QuoteSomeIds({"a"}), "\"a\"");
  EXPECT_EQ(QuoteSomeIds({"a", "b", "c", "d"}), "\"a\", \"b\", \"c\", \"d\"");
  EXPECT_EQ(QuoteSomeIds({"a", "b", "c", "d", "e"}), "\"a\", \"b\", \"c\", \"d\", ...");
  EXPECT_EQ(QuoteSomeIds({"a", "b"}, 1), "\"a\", ...");
}

}  // namespace
}  // namespace hindsight
