#include "learned/torch/net.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "learned/predictor/test/test_data.h"

namespace hindsight::learned {
namespace {

using testing::TempPath;

struct Features {
  std::vector<SceneFeatures> scenes;
  std::vector<std::vector<float>> plans;
  Batch Collated(int horizon) const {
    std::vector<const SceneFeatures*> s;
    std::vector<const std::vector<float>*> p;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      s.push_back(&scenes[i]);
      p.push_back(&plans[i]);
    }
    return Collate(s, p, horizon);
  }
};

Features FeaturesOf(const Dataset& data, std::size_t count) {
  Features f;
  for (std::size_t i = 0; i < count; ++i) {
    const Sample& s = data.samples[i];
    f.scenes.push_back(FeaturizeScene(s.snapshot));
    f.plans.push_back(FeaturizePlans(s.snapshot.ego.history.back(), s.ego_future));
  }
  return f;
}

TEST(PredictorNetTest, OutputShapesAndDefaultSizeFitsTheIssue) {
  UseOneTorchThread();
  const Dataset data = testing::SimulatedDataset(1);
  ASSERT_GE(data.samples.size(), 3u);
  const Features f = FeaturesOf(data, 3);
  PredictorNet net(ModelConfig{});
  const Batch b = f.Collated(30);
  const NetOutput o = net->forward(b);
  const std::int64_t N = 3, A = b.agents.size(1);
  EXPECT_EQ(o.logits.sizes(), (std::vector<std::int64_t>{N, 6}));
  EXPECT_EQ(o.positions.sizes(), (std::vector<std::int64_t>{N, A, 6, 30, 2}));
  EXPECT_FALSE(torch::isnan(o.positions).any().item<bool>());
  std::int64_t params = 0;
  for (const auto& p : net->parameters()) params += p.numel();
  EXPECT_GE(params, 300000);  // the issue: 0.3-2 M parameters
  EXPECT_LE(params, 2000000);
}

TEST(PredictorNetTest, PaddingDoesNotChangeTheRealHumans) {
  torch::manual_seed(3);
  const Dataset data = testing::SimulatedDataset(2);
  // Two samples with different numbers of humans, alone and batched together.
  std::size_t i = 0, j = 0;
  for (std::size_t k = 1; k < data.samples.size(); ++k)
    if (data.samples[k].snapshot.humans.size() != data.samples[0].snapshot.humans.size()) j = k;
  ASSERT_NE(j, 0u) << "the test scenes should differ in their number of humans";
  Features both;
  for (std::size_t k : {i, j}) {
    both.scenes.push_back(FeaturizeScene(data.samples[k].snapshot));
    both.plans.push_back(
        FeaturizePlans(data.samples[k].snapshot.ego.history.back(), data.samples[k].ego_future));
  }
  PredictorNet net(testing::TinyConfig());
  torch::NoGradGuard g;
  const NetOutput together = net->forward(both.Collated(30));
  for (int n = 0; n < 2; ++n) {
    Features one;
    one.scenes = {both.scenes[n]};
    one.plans = {both.plans[n]};
    const NetOutput alone = net->forward(one.Collated(30));
    const auto A = alone.positions.size(1);
    EXPECT_TRUE(
        torch::allclose(alone.positions[0], together.positions[n].slice(0, 0, A), 1e-4, 1e-4));
    EXPECT_TRUE(torch::allclose(alone.logits[0], together.logits[n], 1e-4, 1e-4));
  }
}

TEST(PredictorNetTest, ZeroResidualIsConstantVelocity) {
  const Dataset data = testing::SimulatedDataset(1);
  const Features f = FeaturesOf(data, 1);
  PredictorNet net(testing::TinyConfig());
  torch::NoGradGuard g;
  for (auto& p : net->named_parameters())
    if (p.key().rfind("decoder.", 0) == 0) p.value().zero_();
  const Batch b = f.Collated(30);
  const NetOutput o = net->forward(b);
  const float speed = b.agents[0][0][(kHistoryRows - 1) * kHistoryValues + 4].item<float>() * 10.0f;
  EXPECT_NEAR(o.positions[0][0][1][29][0].item<float>(), speed * 3.0f, 1e-4);
  EXPECT_NEAR(o.positions[0][0][2][9][1].item<float>(), 0.0f, 1e-6);
}

// Training draws its initial weights from a generator of its own
// (SeededGenerator + InitializeFrom): the same values LibTorch's default
// initialisation draws after torch::manual_seed, so models trained before
// the switch replay bit for bit, and nothing else in the process moves them.
void ExpectSameParameters(torch::nn::Module& a, torch::nn::Module& b) {
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].key(), pb[i].key());
    EXPECT_TRUE(torch::equal(pa[i].value(), pb[i].value())) << pa[i].key();
  }
}

TEST(SeededGeneratorTest, InitialWeightsAreLibTorchsDrawnFromTheirOwnGenerator) {
  UseOneTorchThread();
  ModelConfig config = testing::TinyConfig();
  config.layers = 2;  // two attention layers: their draws interleave with the feed-forward ones
  for (std::uint64_t seed : {0u, 1u, 7u}) {
    torch::manual_seed(seed);
    PredictorNet process_wide(config);
    at::Generator gen = SeededGenerator(seed);
    torch::manual_seed(seed + 1000);  // the process-wide generator is elsewhere
    torch::rand({17});
    PredictorNet own(config, &gen);
    ExpectSameParameters(*process_wide, *own);
    // And the generator carries on where LibTorch's would: the next draw matches.
    torch::manual_seed(seed);
    PredictorNet again(config);
    const torch::Tensor next = torch::randn({5, 3});
    EXPECT_TRUE(torch::equal(torch::randn({5, 3}, gen, torch::kFloat), next));
  }
  // Another seed, other weights.
  at::Generator a = SeededGenerator(1), b = SeededGenerator(2);
  PredictorNet na(config, &a), nb(config, &b);
  EXPECT_FALSE(torch::equal(na->parameters()[0], nb->parameters()[0]));
}

TEST(SeededGeneratorTest, EachLayerKindMatchesLibTorch) {
  torch::manual_seed(3);
  torch::nn::Linear linear(7, 5), no_bias(torch::nn::LinearOptions(4, 2).bias(false));
  torch::nn::MultiheadAttention attn(torch::nn::MultiheadAttentionOptions(8, 2));
  // Layers pushed one by one: a constructor's arguments are built in no set order.
  auto two_layers = [] {
    torch::nn::Sequential s;
    s->push_back(torch::nn::Linear(3, 6));
    s->push_back(torch::nn::ReLU());
    s->push_back(torch::nn::Linear(6, 2));
    return s;
  };
  torch::nn::Sequential seq = two_layers();
  at::Generator gen = SeededGenerator(3);
  torch::nn::Linear linear2(7, 5), no_bias2(torch::nn::LinearOptions(4, 2).bias(false));
  torch::nn::MultiheadAttention attn2(torch::nn::MultiheadAttentionOptions(8, 2));
  torch::nn::Sequential seq2 = two_layers();
  InitializeFrom(gen, *linear2);
  InitializeFrom(gen, *no_bias2);
  InitializeFrom(gen, *attn2);
  InitializeFrom(gen, *seq2);
  ExpectSameParameters(*linear, *linear2);
  ExpectSameParameters(*no_bias, *no_bias2);
  ExpectSameParameters(*attn, *attn2);
  ExpectSameParameters(*seq, *seq2);
}

TEST(PlanInAgentFramesTest, HandWorkedPoint) {
  // Agent at (10, 0) m heading +y; the ego plan point (10, 5) heading +x at 5 m/s.
  auto plan = torch::tensor({1.0f, 0.5f, 1.0f, 0.0f, 0.5f}).view({1, 1, 5});
  auto pose = torch::tensor({10.0f / 50.0f, 0.0f, 0.0f, 1.0f}).view({1, 1, 4});
  const auto r = PlanInAgentFrames(plan, pose);
  ASSERT_EQ(r.sizes(), (std::vector<std::int64_t>{1, 1, 1, 5}));
  EXPECT_NEAR(r[0][0][0][0].item<float>(), 0.5f, 1e-6);  // 5 m ahead / 10
  EXPECT_NEAR(r[0][0][0][1].item<float>(), 0.0f, 1e-6);
  EXPECT_NEAR(r[0][0][0][2].item<float>(), 0.0f, 1e-6);   // cos(-90°)
  EXPECT_NEAR(r[0][0][0][3].item<float>(), -1.0f, 1e-6);  // sin(-90°)
  EXPECT_NEAR(r[0][0][0][4].item<float>(), 0.5f, 1e-6);
}

TEST(CheckpointTest, RoundTripIsBitIdentical) {
  torch::manual_seed(5);
  PredictorNet net(testing::TinyConfig());
  const std::string path = TempPath("ckpt");
  SaveCheckpoint(path, net, 3, "[{\"epoch\":3}]", "{\"kind\":\"test\"}", nullptr);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp." + std::to_string(::getpid())));
  Checkpoint c = LoadCheckpoint(path);
  EXPECT_EQ(c.config.ToJson(), testing::TinyConfig().ToJson());
  EXPECT_EQ(c.epochs_done, 3);
  EXPECT_EQ(c.meta_json, "{\"kind\":\"test\"}");
  EXPECT_FALSE(c.has_optimizer);
  auto a = net->named_parameters(), b = c.net->named_parameters();
  ASSERT_EQ(a.size(), b.size());
  for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), b[p.key()])) << p.key();
  std::filesystem::remove(path);
}

TEST(CheckpointTest, BadFilesGiveClearErrors) {
  EXPECT_THROW(LoadCheckpoint("/nonexistent/model.pt"), IoError);
  const std::string junk = TempPath("junk");
  std::ofstream(junk) << "not a model";
  try {
    LoadCheckpoint(junk);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("not a hindsight predictor checkpoint"),
              std::string::npos);
  }
  // A torch archive of something else.
  const std::string other = TempPath("other");
  torch::serialize::OutputArchive ar;
  ar.write("format", c10::IValue(std::string("someone.else/3")));
  ar.save_to(other);
  try {
    LoadCheckpoint(other);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("someone.else/3"), std::string::npos) << e.what();
  }
  std::filesystem::remove(junk);
  std::filesystem::remove(other);
}

TEST(ModelConfigTest, JsonRoundTripAndValidation) {
  ModelConfig c = testing::TinyConfig();
  EXPECT_EQ(ModelConfig::FromJson(c.ToJson()).ToJson(), c.ToJson());
  c.heads = 5;
  EXPECT_NE(c.Validate().find("heads = 5"), std::string::npos);
  EXPECT_THROW(ModelConfig::FromJson("{\"d_model\": 16}"), InvalidInput);
  EXPECT_THROW(ModelConfig::FromJson("[1, 2"), InvalidInput);
}

}  // namespace
}  // namespace hindsight::learned
