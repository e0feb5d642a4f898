// Which build of the float32 collision kernel (collision_kernel.h) and of the
// float64 lane kernel (lane_kernel.h) runs:
// chosen at run time from what the CPU supports, or forced with the
// environment variable HINDSIGHT_SIMD=scalar|avx2|avx512 (to check on one
// machine what another would compute: every build gives the same bits).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "driving/reward/collision_kernel.h"
#include "driving/reward/lane_kernel.h"

namespace hindsight {

enum class SimdIsa { kScalar, kAvx2, kAvx512 };

/// "scalar", "avx2", "avx512".
std::string_view SimdIsaName(SimdIsa isa);
/// The ISA called `name`, or nullopt.
std::optional<SimdIsa> ParseSimdIsa(std::string_view name);
/// Whether this build has the ISA's kernel and this CPU can run it.
bool SimdIsaAvailable(SimdIsa isa);
/// Every available ISA, scalar first.
std::vector<SimdIsa> AvailableSimdIsas();
/// The ISA the float32 reward uses: the one ForceSimdIsa set, else
/// $HINDSIGHT_SIMD when set, else the widest available. Throws InvalidInput
/// "HINDSIGHT_SIMD = "x": ..." when the variable names no ISA or one this
/// machine cannot run.
SimdIsa ActiveSimdIsa();
/// For tests and benchmarks: makes ActiveSimdIsa() return `isa` (nullopt:
/// back to the environment / CPU). Precondition: `isa` is available. Not
/// for use while another thread evaluates rewards.
void ForceSimdIsa(std::optional<SimdIsa> isa);

/// collision_kernel::Sums* of `isa` (precondition: SimdIsaAvailable(isa)).
void CollisionSums(const collision_kernel::Input& in, double* sums, SimdIsa isa);
/// collision_kernel::CosSin* of `isa` (same preconditions).
void KernelCosSin(const float* angle, int n, float* cos, float* sin, SimdIsa isa);
/// lane_kernel::ExcessSums* of `isa` (precondition: SimdIsaAvailable(isa)).
void LaneExcessSums(const lane_kernel::Input& in, double* sums, SimdIsa isa);

}  // namespace hindsight
