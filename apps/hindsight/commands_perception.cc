#include "apps/hindsight/cli.h"

namespace hindsight::cli {

void AddPerceptionCommand(CLI::App&) {}

}  // namespace hindsight::cli
