// `hindsight render` (being built).
#include "apps/hindsight/cli.h"

namespace hindsight::cli {

void AddRenderCommand(CLI::App& app) { (void)app; }

}  // namespace hindsight::cli
