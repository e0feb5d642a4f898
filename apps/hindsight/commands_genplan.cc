#include "apps/hindsight/cli.h"

namespace hindsight::cli {

void AddTrainVqVaeCommand(CLI::App&) {}
void AddTrainCvaeCommand(CLI::App&) {}

}  // namespace hindsight::cli
