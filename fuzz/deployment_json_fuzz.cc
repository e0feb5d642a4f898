// libFuzzer target: one `hindsight.deployment/1` document
// (ParseDeploymentJson, the reader behind `import`, `score FILE.json`).
// Oracles (fuzz_oracle.h): refusals are one-line library errors; an accepted
// scene round-trips byte for byte (write -> parse -> write) and scores in
// float32, float64 and the float64 reference without an error (the invariant
// "an accepted log is always scorable", docs/reliability.md).
#include <cstddef>
#include <cstdint>
#include <exception>

#include "driving/io/deployment_json.h"
#include "driving/scoring/scorer.h"
#include "fuzz/fuzz_oracle.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hindsight;
  Deployment d;
  if (!fuzz::Accepts([&] { d = ParseDeploymentJson(fuzz::Text(data, size), "fuzz.json"); }))
    return 0;
  try {
    const std::string once = WriteDeploymentJson(d);
    fuzz::ExpectSame(WriteDeploymentJson(ParseDeploymentJson(once, "again.json")), once,
                     "export -> import -> export");
    for (const RewardPrecision p :
         {RewardPrecision::kFloat32, RewardPrecision::kFloat64, RewardPrecision::kReference}) {
      ScoreOptions o;
      o.precision = p;
      o.threads = 1;
      o.keep_steps = true;
      ScoreDeployment(d, o, "fuzz.json");
    }
  } catch (const std::exception& e) {
    fuzz::Finding("an accepted scene failed to round-trip or score", e.what());
  }
  return 0;
}
