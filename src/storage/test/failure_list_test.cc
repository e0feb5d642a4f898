#include "storage/failure_list.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/test/error_of.h"
#include "core/test/temp_dir_test_base.h"
#include "storage/atomic_file.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
using Ids = std::vector<std::string>;

class FailureListTest : public testing::TempDirTest {
 protected:
  FailureListTest() : TempDirTest("hindsight-failure-list") {}
  std::string Path() const { return (dir_ / "failures.txt").string(); }
};

TEST_F(FailureListTest, WritesOneIdALineAndReadsThemBackInOrder) {
  const Ids ids = {"stopped_truck-0007", "merge-0001", "a b"};
  WriteFailureList(Path(), ids);
  EXPECT_EQ(ReadWholeFile(Path()), "stopped_truck-0007\nmerge-0001\na b\n");
  EXPECT_EQ(ReadFailureList(Path()), ids);
  WriteFailureList(Path(), {});
  EXPECT_EQ(ReadWholeFile(Path()), "");
  EXPECT_EQ(ReadFailureList(Path()), Ids{});
}

TEST_F(FailureListTest, ReadsHandWrittenListsWithCommentsBlankLinesAndCrLf) {
  WriteFileAtomically(Path(), "# the high-regret scenes\r\n\r\ns1 \r\n  \n#s2\ns3");
  EXPECT_EQ(ReadFailureList(Path()), (Ids{"s1", "s3"}));
}

TEST_F(FailureListTest, AnIdThatWouldNotReadBackIsRefusedBeforeWriting) {
  for (const std::string& id :
       {std::string(""), std::string("#x"), std::string("x "), std::string("a\nb")}) {
    EXPECT_THAT(ErrorOf([&] {
                  WriteFailureList(Path(), {"fine", id});
                }),
                HasSubstr("failures.txt: id "))
        << id;
    EXPECT_THROW(WriteFailureList(Path(), {id}), InvalidInput);
  }
  EXPECT_FALSE(std::filesystem::exists(Path()));
}

TEST_F(FailureListTest, AMissingFileIsAnIoErrorNamingIt) {
  EXPECT_THAT(ErrorOf([&] { ReadFailureList(Path()); }), HasSubstr("failures.txt: cannot read"));
  EXPECT_THROW(ReadFailureList(Path()), IoError);
}

}  // namespace
}  // namespace hindsight
