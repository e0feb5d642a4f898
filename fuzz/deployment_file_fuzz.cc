// libFuzzer target: a file of `hindsight.deployment/1` scenes, one document or
// JSON Lines (DeploymentFileReader: the layout detection, line numbering,
// blank lines, a bad line among good ones). Oracles (fuzz_oracle.h):
// refusals are one-line library errors; every scene read round-trips.
#include <cstddef>
#include <cstdint>
#include <exception>

#include "driving/io/deployment_json.h"
#include "fuzz/fuzz_oracle.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hindsight;
  static fuzz::ScratchFile file("scenes.jsonl");
  file.Write(data, size);
  fuzz::Accepts([&] {
    DeploymentFileReader reader(file.path());
    Deployment d;
    while (reader.Next(&d)) {
      const std::string once = WriteDeploymentJson(d);
      fuzz::ExpectSame(WriteDeploymentJson(ParseDeploymentJson(once, "again.json")), once,
                       "export -> import -> export");
    }
  });
  return 0;
}
