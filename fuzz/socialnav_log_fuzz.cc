// libFuzzer target: one `hindsight.socialnav/1` deployment document
// (navstudy::ParseDeploymentJson, the reader behind `socialnav import` and
// `socialnav score FILE`). Oracles (fuzz_oracle.h): refusals are one-line
// library errors; an accepted deployment round-trips byte for byte.
#include <cstddef>
#include <cstdint>
#include <exception>

#include "fuzz/fuzz_oracle.h"
#include "navstudy/format.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hindsight;
  navstudy::SocialNavDeployment d;
  if (!fuzz::Accepts(
          [&] { d = navstudy::ParseDeploymentJson(fuzz::Text(data, size), "fuzz.json"); }))
    return 0;
  try {
    const std::string once = navstudy::DeploymentToJson(d);
    fuzz::ExpectSame(navstudy::DeploymentToJson(navstudy::ParseDeploymentJson(once, "again.json")),
                     once, "write -> read -> write");
  } catch (const std::exception& e) {
    fuzz::Finding("an accepted deployment failed to round-trip", e.what());
  }
  return 0;
}
