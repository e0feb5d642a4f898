// `hindsight sim` (being built).
#include "apps/hindsight/cli.h"

namespace hindsight::cli {

void AddSimulateCommand(CLI::App& app) { (void)app; }

}  // namespace hindsight::cli
