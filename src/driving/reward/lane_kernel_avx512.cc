// The lane kernel built for avx512 (flags in CMakeLists.txt); see lane_kernel_impl.h.
#define HS_LANES 8
#define HS_FUNC ExcessSumsAvx512
#include "driving/reward/lane_kernel_impl.h"
