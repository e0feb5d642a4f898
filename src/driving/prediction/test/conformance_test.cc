// The predictor conformance suite (predictor_conformance.h) on the built-in
// predictors, made through the registry as the CLI makes them.
#include <gtest/gtest.h>

#include "driving/prediction/registry.h"
#include "driving/prediction/test/predictor_conformance.h"

namespace hindsight::testing {
namespace {

INSTANTIATE_TEST_SUITE_P(
    Builtin, PredictorConformanceTest,
    ::testing::Values(PredictorCase{"cv", MakePredictorFactory("cv"), /*ego_conditioned=*/false},
                      PredictorCase{"idm", MakePredictorFactory("idm"), /*ego_conditioned=*/true}),
    PredictorCaseName);

}  // namespace
}  // namespace hindsight::testing
