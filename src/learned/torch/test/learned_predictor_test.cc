#include "learned/predictor/learned_predictor.h"

#include <gtest/gtest.h>
#include <torch/script.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "driving/prediction/constant_velocity.h"
#include "driving/prediction/registry.h"
#include "driving/prediction/test/predictor_conformance.h"
#include "learned/predictor/test/test_data.h"
#include "learned/torch/net.h"

namespace hindsight::learned {
namespace {

using testing::TempPath;

const Sample& OneSample() {
  static const Dataset d = testing::SimulatedDataset(1);
  return d.samples[2];
}

// Three different ego plans: the logged future, and that future shifted.
EgoPlans ThreePlans(const Sample& s) {
  EgoPlans p;
  p.num_plans = 3;
  p.horizon = s.ego_future.horizon;
  for (int b = 0; b < 3; ++b)
    for (int h = 0; h < p.horizon; ++h) {
      State st = s.ego_future.at(0, h);
      st.x_m += 2.0 * b * (h + 1) * 0.1;
      p.states.push_back(st);
    }
  return p;
}

std::string TinyCheckpoint() {
  static const std::string path = [] {
    torch::manual_seed(11);
    PredictorNet net(testing::TinyConfig());
    const std::string p = TempPath("tiny");
    SaveCheckpoint(p, net, 0, "[]", "{}", nullptr);
    return p;
  }();
  return path;
}

TEST(LearnedPredictorTest, ThroughTheRegistryWithAValidBatchedPrediction) {
  RegisterLearnedPredictors();
  const auto factory = MakePredictorFactory("learned:" + TinyCheckpoint());
  const auto predictor = factory();
  EXPECT_EQ(predictor->name(), "learned:" + TinyCheckpoint());
  const Sample& s = OneSample();
  const EgoPlans plans = ThreePlans(s);
  const Prediction p = predictor->Predict(s.snapshot, plans);
  const int A = static_cast<int>(s.snapshot.humans.size());
  ValidatePrediction(p, 3, A, 30, "test");
  EXPECT_EQ(p.num_modes, 3);
  // Ego-conditioned: another plan, another prediction.
  double diff = 0.0;
  for (int a = 0; a < A; ++a) diff += std::abs(p.at(0, a, 0, 29).x_m - p.at(2, a, 0, 29).x_m);
  EXPECT_GT(diff, 1e-6);
  // One forward pass for all branches = one pass per branch.
  for (int b = 0; b < 3; ++b) {
    EgoPlans one;
    one.num_plans = 1;
    one.horizon = 30;
    one.states.assign(plans.states.begin() + b * 30, plans.states.begin() + (b + 1) * 30);
    const Prediction q = predictor->Predict(s.snapshot, one);
    for (int a = 0; a < A; ++a)
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(q.prob(0, a, k), p.prob(b, a, k), 1e-5);
        EXPECT_NEAR(q.at(0, a, k, 17).y_m, p.at(b, a, k, 17).y_m, 1e-3);
      }
  }
}

TEST(LearnedPredictorTest, MismatchedInputsAndFilesAreRejected) {
  const auto predictor = MakeLearnedPredictorFactory(TinyCheckpoint())();
  const Sample& s = OneSample();
  EgoPlans shorter;
  shorter.num_plans = 1;
  shorter.horizon = 20;
  shorter.states.assign(s.ego_future.states.begin(), s.ego_future.states.begin() + 20);
  EXPECT_THROW(predictor->Predict(s.snapshot, shorter), InvalidInput);
  SceneSnapshot other_dt = s.snapshot;
  other_dt.dt_s = 0.2;
  EXPECT_THROW(predictor->Predict(other_dt, s.ego_future), InvalidInput);
  SceneSnapshot alone = s.snapshot;
  alone.humans.clear();
  const Prediction empty = predictor->Predict(alone, s.ego_future);
  EXPECT_EQ(empty.num_humans, 0);
  EXPECT_EQ(empty.num_modes, 1);
  EXPECT_THROW(MakeLearnedPredictorFactory("/nonexistent/base.pt"), IoError);
  RegisterLearnedPredictors();
  EXPECT_THROW(MakePredictorFactory("learned:/nonexistent/base.pt"), IoError);
}

// A scripted constant-velocity model with the documented signature.
constexpr const char* kScriptedCv = R"JIT(
def forward(self, agents, poses, mask, ego_plan, ego_history):
    N = agents.size(0)
    A = agents.size(1)
    H = ego_plan.size(1)
    speed = agents[:, :, 64] * 10.0
    t = torch.arange(1, H + 1).float() * 0.1
    x = speed.unsqueeze(-1) * t
    xy = torch.stack([x, torch.zeros_like(x)], -1)
    return torch.zeros([N, 2]), xy.unsqueeze(2).repeat([1, 1, 2, 1, 1])
)JIT";

std::string SaveScript(const std::string& name, const std::string& source) {
  torch::jit::Module m("hindsight_test_model");
  m.define(source);
  const std::string path = TempPath(name);
  m.save(path);
  return path;
}

TEST(TorchScriptPredictorTest, AScriptedModuleLoadsAndMatchesConstantVelocity) {
  RegisterLearnedPredictors();
  const std::string path = SaveScript("cv_script", kScriptedCv);
  const auto predictor = MakePredictorFactory("torchscript:" + path)();
  const Sample& s = OneSample();
  const Prediction p = predictor->Predict(s.snapshot, ThreePlans(s));
  const Prediction cv = ConstantVelocityPredictor().Predict(s.snapshot, ThreePlans(s));
  ASSERT_EQ(p.num_modes, 2);
  for (int a = 0; a < p.num_humans; ++a) {
    EXPECT_NEAR(p.prob(1, a, 0), 0.5, 1e-12);
    for (int h : {0, 14, 29}) {
      EXPECT_NEAR(p.at(1, a, 1, h).x_m, cv.at(1, a, 0, h).x_m, 1e-3) << a << " " << h;
      EXPECT_NEAR(p.at(1, a, 1, h).y_m, cv.at(1, a, 0, h).y_m, 1e-3) << a << " " << h;
    }
  }
  std::filesystem::remove(path);
}

TEST(TorchScriptPredictorTest, BadModulesGiveClearErrors) {
  EXPECT_THROW(MakeTorchScriptPredictorFactory("/nonexistent/m.pt"), IoError);
  const std::string junk = TempPath("junk_script");
  std::ofstream(junk) << "not a module";
  EXPECT_THROW(MakeTorchScriptPredictorFactory(junk), InvalidInput);
  const std::string one_arg = SaveScript("one_arg", "def forward(self, x):\n    return x\n");
  try {
    MakeTorchScriptPredictorFactory(one_arg);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("expected 5"), std::string::npos) << e.what();
  }
  const Sample& s = OneSample();
  const std::string nan = SaveScript("nan", R"JIT(
def forward(self, agents, poses, mask, ego_plan, ego_history):
    N = agents.size(0)
    A = agents.size(1)
    H = ego_plan.size(1)
    return torch.zeros([N, 1]), torch.full([N, A, 1, H, 2], float('nan'))
)JIT");
  EXPECT_THROW(MakeTorchScriptPredictorFactory(nan)()->Predict(s.snapshot, s.ego_future),
               InvalidInput);
  const std::string shape = SaveScript("shape", R"JIT(
def forward(self, agents, poses, mask, ego_plan, ego_history):
    N = agents.size(0)
    return torch.zeros([N, 1]), torch.zeros([N, 1, 1, 3, 2])
)JIT");
  try {
    MakeTorchScriptPredictorFactory(shape)()->Predict(s.snapshot, s.ego_future);
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("positions have shape"), std::string::npos) << e.what();
  }
  const std::string not_tuple = SaveScript("not_tuple", R"JIT(
def forward(self, agents, poses, mask, ego_plan, ego_history):
    return agents
)JIT");
  EXPECT_THROW(MakeTorchScriptPredictorFactory(not_tuple)()->Predict(s.snapshot, s.ego_future),
               InvalidInput);
  for (const auto& p : {junk, one_arg, nan, shape, not_tuple}) std::filesystem::remove(p);
}

// The predictor conformance suite (driving/prediction/test/predictor_conformance.h)
// on an untrained tiny network (ego-conditioned: its inputs include the
// plan; its batched float32 kernels may round apart from a batch of one; it
// predicts the 30 steps it was built for) and
// on the scripted constant-velocity model (which ignores the plan). Built when
// each test runs, not when the tests are listed.
using ::hindsight::testing::PredictorCase;
using ::hindsight::testing::PredictorCaseName;
using ::hindsight::testing::PredictorConformanceTest;

INSTANTIATE_TEST_SUITE_P(
    Torch, PredictorConformanceTest,
    ::testing::Values(
        PredictorCase{"learned", [] { return MakeLearnedPredictorFactory(TinyCheckpoint())(); },
                      /*ego_conditioned=*/true, /*batch_tolerance=*/1e-5, /*fixed_horizon=*/30},
        PredictorCase{"torchscript",
                      [] {
                        static const std::string path = SaveScript("cv_conformance", kScriptedCv);
                        return MakeTorchScriptPredictorFactory(path)();
                      },
                      /*ego_conditioned=*/false}),
    PredictorCaseName);

}  // namespace
}  // namespace hindsight::learned
