// The lane kernel of the `tpp` reward (docs/method.md §4.2): for every
// candidate k, Σ_h max(0, dist(p_kh, ℓ) − (w_ℓ − W)/2), ℓ the lane whose
// centreline is nearest to the planned position p_kh (ties to the lower lane
// index), W the ego's width. float64 throughout, and exact: the same nearest
// lane, distance and sum, bit for bit, as LaneLocator::Query summed over the
// steps in order (geometry/polyline_grid.h fixes the distance's operations).
//
// Vectorised over candidates, in three builds of one source
// (lane_kernel_impl.h): scalar, AVX2 (4 lanes) and AVX-512 (8 lanes), chosen
// at run time like the collision kernel. The lanes of a block at step h each
// walk their own point's cell list, entry j of every list gathered at once
// and masked past each list's end, keeping the nearest with the tie rule of
// the index; a point outside the grid or in a cell without a list scans
// every segment. A point within (min_ℓ w_ℓ − W)/2 of the first segment of
// its list (lists start with the segment nearest to the cell's centre) has
// an excess of exactly 0 whichever segment is nearest, and its lane stops
// there. Plain interface, as collision_kernel.h explains.
#pragma once

#include <cstdint>

#include "geometry/polyline_grid.h"

namespace hindsight::lane_kernel {

/// The candidate arrays are padded to a multiple of this (the widest build's
/// lanes; the collision kernel's block is a multiple of it).
inline constexpr int kBlock = 8;

struct Input {
  PolylineGrid grid;                   ///< the lanes' centrelines (polyline i = lane i)
  const double* lane_width = nullptr;  ///< [lanes], full width w_ℓ, m
  double min_lane_width = 0.0;         ///< min over lanes of w_ℓ, m
  double ego_width = 0.0;              ///< W, m
  int candidates = 0;                  ///< K; lanes past it are padding
  int padded_candidates = 0;           ///< K rounded up to a multiple of kBlock
  int horizon = 0;                     ///< H
  /// Planned positions, world frame, [H][padded_candidates].
  const double* x = nullptr;
  const double* y = nullptr;
};

/// sums[k] = Σ_h excess(p_kh) for k < padded_candidates, added in step
/// order from 0.
/// Precondition: grid.num_segments > 0.
void ExcessSumsScalar(const Input& in, double* sums);
void ExcessSumsAvx2(const Input& in, double* sums);
void ExcessSumsAvx512(const Input& in, double* sums);

}  // namespace hindsight::lane_kernel
