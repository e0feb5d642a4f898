// The LibTorch plugin from the outside (core/plugin.h): commands that need no
// model never load LibTorch, one that does loads libhindsight_torch.so, and
// a plugin that is missing, not a plugin, or from another build is one line
// and exit 2. What the dynamic loader loads is read from its own log
// (LD_DEBUG=files on stderr), the outside equivalent of the process's
// /proc/self/maps.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "apps/hindsight/test/cli_harness.h"

namespace hindsight {
namespace {

using namespace cli_harness;
using ::testing::HasSubstr;
using ::testing::Not;

const std::vector<std::string> kLoaderLog = {"LD_DEBUG=files"};

class PluginCliTest : public CliFixture {};

TEST_F(PluginCliTest, CommandsWithoutAModelNeverLoadLibTorch) {
  const std::vector<std::vector<std::string>> commands = {
      {"--help"},
      {"example", "--out", "demo.db", "--scenes", "2"},
      {"score", "demo.db", "--quiet", "--out", "scores.csv", "--steps", "steps.csv"},
      {"mine", "scores.csv", "--top", "1"},
      {"compare", "scores.csv", "--top", "1"},
      {"export", "demo.db", "--out", "demo.jsonl"},
      {"import", "demo.jsonl", "--store", "again.db"},
      {"render", "demo.db", "--scene", "cruise-0000", "--out", "cruise.svg"},
      {"simulate", "--predictor", "idm", "--scenes", "1", "--quiet", "--out", "sim.db"},
  };
  for (const auto& args : commands) {
    const RunResult r = Run(args, kLoaderLog);
    EXPECT_EQ(r.exit_code, kOk) << args[0] << ": " << r.err;
    // The loader's log names every file it maps; it must have run at all.
    EXPECT_THAT(r.err, HasSubstr("file=")) << args[0] << ": LD_DEBUG had no effect";
    EXPECT_THAT(r.err, Not(HasSubstr("libtorch"))) << args[0];
    EXPECT_THAT(r.err, Not(HasSubstr("libhindsight_torch"))) << args[0];
  }
}

#ifdef HINDSIGHT_WITH_TORCH
TEST_F(PluginCliTest, ALearnedPredictorLoadsThePlugin) {
  // The control of the test above: the same log does show the plugin and
  // LibTorch when a command needs them (here before it finds no model).
  const RunResult r =
      Run({"simulate", "--predictor", "learned:missing.pt", "--scenes", "1", "--out", "sim.db"},
          kLoaderLog);
  EXPECT_EQ(r.exit_code, kIoError) << r.err;
  EXPECT_THAT(r.err, HasSubstr("libhindsight_torch.so"));
  EXPECT_THAT(r.err, HasSubstr("libtorch"));
  EXPECT_THAT(r.err, HasSubstr("missing.pt: no such model file"));
}
#endif

TEST_F(PluginCliTest, AMissingPluginIsOneLineAndExit2) {
  ExpectOneLineError(
      Run({"simulate", "--predictor", "learned:m.pt", "--scenes", "1", "--out", "sim.db"},
          {"HINDSIGHT_TORCH_PLUGIN=/nonexistent/libhindsight_torch.so"}),
      kUsageError, {"the learned: predictor needs LibTorch"});
  ExpectOneLineError(Run({"train-vqvae", "--out", "v.pt"},
                         {"HINDSIGHT_TORCH_PLUGIN=/nonexistent/libhindsight_torch.so"}),
                     kUsageError, {"training the VQ-VAE needs LibTorch"});
}

#ifdef HINDSIGHT_WITH_TORCH  // a build without the plugin never opens one
TEST_F(PluginCliTest, APluginOfAnotherBuildOrNoPluginAtAllIsRefused) {
  ExpectOneLineError(
      Run({"simulate", "--predictor", "learned:m.pt", "--scenes", "1", "--out", "sim.db"},
          {std::string("HINDSIGHT_TORCH_PLUGIN=") + HINDSIGHT_FAKE_PLUGIN}),
      kUsageError, {"is from another build", "hindsight.torch-plugin/0 another build"});
  ExpectOneLineError(
      Run({"simulate", "--predictor", "learned:m.pt", "--scenes", "1", "--out", "sim.db"},
          {std::string("HINDSIGHT_TORCH_PLUGIN=") + HINDSIGHT_NOT_A_PLUGIN}),
      kUsageError, {"is not a hindsight plugin"});
}
#endif

}  // namespace
}  // namespace hindsight
