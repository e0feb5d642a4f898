// libFuzzer target: one `hindsight.socialnav/1` deployment document
// (socialnav::study::ParseDeploymentJson, the reader behind `socialnav import` and
// `socialnav score FILE`). Oracles (fuzz_oracle.h): refusals are one-line
// library errors; an accepted deployment round-trips byte for byte.
#include <cstddef>
#include <cstdint>
#include <exception>

#include "fuzz/fuzz_oracle.h"
#include "socialnav/study/format.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hindsight;
  socialnav::study::SocialNavDeployment d;
  if (!fuzz::Accepts(
          [&] { d = socialnav::study::ParseDeploymentJson(fuzz::Text(data, size), "fuzz.json"); }))
    return 0;
  try {
    const std::string once = socialnav::study::DeploymentToJson(d);
    fuzz::ExpectSame(socialnav::study::DeploymentToJson(
                         socialnav::study::ParseDeploymentJson(once, "again.json")),
                     once, "write -> read -> write");
  } catch (const std::exception& e) {
    fuzz::Finding("an accepted deployment failed to round-trip", e.what());
  }
  return 0;
}
