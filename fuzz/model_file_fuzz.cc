// libFuzzer target: the container check every model file passes before it
// reaches LibTorch (CheckStoredZip, core/zip_check.h: predictor checkpoints,
// `torchscript:` modules, VQ-VAE and CVAE checkpoints). LibTorch itself is not
// built with the sanitizers and cannot be fuzzed here; this target holds the
// check to the oracle of fuzz_oracle.h (never a crash, a hang or a read out
// of bounds; refusals are one-line library errors).
#include <cstddef>
#include <cstdint>

#include "core/zip_check.h"
#include "fuzz/fuzz_oracle.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hindsight;
  fuzz::Accepts([&] { CheckStoredZip(fuzz::Text(data, size), "fuzz.pt", "model file"); });
  return 0;
}
