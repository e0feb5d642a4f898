#include "apps/hindsight/cli.h"

namespace hindsight::cli {

void AddSocialNavCommand(CLI::App&) {}

}  // namespace hindsight::cli
