#include "driving/prediction/registry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>

#include "core/test/error_of.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::Contains;
using ::testing::HasSubstr;

// A predictor that remembers the argument of its spec.
class NamedPredictor final : public Predictor {
 public:
  explicit NamedPredictor(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  Prediction Predict(const SceneSnapshot& scene, const EgoPlans& plans) const override {
    Prediction p;
    p.Resize(plans.num_plans, static_cast<int>(scene.humans.size()), 1, plans.horizon);
    return p;
  }

 private:
  std::string name_;
};

TEST(PredictorRegistryTest, BuiltinsMakeTheirPredictors) {
  EXPECT_EQ(MakePredictorFactory("idm")()->name(), "idm");
  const PredictorFactory cv = MakePredictorFactory("cv");
  ASSERT_TRUE(cv);
  const std::unique_ptr<Predictor> a = cv();
  const std::unique_ptr<Predictor> b = cv();
  EXPECT_EQ(a->name(), "cv");
  EXPECT_NE(a.get(), b.get());  // one instance per call (per worker)
}

TEST(PredictorRegistryTest, UnknownSpecListsTheKnownOnes) {
  const std::string why = ErrorOf([] { MakePredictorFactory("x"); });
  EXPECT_THAT(why, HasSubstr("unknown predictor \"x\" (known: cv, idm"));
  EXPECT_THAT(ErrorOf([] { MakePredictorFactory("nope:file.pt"); }),
              HasSubstr("unknown predictor \"nope:file.pt\""));
  EXPECT_THAT(ErrorOf([] { MakePredictorFactory(""); }), HasSubstr("unknown predictor \"\""));
  EXPECT_THAT(ErrorOf([] { MakePredictorFactory("CV"); }), HasSubstr("unknown predictor \"CV\""));
}

TEST(PredictorRegistryTest, RegisteredPrefixGetsTheArgument) {
  RegisterPredictor("testlearned", [](const std::string& argument) -> PredictorFactory {
    return [argument] { return std::make_unique<NamedPredictor>("testlearned:" + argument); };
  });
  EXPECT_EQ(MakePredictorFactory("testlearned:base.pt")()->name(), "testlearned:base.pt");
  // Split at the first ':'; the argument keeps the rest, and may be empty.
  EXPECT_EQ(MakePredictorFactory("testlearned:C:/m.pt")()->name(), "testlearned:C:/m.pt");
  EXPECT_EQ(MakePredictorFactory("testlearned:")()->name(), "testlearned:");
  EXPECT_THAT(RegisteredPredictors(), Contains("testlearned:"));
  EXPECT_THAT(RegisteredPredictors(), Contains("cv"));
  EXPECT_THAT(ErrorOf([] { MakePredictorFactory("zzz"); }), HasSubstr("testlearned:<argument>"));
  // The bare prefix is not a spec.
  EXPECT_THAT(ErrorOf([] { MakePredictorFactory("testlearned"); }),
              HasSubstr("unknown predictor \"testlearned\""));
}

TEST(PredictorRegistryTest, RegisteringAgainReplacesTheMaker) {
  auto maker = [](const std::string& tag) {
    return [tag](const std::string&) -> PredictorFactory {
      return [tag] { return std::make_unique<NamedPredictor>(tag); };
    };
  };
  RegisterPredictor("testreplace", maker("first"));
  RegisterPredictor("testreplace", maker("second"));
  EXPECT_EQ(MakePredictorFactory("testreplace:x")()->name(), "second");
}

TEST(PredictorRegistryTest, MakerErrorsPropagate) {
  RegisterPredictor("testthrows", [](const std::string& argument) -> PredictorFactory {
    ThrowInvalid("testthrows: no model \"{}\"", argument);
  });
  EXPECT_THAT(ErrorOf([] { MakePredictorFactory("testthrows:missing.pt"); }),
              HasSubstr("no model \"missing.pt\""));
}

TEST(PredictorRegistryTest, RejectsBadPrefixes) {
  auto maker = [](const std::string&) -> PredictorFactory { return {}; };
  EXPECT_THAT(ErrorOf([&] { RegisterPredictor("", maker); }), HasSubstr("must not be empty"));
  EXPECT_THAT(ErrorOf([&] { RegisterPredictor("a:b", maker); }),
              HasSubstr("\"a:b\": must not contain ':'"));
  EXPECT_THAT(ErrorOf([&] { RegisterPredictor("cv", maker); }),
              HasSubstr("\"cv\": is a built-in predictor name"));
  EXPECT_THAT(ErrorOf([&] { RegisterPredictor("testempty", nullptr); }),
              HasSubstr("maker is empty"));
}

}  // namespace
}  // namespace hindsight
