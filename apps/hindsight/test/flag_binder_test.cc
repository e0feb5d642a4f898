// FlagBinder (cli.h): an options struct's Validate() message in the terms of
// the command line, worked out by hand.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "apps/hindsight/cli.h"

namespace hindsight::cli {
namespace {

using ::testing::HasSubstr;

TEST(FlagBinderTest, NamesTheFlagOfEveryFieldWrittenAsOne) {
  CLI::App app;
  int samples = 0, drawn = 0;
  double lr = 0.0;
  FlagBinder flags(&app);
  flags.Bind("--samples", &samples, "samples", "");
  flags.Bind("--figure-samples", &drawn, "max_drawn_samples", "");
  flags.Bind("--lr", &lr, "loop.lr", "");
  flags.Name("regret.kde.fixed_bandwidths", "--bandwidth");
  EXPECT_EQ(flags.InFlagTerms("samples = 0: must be >= 1"), "--samples 0: must be >= 1");
  // The longer field first, and a flag once written is not rewritten again.
  EXPECT_EQ(flags.InFlagTerms("max_drawn_samples = -1: must be >= 0"),
            "--figure-samples -1: must be >= 0");
  EXPECT_EQ(flags.InFlagTerms("loop.lr = 0: must be > 0 (samples = 3)"),
            "--lr 0: must be > 0 (--samples 3)");
  EXPECT_EQ(flags.InFlagTerms("regret.kde.fixed_bandwidths[0] = -1: must be > 0"),
            "--bandwidth[0] = -1: must be > 0");
  // A field's name as a plain word, or inside another name, stays.
  EXPECT_EQ(flags.InFlagTerms("3 samples drawn; model.samples = 2; lr = 1"),
            "3 samples drawn; model.samples = 2; lr = 1");
  EXPECT_NO_THROW(flags.Check("x: ", ""));
  try {
    flags.Check("train: ", "loop.lr = 0: must be > 0");
    FAIL() << "no UsageError";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "train: --lr 0: must be > 0");
  }
  // The options it bound are the command's own.
  app.parse(std::vector<std::string>{"7", "--samples"});  // CLI11 takes them reversed
  EXPECT_EQ(samples, 7);
}

}  // namespace
}  // namespace hindsight::cli
