// The collision kernel built for avx512 (flags in CMakeLists.txt); see collision_kernel_impl.h.
#define HS_LANES 16
#define HS_FUNC SumsAvx512
#define HS_COSSIN CosSinAvx512
#include "driving/reward/collision_kernel_impl.h"
