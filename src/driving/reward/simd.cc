#include "driving/reward/simd.h"

#include <atomic>
#include <cstdlib>

#include "core/error.h"

namespace hindsight {
namespace {

#if defined(__x86_64__) || defined(__i386__)
#define HS_X86 1
#else
#define HS_X86 0
#endif

std::atomic<int> forced{-1};  // ForceSimdIsa: an ISA, or -1 for none

std::string ActiveOrWhy(SimdIsa* isa) {
  const char* env = std::getenv("HINDSIGHT_SIMD");
  if (env == nullptr || *env == '\0') {
    *isa = AvailableSimdIsas().back();
    return {};
  }
  const std::optional<SimdIsa> parsed = ParseSimdIsa(env);
  if (!parsed) {
    return fmt::format(
        "HINDSIGHT_SIMD = \"{}\": not an instruction set (known: scalar, avx2, avx512)", env);
  }
  if (!SimdIsaAvailable(*parsed)) {
    return fmt::format("HINDSIGHT_SIMD = \"{}\": this {} cannot run it (available: {})", env,
                       HS_X86 ? "CPU" : "build", [] {
                         std::string names;
                         for (SimdIsa i : AvailableSimdIsas())
                           names += (names.empty() ? "" : ", ") + std::string(SimdIsaName(i));
                         return names;
                       }());
  }
  *isa = *parsed;
  return {};
}

}  // namespace

std::string_view SimdIsaName(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::kScalar:
      return "scalar";
    case SimdIsa::kAvx2:
      return "avx2";
    case SimdIsa::kAvx512:
      return "avx512";
  }
  return "?";
}

std::optional<SimdIsa> ParseSimdIsa(std::string_view name) {
  for (SimdIsa isa : {SimdIsa::kScalar, SimdIsa::kAvx2, SimdIsa::kAvx512})
    if (name == SimdIsaName(isa)) return isa;
  return std::nullopt;
}

bool SimdIsaAvailable(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::kScalar:
      return true;
#if HS_X86
    case SimdIsa::kAvx2:
      return __builtin_cpu_supports("avx2");
    case SimdIsa::kAvx512:
      return __builtin_cpu_supports("avx512f");
#else
    default:
      return false;
#endif
  }
  return false;
}

std::vector<SimdIsa> AvailableSimdIsas() {
  std::vector<SimdIsa> out;
  for (SimdIsa isa : {SimdIsa::kScalar, SimdIsa::kAvx2, SimdIsa::kAvx512})
    if (SimdIsaAvailable(isa)) out.push_back(isa);
  return out;
}

void ForceSimdIsa(std::optional<SimdIsa> isa) {
  HINDSIGHT_CHECK(!isa || SimdIsaAvailable(*isa));
  forced = isa ? static_cast<int>(*isa) : -1;
}

SimdIsa ActiveSimdIsa() {
  if (const int f = forced.load(std::memory_order_relaxed); f >= 0) return static_cast<SimdIsa>(f);
  static SimdIsa isa = SimdIsa::kScalar;
  static const std::string why = ActiveOrWhy(&isa);
  if (!why.empty()) ThrowInvalid("{}", why);
  return isa;
}

namespace {

// The three builds of one kernel function, for Build (x86 only has the
// vector ones).
#if HS_X86
#define HS_BUILDS(function) function##Scalar, function##Avx2, function##Avx512
#else
#define HS_BUILDS(function) function##Scalar, nullptr, nullptr
#endif

// The build of `isa` among a kernel function's three.
template <typename F>
F Build(SimdIsa isa, F scalar, F avx2, F avx512) {
  HINDSIGHT_CHECK(SimdIsaAvailable(isa));
  switch (isa) {
    case SimdIsa::kAvx2:
      return avx2;
    case SimdIsa::kAvx512:
      return avx512;
    case SimdIsa::kScalar:
      break;
  }
  return scalar;
}

}  // namespace

void CollisionSums(const collision_kernel::Input& in, double* sums, SimdIsa isa) {
  Build(isa, HS_BUILDS(collision_kernel::Sums))(in, sums);
}

void KernelCosSin(const float* angle, int n, float* cos, float* sin, SimdIsa isa) {
  HINDSIGHT_CHECK(n % collision_kernel::kBlock == 0);
  Build(isa, HS_BUILDS(collision_kernel::CosSin))(angle, n, cos, sin);
}

void LaneExcessSums(const lane_kernel::Input& in, double* sums, SimdIsa isa) {
  HINDSIGHT_CHECK(in.grid.num_segments > 0 && in.candidates >= 1 &&
                  in.padded_candidates >= in.candidates &&
                  in.padded_candidates % lane_kernel::kBlock == 0);
  Build(isa, HS_BUILDS(lane_kernel::ExcessSums))(in, sums);
}

}  // namespace hindsight
