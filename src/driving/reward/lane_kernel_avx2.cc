// The lane kernel built for avx2 (flags in CMakeLists.txt); see lane_kernel_impl.h.
#define HS_LANES 4
#define HS_FUNC ExcessSumsAvx2
#include "driving/reward/lane_kernel_impl.h"
