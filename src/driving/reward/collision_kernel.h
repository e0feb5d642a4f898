// The float32 collision kernel of the `tpp` reward (docs/method.md §4.2):
// for every candidate k, Σ_h Σ_j σ(−κ·d(e_kh, o_jh)) over the observed other
// boxes o_jh at each step h, with the separating-axis gap d of
// geometry/box.h. Vectorised over candidates, in three builds of one source
// (collision_kernel_impl.h): scalar (any CPU), AVX2 and AVX-512, chosen at run
// time. Every build does the same IEEE operations in the same order (no fused
// multiply-add, one exp and one sine/cosine approximation written out in
// basic operations, sums in the same order per candidate), so the three give
// bit-identical sums and scores do not depend on the machine.
//
// This header is the kernel's plain interface: raw arrays only, so that the
// per-ISA translation units instantiate no C++ library template (an
// AVX-512 copy of an inline function could otherwise be picked by the linker
// for code that runs on any CPU).
#pragma once

#include <cstdint>

namespace hindsight::collision_kernel {

/// Candidates are processed in blocks of this many lanes (the widest ISA's);
/// every candidate array is padded to a multiple of it.
inline constexpr int kBlock = 16;

/// One replanning step in structure-of-arrays form, float32. Positions are
/// relative to an origin near the ego (the caller subtracts it in float64),
/// headings wrapped to [-π, π].
struct Input {
  int padded_candidates = 0;  ///< K rounded up to a multiple of kBlock
  int horizon = 0;            ///< H
  /// Candidate poses, [H][padded_candidates]: row h is every candidate's
  /// planned state at step h.
  const float* ego_x = nullptr;
  const float* ego_y = nullptr;
  const float* ego_heading = nullptr;
  /// Other boxes observed at step h are box_*[box_start[h] .. box_start[h + 1]).
  const std::int32_t* box_start = nullptr;  ///< [H + 1]
  const float* box_x = nullptr;
  const float* box_y = nullptr;
  const float* box_cos = nullptr;  ///< cos of the box heading
  const float* box_sin = nullptr;
  const float* box_hl = nullptr;  ///< half length, m
  const float* box_hw = nullptr;  ///< half width, m
  float kappa = 0.0f;             ///< κ, 1/m
  float ego_hl = 0.0f;            ///< ego half length, m
  float ego_hw = 0.0f;            ///< ego half width, m
  /// A pair whose cheap lower bound of the gap (two of the four
  /// separating-axis terms, the ego's extent bounded by its circumradius)
  /// exceeds this adds exactly 0; the caller derives it from the proven skip
  /// bound (TppReward).
  float skip_beyond = 0.0f;
};

/// sums[k] = Σ_h Σ_j σ(−κ·d) for k < padded_candidates: per step a float32
/// sum over j in box order, added to a float64 total in step order.
void SumsScalar(const Input& in, double* sums);
void SumsAvx2(const Input& in, double* sums);
void SumsAvx512(const Input& in, double* sums);

/// cos[i] and sin[i] of angle[i] for i < n, by the approximation the kernel
/// applies to the candidates' headings (about 1e-7 absolute for |angle| <=
/// π; the caller wraps), for the other boxes' headings. n is a multiple of
/// kBlock (the caller pads).
void CosSinScalar(const float* angle, int n, float* cos, float* sin);
void CosSinAvx2(const float* angle, int n, float* cos, float* sin);
void CosSinAvx512(const float* angle, int n, float* cos, float* sin);

}  // namespace hindsight::collision_kernel
