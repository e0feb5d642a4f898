// The collision kernel's one source (collision_kernel.h), included by one
// translation unit per instruction set with
//   HS_LANES  lanes per vector (1, 8 or 16)
//   HS_FUNC   the function to define (SumsScalar, SumsAvx2, SumsAvx512)
//   HS_COSSIN the cosine and sine function to define (CosSinScalar, ...)
// and compiled with -ffp-contract=off, so that every build performs the same
// IEEE-754 single-precision operations in the same order: lane i of a vector
// computes exactly what the scalar build computes for candidate i. Only GCC
// vector extensions (and, to test whether any lane is set, one intrinsic);
// everything in an anonymous namespace (nothing here may be shared with
// another translation unit: see collision_kernel.h).
#include <cstddef>
#include <cstdint>

#include "driving/reward/collision_kernel.h"

#if HS_LANES > 1
#include <immintrin.h>
#endif

namespace hindsight::collision_kernel {
namespace {

constexpr int W = HS_LANES;
typedef float F __attribute__((vector_size(4 * W)));
typedef std::int32_t I __attribute__((vector_size(4 * W)));
typedef double D __attribute__((vector_size(8 * W)));

inline F Load(const float* p) {
  F v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline F Splat(float s) { return F{} + s; }
inline F Abs(F v) { return (F)((I)v & 0x7fffffff); }
inline F Max(F a, F b) { return a > b ? a : b; }
inline F Min(F a, F b) { return a < b ? a : b; }
inline F FlipSign(F v, I mask) { return (F)((I)v ^ (mask & (std::int32_t)0x80000000u)); }

// Whether any lane of a comparison mask (-1 / 0 per lane) is set.
inline bool AnyLane(I m) {
#if HS_LANES == 16
  return _mm512_test_epi32_mask((__m512i)m, (__m512i)m) != 0;
#elif HS_LANES == 8
  return _mm256_movemask_ps((__m256)m) != 0;
#else
  return m[0] != 0;
#endif
}

// 1.5 * 2^23: x + kMagic - kMagic rounds x to the nearest integer (|x| < 2^22),
// and the bits of x + kMagic hold that integer plus 0x4B400000.
constexpr float kMagic = 12582912.0f;
constexpr std::int32_t kMagicBits = 0x4B400000;

// exp(-a) for 0 <= a <= 87 (the result stays a normal float): a = n ln2 + r
// with |r| <= ln2 / 2 (Cody-Waite, two-part ln2), e^r by the degree-6
// polynomial of Cephes' expf, 2^n from the exponent bits. About 1 ulp.
inline F ExpNeg(F a) {
  const F x = -a;
  const F t = x * 1.44269504088896341f + kMagic;
  const F n = t - kMagic;
  F r = x - n * 0.693359375f;
  r = r - n * -2.12194440e-4f;
  const F z = r * r;
  F p = Splat(1.9875691500e-4f);
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const F er = p * z + r + 1.0f;
  const I bits = (((I)t - kMagicBits) + 127) << 23;
  return er * (F)bits;
}

// cos and sin of th in [-pi, pi] (a little beyond is fine): th = q pi/2 + r,
// |r| <= pi/4 (three-part pi/2), Cephes' sinf / cosf polynomials, quadrant
// by q. About 1e-7 absolute.
inline void CosSin(F th, F* c, F* s) {
  const F t = th * 0.636619772367581343f + kMagic;
  const F q = t - kMagic;
  const I qi = (I)t - kMagicBits;
  F r = th - q * 1.5703125f;
  r = r - q * 4.837512969970703125e-4f;
  r = r - q * 7.54978995489188216e-8f;
  const F z = r * r;
  F sp = Splat(-1.9515295891e-4f);
  sp = sp * z + 8.3321608736e-3f;
  sp = sp * z - 1.6666654611e-1f;
  const F sin_r = sp * z * r + r;
  F cp = Splat(2.443315711809948e-5f);
  cp = cp * z - 1.388731625493765e-3f;
  cp = cp * z + 4.166664568298827e-2f;
  const F cos_r = cp * z * z - 0.5f * z + 1.0f;
  const I swap = (qi & 1) != 0;
  const F sv = swap ? cos_r : sin_r;
  const F cv = swap ? sin_r : cos_r;
  *s = FlipSign(sv, (qi & 2) != 0);
  *c = FlipSign(cv, ((qi + 1) & 2) != 0);
}

}  // namespace

void HS_FUNC(const Input& in, double* sums) {
  const int P = in.padded_candidates;
  const int H = in.horizon;
  const F zero = Splat(0.0f);
  const F one = Splat(1.0f);
  for (int k0 = 0; k0 < P; k0 += W) {
    D total = {};
    for (int h = 0; h < H; ++h) {
      const std::size_t row = static_cast<std::size_t>(h) * P + k0;
      const F ex = Load(in.ego_x + row);
      const F ey = Load(in.ego_y + row);
      F ec, es;
      CosSin(Load(in.ego_heading + row), &ec, &es);
      F step_sum = zero;
      for (std::int32_t i = in.box_start[h]; i < in.box_start[h + 1]; ++i) {
        const float bc = in.box_cos[i], bs = in.box_sin[i];
        const float bhl = in.box_hl[i], bhw = in.box_hw[i];
        const F dx = in.box_x[i] - ex;
        const F dy = in.box_y[i] - ey;
        // The skip bound first: the gap on the other box's own axes.
        const F along = Abs(dx * bc + dy * bs) - bhl;
        const F across = Abs(dy * bc - dx * bs) - bhw;
        const I near = Max(along, across) <= in.skip_beyond;
        if (!AnyLane(near)) continue;
        // The full separating-axis gap (geometry/box.h).
        const F rel_cos = Abs(bc * ec + bs * es);
        const F rel_sin = Abs(bs * ec - bc * es);
        const F d1 = Abs(dx * ec + dy * es) - in.ego_hl - (bhl * rel_cos + bhw * rel_sin);
        const F d2 = Abs(dy * ec - dx * es) - in.ego_hw - (bhl * rel_sin + bhw * rel_cos);
        const F d3 = along - (in.ego_hl * rel_cos + in.ego_hw * rel_sin);
        const F d4 = across - (in.ego_hl * rel_sin + in.ego_hw * rel_cos);
        const F d = Max(Max(d1, d2), Max(d3, d4));
        // σ(-z), z = κd: e^{-|z|} / (1 + e^{-|z|}) for z >= 0, 1 / (1 + e^{-|z|}) below.
        const F z = in.kappa * d;
        const F e = ExpNeg(Min(Abs(z), Splat(87.0f)));
        const F numerator = z >= 0.0f ? e : one;
        const F kernel = numerator / (one + e);
        step_sum += near ? kernel : zero;
      }
      total += __builtin_convertvector(step_sum, D);
    }
    __builtin_memcpy(sums + k0, &total, sizeof total);
  }
}

void HS_COSSIN(const float* angle, int n, float* cos, float* sin) {
  for (int i = 0; i < n; i += W) {
    F c, s;
    CosSin(Load(angle + i), &c, &s);
    __builtin_memcpy(cos + i, &c, sizeof c);
    __builtin_memcpy(sin + i, &s, sizeof s);
  }
}

}  // namespace hindsight::collision_kernel
