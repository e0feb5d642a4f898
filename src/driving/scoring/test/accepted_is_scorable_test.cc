// The invariant of docs/reliability.md, as a property over mutated logs:
// whatever the reader accepts, scoring handles without an error (in every
// precision), and export -> import -> export is byte-identical. Mutations
// put extreme numbers (the limits and just past them, 1e308, subnormals,
// negative zero) into random numeric fields of real scenes, one to three at
// a time; a seeded generator makes every run the same.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "driving/io/deployment_json.h"
#include "driving/log/test/small_deployment.h"
#include "driving/scoring/scorer.h"

namespace hindsight {
namespace {

using Json = nlohmann::ordered_json;

// Pointers to every number of the document.
void Numbers(Json& j, std::vector<Json*>* out) {
  if (j.is_number()) {
    out->push_back(&j);
  } else if (j.is_array() || j.is_object()) {
    for (auto& child : j) Numbers(child, out);
  }
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AcceptedIsScorableTest, MutatedScenesThatValidateAreScoredAndRoundTrip) {
  const std::vector<std::string> bases = {
      WriteDeploymentJson(testing::SmallDeployment("small")),
      ReadText(std::string(HINDSIGHT_SOURCE_DIR) + "/docs/examples/minimal_scene.json")};
  const std::vector<double> extremes = {
      0.0,  -0.0,  1e308, -1e308, 4.9e-324, 1e-320, 1e7,   -1e7, 1.1e7, 1e6,
      -1e6, 1.1e6, 1000., 1001.,  -1000.,   1e15,   -1e15, 2e15, 1e-4,  0.9e-4,
      1e4,  1.1e4, 3.5,   -3.5,   1e300,    9.0e15, -1.0,  2.0,  100.0, 1e-9};
  std::mt19937_64 rng(20261223);
  int accepted = 0, tried = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    Json doc = Json::parse(bases[static_cast<std::size_t>(trial) % bases.size()]);
    std::vector<Json*> numbers;
    Numbers(doc, &numbers);
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      Json* n = numbers[rng() % numbers.size()];
      const double v = extremes[rng() % extremes.size()];
      // Integer fields keep integer values where the extreme is one.
      if (n->is_number_integer() && v == static_cast<double>(static_cast<std::int64_t>(v)) &&
          std::abs(v) < 9e18)
        *n = static_cast<std::int64_t>(v);
      else
        *n = v;
    }
    const std::string text = doc.dump();
    ++tried;
    Deployment d;
    try {
      d = ParseDeploymentJson(text, "mutant.json");
    } catch (const InvalidInput&) {
      continue;  // refused with one line: fine
    }
    ++accepted;
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + text.substr(0, 2000));
    for (const RewardPrecision p :
         {RewardPrecision::kFloat32, RewardPrecision::kFloat64, RewardPrecision::kReference}) {
      ScoreOptions o;
      o.precision = p;
      o.threads = 1;
      EXPECT_NO_THROW(ScoreDeployment(d, o, "mutant.json")) << RewardPrecisionName(p);
    }
    const std::string once = WriteDeploymentJson(d);
    EXPECT_EQ(WriteDeploymentJson(ParseDeploymentJson(once, "again.json")), once);
  }
  // The property means something only if many mutants pass validation.
  RecordProperty("accepted", accepted);
  RecordProperty("tried", tried);
  EXPECT_GT(accepted, tried / 5) << accepted << " of " << tried << " accepted";
}

}  // namespace
}  // namespace hindsight
