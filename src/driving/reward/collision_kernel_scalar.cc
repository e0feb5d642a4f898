// The collision kernel built for any CPU (no instruction-set flags); see collision_kernel_impl.h.
#define HS_LANES 1
#define HS_FUNC SumsScalar
#define HS_COSSIN CosSinScalar
#include "driving/reward/collision_kernel_impl.h"
