// The collision kernel built for avx2 (flags in CMakeLists.txt); see collision_kernel_impl.h.
#define HS_LANES 8
#define HS_FUNC SumsAvx2
#define HS_COSSIN CosSinAvx2
#include "driving/reward/collision_kernel_impl.h"
