#include "genplan/register.h"

namespace hindsight::genplan {

void RegisterLearnedSamplers() {}

}  // namespace hindsight::genplan
