// The lane kernel's one source (lane_kernel.h), included by one translation
// unit per instruction set with
//   HS_LANES  lanes per vector (1, 4 or 8 doubles)
//   HS_FUNC   the function to define (ExcessSumsScalar, ExcessSumsAvx2, ExcessSumsAvx512)
// and compiled with -ffp-contract=off: lane i of a vector performs exactly the
// float64 operations the scalar build performs for candidate i, which are
// those of PolylineIndex::Query and LaneLocator's excess. GCC vector
// extensions, and AVX2 / AVX-512 intrinsics for the gathers; everything in
// an anonymous namespace (see collision_kernel.h for why).
#include <cstddef>
#include <cstdint>

#include "driving/reward/lane_kernel.h"

#if HS_LANES > 1
#include <immintrin.h>
#endif
#if HS_LANES == 8
// GCC 12's AVX-512 headers start masked intrinsics from an "undefined"
// register, which -Wmaybe-uninitialized reports when inlined; a false alarm.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace hindsight::lane_kernel {
namespace {

constexpr int W = HS_LANES;
typedef double D __attribute__((vector_size(8 * W)));

inline D Load(const double* p) {
  D v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}

// The squared distance of geometry/polyline_grid.h, one point.
inline double Distance2(const PolylineSegment& s, double px, double py) {
  const double wx = px - s.ax, wy = py - s.ay;
  double t = (wx * s.vx + wy * s.vy) * s.inv_len2;
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  const double dx = wx - t * s.vx, dy = wy - t * s.vy;
  return dx * dx + dy * dy;
}

// The nearest of segments [first, last) to one point, with the tie rule of
// PolylineIndex (lower polyline index); polyline -1 when none compares.
struct Nearest {
  double d2;
  int polyline;
};
inline Nearest Scan(const PolylineSegment* first, const PolylineSegment* last, double px,
                    double py) {
  Nearest best{__builtin_inf(), -1};
  for (const PolylineSegment* s = first; s != last; ++s) {
    const double d2 = Distance2(*s, px, py);
    if (d2 < best.d2 || (d2 == best.d2 && s->polyline < best.polyline)) best = {d2, s->polyline};
  }
  return best;
}

// A squared distance to any segment at or below this gives an excess of
// exactly 0: with b = (min_ℓ w_ℓ − W)/2 >= 0 and d² <= fl(b²), the nearest
// distance is <= sqrt(d²) <= sqrt(fl(b²)) = b (correct rounding), no more
// than the nearest lane's own half band as Excess computes it, so Excess
// rounds to 0. -1 (no early stop) when b < 0.
inline double ZeroBelow(const Input& in) {
  const double b = 0.5 * (in.min_lane_width - in.ego_width);
  return b >= 0 ? b * b : -1.0;
}

// The lane term of one point whose nearest lane is `n` (LaneLocator::Query,
// then max(0, d - (w - W)/2)); 0 when there is no lane.
inline double Excess(const Input& in, const Nearest& n) {
  if (n.polyline < 0) return 0.0;
  const double e = __builtin_sqrt(n.d2) - 0.5 * (in.lane_width[n.polyline] - in.ego_width);
  return 0.0 < e ? e : 0.0;
}

// The excess of one point.
inline double PointExcess(const Input& in, double px, double py) {
  const PolylineGrid& g = in.grid;
  const double fx = (px - g.origin_x) * g.inv_cell;
  const double fy = (py - g.origin_y) * g.inv_cell;
  if (fx >= 0 && fy >= 0 && fx < static_cast<double>(g.nx) && fy < static_cast<double>(g.ny)) {
    const std::size_t c =
        static_cast<std::size_t>(static_cast<long>(fy) * g.nx + static_cast<long>(fx));
    if (!g.cell_scan[c]) {
      const PolylineSegment* first = g.cell_segments + g.cell_start[c];
      if (Distance2(*first, px, py) <= ZeroBelow(in)) return 0.0;  // see ZeroBelow
      return Excess(in, Scan(first, g.cell_segments + g.cell_start[c + 1], px, py));
    }
  }
  return Excess(in, Scan(g.segments, g.segments + g.num_segments, px, py));
}

// The excess of the first `lanes` of the W points (px, py) of one block,
// point by point; 0 in the other lanes (padding, dropped).
inline D PointsExcess(const Input& in, D px, D py, int lanes = W) {
  D e = {};
  for (int i = 0; i < W && i < lanes; ++i) e[i] = PointExcess(in, px[i], py[i]);
  return e;
}

#if HS_LANES == 8
// The excess of the 8 points (px, py) of one block: lane i walks its own
// cell list, segment j of every list at once (gathered), masked past the
// list's end; points outside the grid or in a scan cell take PointExcess.
inline D BlockExcess(const Input& in, D px, D py) {
  const PolylineGrid& g = in.grid;
  const __m512d fx = (__m512d)((px - g.origin_x) * g.inv_cell);
  const __m512d fy = (__m512d)((py - g.origin_y) * g.inv_cell);
  const __m512d zero = _mm512_setzero_pd();
  const __mmask8 inside =
      _mm512_cmp_pd_mask(fx, zero, _CMP_GE_OQ) & _mm512_cmp_pd_mask(fy, zero, _CMP_GE_OQ) &
      _mm512_cmp_pd_mask(fx, _mm512_set1_pd(static_cast<double>(g.nx)), _CMP_LT_OQ) &
      _mm512_cmp_pd_mask(fy, _mm512_set1_pd(static_cast<double>(g.ny)), _CMP_LT_OQ);
  const __m256i ix = _mm512_cvttpd_epi32(_mm512_maskz_mov_pd(inside, fx));
  const __m256i iy = _mm512_cvttpd_epi32(_mm512_maskz_mov_pd(inside, fy));
  const __m256i cell =
      _mm256_add_epi32(_mm256_mullo_epi32(iy, _mm256_set1_epi32(static_cast<int>(g.nx))), ix);
  // Cells answered by the full scan keep empty lists, and only those.
  const auto* starts = reinterpret_cast<const long long*>(g.cell_start);
  const __m512i first =
      _mm512_mask_i32gather_epi64(_mm512_setzero_si512(), inside, cell, starts, 8);
  const __m512i last = _mm512_mask_i32gather_epi64(
      _mm512_setzero_si512(), inside, _mm256_add_epi32(cell, _mm256_set1_epi32(1)), starts, 8);
  const __m512i length = _mm512_sub_epi64(last, first);
  const __mmask8 listed = _mm512_cmpgt_epi64_mask(length, _mm512_setzero_si512());
  const unsigned scan = ~static_cast<unsigned>(listed) & 0xffu;
  // Round j measures entry first + j of every list that long; entry k's
  // fields are the doubles 6k .. 6k + 4, its polyline the int32 at 12k + 10.
  // After the first round, lanes within the narrowest band of their first
  // segment are done (ZeroBelow); the later rounds serve only the others.
  constexpr int kDoubles = sizeof(PolylineSegment) / sizeof(double);
  static_assert(kDoubles == 6 && sizeof(PolylineSegment) == 48);
  const double* base = reinterpret_cast<const double*>(g.cell_segments);
  const auto* base32 = reinterpret_cast<const int*>(g.cell_segments);
  const __m256i first32 = _mm512_cvtepi64_epi32(first);
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d zero_below = _mm512_set1_pd(ZeroBelow(in));
  __m512d best = _mm512_set1_pd(__builtin_inf()), best_lane = best;
  __mmask8 open = listed;
  long long rounds = _mm512_mask_reduce_max_epi64(listed, length);
  for (long long j = 0; j < rounds; ++j) {
    const __mmask8 on = open & _mm512_cmplt_epi64_mask(_mm512_set1_epi64(j), length);
    const __m256i entry = _mm256_add_epi32(first32, _mm256_set1_epi32(static_cast<int>(j)));
    const __m256i index = _mm256_mullo_epi32(entry, _mm256_set1_epi32(kDoubles));
    const __m512d ax = _mm512_mask_i32gather_pd(zero, on, index, base + 0, 8);
    const __m512d ay = _mm512_mask_i32gather_pd(zero, on, index, base + 1, 8);
    const __m512d vx = _mm512_mask_i32gather_pd(zero, on, index, base + 2, 8);
    const __m512d vy = _mm512_mask_i32gather_pd(zero, on, index, base + 3, 8);
    const __m512d inv = _mm512_mask_i32gather_pd(zero, on, index, base + 4, 8);
    const __m512i lane32 = _mm512_mask_i32gather_epi32(
        _mm512_setzero_si512(), on, _mm512_castsi256_si512(_mm256_add_epi32(index, index)),
        base32 + 10, 4);
    const __m512d lane = _mm512_cvtepi32_pd(_mm512_castsi512_si256(lane32));
    const __m512d wx = _mm512_sub_pd((__m512d)px, ax), wy = _mm512_sub_pd((__m512d)py, ay);
    __m512d t = _mm512_mul_pd(_mm512_add_pd(_mm512_mul_pd(wx, vx), _mm512_mul_pd(wy, vy)), inv);
    t = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(t, zero, _CMP_LT_OQ), t, zero);
    t = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(t, one, _CMP_GT_OQ), t, one);
    const __m512d dx = _mm512_sub_pd(wx, _mm512_mul_pd(t, vx));
    const __m512d dy = _mm512_sub_pd(wy, _mm512_mul_pd(t, vy));
    const __m512d d2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
    const __mmask8 take = on & (_mm512_cmp_pd_mask(d2, best, _CMP_LT_OQ) |
                                (_mm512_cmp_pd_mask(d2, best, _CMP_EQ_OQ) &
                                 _mm512_cmp_pd_mask(lane, best_lane, _CMP_LT_OQ)));
    best = _mm512_mask_blend_pd(take, best, d2);
    best_lane = _mm512_mask_blend_pd(take, best_lane, lane);
    if (j == 0) {
      open &= static_cast<__mmask8>(~_mm512_cmp_pd_mask(d2, zero_below, _CMP_LE_OQ));
      rounds = open ? _mm512_mask_reduce_max_epi64(open, length) : 0;
    }
  }
  const __m256i lane_index = _mm512_cvttpd_epi32(_mm512_maskz_mov_pd(listed, best_lane));
  const __m512d width = _mm512_mask_i32gather_pd(zero, listed, lane_index, in.lane_width, 8);
  const __m512d e = _mm512_sub_pd(
      _mm512_sqrt_pd(best),
      _mm512_mul_pd(_mm512_set1_pd(0.5), _mm512_sub_pd(width, _mm512_set1_pd(in.ego_width))));
  D excess = (D)_mm512_maskz_mov_pd(_mm512_cmp_pd_mask(zero, e, _CMP_LT_OQ), e);
  for (int i = 0; i < 8; ++i)
    if (scan & (1u << i)) excess[i] = PointExcess(in, px[i], py[i]);
  return excess;
}
#elif HS_LANES == 4
// The same walk with AVX2 on 4 lanes: comparison results are lane masks of
// all-ones or zero, and the gathers take them as their mask.
typedef long long L __attribute__((vector_size(32)));

inline D BlockExcess(const Input& in, D px, D py) {
  const PolylineGrid& g = in.grid;
  const D zero = {};
  const D fx = (px - g.origin_x) * g.inv_cell, fy = (py - g.origin_y) * g.inv_cell;
  const L inside = (fx >= 0.0) & (fy >= 0.0) & (fx < static_cast<double>(g.nx)) &
                   (fy < static_cast<double>(g.ny));
  const __m128i ix = _mm256_cvttpd_epi32((__m256d)(inside ? fx : zero));
  const __m128i iy = _mm256_cvttpd_epi32((__m256d)(inside ? fy : zero));
  const __m128i cell =
      _mm_add_epi32(_mm_mullo_epi32(iy, _mm_set1_epi32(static_cast<int>(g.nx))), ix);
  // Cells answered by the full scan keep empty lists, and only those.
  const auto* starts = reinterpret_cast<const long long*>(g.cell_start);
  const L first =
      (L)_mm256_mask_i32gather_epi64(_mm256_setzero_si256(), starts, cell, (__m256i)inside, 8);
  const L last = (L)_mm256_mask_i32gather_epi64(
      _mm256_setzero_si256(), starts, _mm_add_epi32(cell, _mm_set1_epi32(1)), (__m256i)inside, 8);
  const L length = last - first;
  const L listed = length > 0;
  // Entry k's fields are the doubles 6k .. 6k + 4, its polyline the low half
  // of the sixth (see the AVX-512 build).
  constexpr int kDoubles = sizeof(PolylineSegment) / sizeof(double);
  static_assert(kDoubles == 6 && sizeof(PolylineSegment) == 48);
  const double* base = reinterpret_cast<const double*>(g.cell_segments);
  const auto* base64 = reinterpret_cast<const long long*>(g.cell_segments);
  const __m128i first32 = _mm256_castsi256_si128(
      _mm256_permutevar8x32_epi32((__m256i)first, _mm256_setr_epi32(0, 2, 4, 6, 0, 0, 0, 0)));
  const D zero_below = zero + ZeroBelow(in);
  D best = zero + __builtin_inf(), best_lane = best;
  L open = listed;
  auto longest = [&](L lanes) {
    long long n = 0;
    for (int i = 0; i < 4; ++i)
      if (lanes[i] && length[i] > n) n = length[i];
    return n;
  };
  long long rounds = longest(open);
  for (long long j = 0; j < rounds; ++j) {
    const L on = open & (length > j);
    const __m128i entry = _mm_add_epi32(first32, _mm_set1_epi32(static_cast<int>(j)));
    const __m128i index = _mm_mullo_epi32(entry, _mm_set1_epi32(kDoubles));
    const __m256d mask = (__m256d)on;
    const D ax = (D)_mm256_mask_i32gather_pd((__m256d)zero, base + 0, index, mask, 8);
    const D ay = (D)_mm256_mask_i32gather_pd((__m256d)zero, base + 1, index, mask, 8);
    const D vx = (D)_mm256_mask_i32gather_pd((__m256d)zero, base + 2, index, mask, 8);
    const D vy = (D)_mm256_mask_i32gather_pd((__m256d)zero, base + 3, index, mask, 8);
    const D inv = (D)_mm256_mask_i32gather_pd((__m256d)zero, base + 4, index, mask, 8);
    const __m256i word =
        _mm256_mask_i32gather_epi64(_mm256_setzero_si256(), base64 + 5, index, (__m256i)on, 8);
    const D lane = (D)_mm256_cvtepi32_pd(_mm256_castsi256_si128(
        _mm256_permutevar8x32_epi32(word, _mm256_setr_epi32(0, 2, 4, 6, 0, 0, 0, 0))));
    const D wx = px - ax, wy = py - ay;
    D t = (wx * vx + wy * vy) * inv;
    t = t < 0.0 ? zero : t;
    t = t > 1.0 ? zero + 1.0 : t;
    const D dx = wx - t * vx, dy = wy - t * vy;
    const D d2 = dx * dx + dy * dy;
    const L take = on & ((d2 < best) | ((d2 == best) & (lane < best_lane)));
    best = take ? d2 : best;
    best_lane = take ? lane : best_lane;
    if (j == 0) {
      open &= ~(d2 <= zero_below);
      rounds = longest(open);
    }
  }
  const __m128i lane_index = _mm256_cvttpd_epi32((__m256d)(listed ? best_lane : zero));
  const D width =
      (D)_mm256_mask_i32gather_pd((__m256d)zero, in.lane_width, lane_index, (__m256d)listed, 8);
  const D e = (D)_mm256_sqrt_pd((__m256d)best) - 0.5 * (width - in.ego_width);
  D excess = (listed & (0.0 < e)) ? e : zero;
  for (int i = 0; i < 4; ++i)
    if (!listed[i]) excess[i] = PointExcess(in, px[i], py[i]);
  return excess;
}
#endif

}  // namespace

void HS_FUNC(const Input& in, double* sums) {
  const int P = in.padded_candidates;
#if HS_LANES > 1
  // The gathers index doubles with int32: beyond that, point by point.
  const bool gather = in.grid.num_cell_segments < (1u << 31) / 12;
#endif
  for (int k0 = 0; k0 < P; k0 += W) {
    D total = {};
#if HS_LANES > 1
    // A block of one or two real candidates (a single executed plan) goes
    // point by point: the same bits, without idle lanes.
    const bool vector = gather && in.candidates - k0 > 2;
#endif
    for (int h = 0; h < in.horizon; ++h) {
      const std::size_t row = static_cast<std::size_t>(h) * P + k0;
      const D px = Load(in.x + row), py = Load(in.y + row);
#if HS_LANES > 1
      total += vector ? BlockExcess(in, px, py) : PointsExcess(in, px, py, in.candidates - k0);
#else
      total += PointsExcess(in, px, py);
#endif
    }
    __builtin_memcpy(sums + k0, &total, sizeof total);
  }
}

}  // namespace hindsight::lane_kernel
