// libFuzzer target: opening and reading a deployment store (`*.db`) whose
// bytes are mutated: DeploymentStore::Open read-only, every scene read, and
// `hindsight check`'s DeploymentStore::Check. Oracles (fuzz_oracle.h):
// refusals are one-line library errors; a scene read back validates and
// round-trips through the interchange format.
#include <cstddef>
#include <cstdint>

#include "driving/io/deployment_json.h"
#include "driving/io/store.h"
#include "fuzz/fuzz_oracle.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hindsight;
  static fuzz::ScratchFile file("store.db");
  const auto& path = file.Write(data, size);
  fuzz::Accepts([&] {
    const DeploymentStore store = DeploymentStore::Open(path, DeploymentStore::Mode::kReadOnly);
    for (const std::string& id : store.Ids()) {
      fuzz::Accepts([&] {
        const std::string once = WriteDeploymentJson(store.Get(id));
        fuzz::ExpectSame(WriteDeploymentJson(ParseDeploymentJson(once, "again.json")), once,
                         "store -> export -> import -> export");
      });
    }
    for (const std::string& problem : store.Check().problems)
      if (problem.empty() || problem.find('\n') != std::string::npos)
        fuzz::Finding("a check problem is not one line", problem);
  });
  return 0;
}
