// libFuzzer target: the recorded-track loaders (CITR pedestrian and vehicle
// CSV, ETH/UCY text), through a scratch file since they read paths. The
// first byte picks the loader. Oracles (fuzz_oracle.h): refusals are
// one-line library errors; every track loaded satisfies Track::Validate.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz/fuzz_oracle.h"
#include "tracks/track.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hindsight;
  if (size == 0) return 0;
  static fuzz::ScratchFile file("tracks.txt");
  const auto& path = file.Write(data + 1, size - 1);
  std::vector<tracks::Track> loaded;
  fuzz::Accepts([&] {
    switch (data[0] % 3) {
      case 0:
        loaded = tracks::LoadCitrPedestrians(path);
        break;
      case 1:
        loaded = tracks::LoadCitrVehicle(path);
        break;
      default:
        loaded = tracks::LoadEthUcy(path);
        break;
    }
  });
  for (const tracks::Track& t : loaded)
    if (const std::string why = t.Validate(); !why.empty()) fuzz::Finding("a loaded track", why);
  return 0;
}
