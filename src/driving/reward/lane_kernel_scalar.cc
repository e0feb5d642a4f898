// The lane kernel built for any CPU (no instruction-set flags); see lane_kernel_impl.h.
#define HS_LANES 1
#define HS_FUNC ExcessSumsScalar
#include "driving/reward/lane_kernel_impl.h"
