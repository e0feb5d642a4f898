#include "driving/reward/tpp.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "driving/reward/simd.h"
#include "geometry/box.h"

namespace hindsight {
namespace {

// σ(-κ·d) of docs/method.md §4.2, written so that large κ·d does not overflow.
inline double CollisionKernel(double kappa, double gap_m) {
  const double z = kappa * gap_m;
  if (z >= 0) {
    const double e = std::exp(-z);
    return e / (1.0 + e);
  }
  return 1.0 / (1.0 + std::exp(z));
}

void CheckShapes(const RewardContext& ctx, std::span<const State> candidates,
                 std::span<double> rewards) {
  HINDSIGHT_CHECK(ctx.horizon >= 1);
  HINDSIGHT_CHECK(candidates.size() == rewards.size() * static_cast<std::size_t>(ctx.horizon));
  for (const auto& o : ctx.others) {
    HINDSIGHT_CHECK(o.states.size() == static_cast<std::size_t>(ctx.horizon));
    HINDSIGHT_CHECK(o.observed.size() == static_cast<std::size_t>(ctx.horizon));
  }
}

// Lane term for one position: max(0, dist(p, ℓ) - (w_ℓ - W)/2), ℓ the nearest lane.
inline double LaneExcess(const LaneLocator::Nearest& n, double ego_width_m) {
  if (n.lane < 0) return 0.0;
  return std::max(0.0, n.distance_m - 0.5 * (n.width_m - ego_width_m));
}

// progress and control terms, shared by both evaluations (cheap, O(H)).
void ProgressAndControl(const RewardContext& ctx, std::span<const State> e, double* progress,
                        double* control) {
  const int H = ctx.horizon;
  const double d_sat = std::max(ctx.ego_now.speed_mps, 2.0) * H * ctx.dt_s;
  const double dx = e[H - 1].x_m - ctx.ego_now.x_m, dy = e[H - 1].y_m - ctx.ego_now.y_m;
  *progress = (2.0 / std::numbers::pi) * std::atan(std::sqrt(dx * dx + dy * dy) / d_sat);
  // a = Δspeed / dt and ψ̇ = wrap(Δheading) / dt in one two-lane division
  // (SSE2, every x86-64): the same IEEE operations as two scalar ones.
  typedef double Pair __attribute__((vector_size(16)));
  double effort = 0.0;
  const State* prev = &ctx.ego_now;
  for (int h = 0; h < H; ++h) {
    const Pair q =
        Pair{e[h].speed_mps - prev->speed_mps, WrapAngle(e[h].heading_rad - prev->heading_rad)} /
        ctx.dt_s;
    const Pair q2 = q * q;
    effort += q2[0] + q2[1];
    prev = &e[h];
  }
  *control = effort / H;
}

}  // namespace

TppParams TppParams::FromList(const std::vector<std::pair<std::string, double>>& params,
                              const std::string& source) {
  TppParams p;
  for (const auto& [name, value] : params) {
    double* slot = nullptr;
    if (name == "w_collision") slot = &p.w_collision;
    if (name == "w_lane") slot = &p.w_lane;
    if (name == "w_progress") slot = &p.w_progress;
    if (name == "w_control") slot = &p.w_control;
    if (name == "collision_sharpness") slot = &p.collision_sharpness;
    if (slot == nullptr) {
      ThrowInvalid(
          "{}: reward.params.{} = {}: not a parameter of reward \"tpp\" (known: w_collision, "
          "w_lane, w_progress, w_control, collision_sharpness)",
          source, name, value);
    }
    if (!std::isfinite(value)) {
      ThrowInvalid("{}: reward.params.{} = {}: must be a finite number", source, name, value);
    }
    *slot = value;
  }
  if (p.collision_sharpness < 0) {
    ThrowInvalid("{}: reward.params.collision_sharpness = {}: must be >= 0", source,
                 p.collision_sharpness);
  }
  return p;
}

std::vector<std::pair<std::string, double>> TppParams::ToList() const {
  return {{"w_collision", w_collision},
          {"w_lane", w_lane},
          {"w_progress", w_progress},
          {"w_control", w_control},
          {"collision_sharpness", collision_sharpness}};
}

const std::string& TppReward::name() const {
  static const std::string kName = "tpp";
  return kName;
}

TppTerms TppReward::Terms(const RewardContext& ctx, std::span<const State> e) const {
  HINDSIGHT_CHECK(ctx.horizon >= 1 && e.size() == static_cast<std::size_t>(ctx.horizon));
  const int H = ctx.horizon;
  TppTerms t;
  // collision = (1/H) Σ_h Σ_j σ(-κ·d(e_h, o_jh)); unobserved (j, h) add nothing.
  double collision = 0.0;
  for (int h = 0; h < H; ++h) {
    const OrientedBox ego = OrientedBox::FromState(e[h], ctx.ego_size);
    for (const auto& o : ctx.others) {
      if (!o.observed[h]) continue;
      const double d = SeparatingAxisGap(ego, OrientedBox::FromState(o.states[h], o.size));
      collision += CollisionKernel(params_.collision_sharpness, d);
    }
  }
  t.collision = collision / H;
  double lane = 0.0;
  if (ctx.lanes != nullptr && !ctx.lanes->empty()) {
    for (int h = 0; h < H; ++h)
      lane += LaneExcess(ctx.lanes->QueryBruteForce(e[h].position()), ctx.ego_size.width_m);
  }
  t.lane = lane / H;
  ProgressAndControl(ctx, e, &t.progress, &t.control);
  t.reward = -(params_.w_collision * t.collision + params_.w_lane * t.lane +
               params_.w_control * t.control) +
             params_.w_progress * t.progress;
  return t;
}

void TppReward::EvaluateExact(const RewardContext& ctx, std::span<const State> candidates,
                              std::span<double> rewards) const {
  CheckShapes(ctx, candidates, rewards);
  const std::size_t H = static_cast<std::size_t>(ctx.horizon);
  for (std::size_t k = 0; k < rewards.size(); ++k)
    rewards[k] = Terms(ctx, candidates.subspan(k * H, H)).reward;
}

void TppReward::Evaluate(const RewardContext& ctx, std::span<const State> candidates,
                         std::span<double> rewards) const {
  EvaluateFast(ctx, candidates, rewards, /*float32=*/false);
}

void TppReward::EvaluateFloat32(const RewardContext& ctx, std::span<const State> candidates,
                                std::span<double> rewards) const {
  EvaluateFast(ctx, candidates, rewards, /*float32=*/true);
}

namespace {

// Skipping rule. On the other box's own axes v1, v2 the gap is at least
//   d >= max(|Δ·v1| - hl_j, |Δ·v2| - hw_j) - R_e
// (two of the four separating-axis terms, with the ego's projected
// half-extent bounded by its circumradius R_e). Past d_cut the kernel is
// below ε = mass / (w_collision · M), M the number of other agents, so all
// skipped pairs of a candidate (at most M per step, and the collision term
// is a mean over the H steps) move its reward by at most `mass`. The bound
// needs no trigonometry of the candidate. Returns the threshold on that
// lower bound plus R_e (infinite when nothing may be skipped).
double SkipBeyond(const TppParams& p, std::size_t num_others, double ego_radius, double mass) {
  if (!(p.collision_sharpness > 0)) return std::numeric_limits<double>::infinity();
  const double eps = mass / (std::abs(p.w_collision) * static_cast<double>(num_others));
  return std::log(1.0 / eps) / p.collision_sharpness + ego_radius;
}

// float64: skipped mass 1e-18, below the float64 resolution of any reward of
// magnitude >= 1e-2, so in practice the fast and exact rewards are the same
// numbers and discontinuous scores (TRFD's strict ">", the argmax) agree too.
constexpr double kSkippedMassFloat64 = 1e-18;
// float32: 1e-10, five orders below the 1e-5 tolerance of docs/method.md §4.2
// and below the float32 resolution of a reward of magnitude >= 1e-2.
constexpr double kSkippedMassFloat32 = 1e-10;

// The other agents' observed boxes at each step h, float64: boxes[start[h]
// .. start[h + 1]), centre, heading, half extents, and `far2`: beyond this
// squared centre distance the skipping rule below holds whatever the
// heading (max(|Δ·v1|, |Δ·v2|) >= |Δ|/√2 for orthonormal v1, v2; padded by
// 1e-9 relative and absolute against rounding), so the heading's cosine and
// sine are computed only for boxes some candidate comes near. One scratch
// per thread, reused.
struct ObservedBoxes {
  struct Box {
    double x, y, heading, hl, hw, far2;
    double c = 0.0, s = 0.0;
    bool have_trig = false;
  };
  std::vector<Box> boxes;
  std::vector<std::size_t> start;
};

ObservedBoxes& BoxesOf(const RewardContext& ctx, double skip_beyond) {
  thread_local ObservedBoxes out;
  out.boxes.clear();
  out.start.assign(1, 0);
  for (int h = 0; h < ctx.horizon; ++h) {
    for (const auto& o : ctx.others) {
      if (!o.observed[h]) continue;
      const State& st = o.states[h];
      const double hl = 0.5 * o.size.length_m, hw = 0.5 * o.size.width_m;
      const double r = std::numbers::sqrt2 * (skip_beyond + std::max(hl, hw) + 1e-9) * (1 + 1e-9);
      out.boxes.push_back({st.x_m, st.y_m, st.heading_rad, hl, hw, r * r});
    }
    out.start.push_back(out.boxes.size());
  }
  return out;
}

// Σ_h Σ_j σ(-κ·d) per candidate, float64, skipping provably negligible pairs.
void CollisionSums64(const RewardContext& ctx, std::span<const State> candidates, double kappa,
                     double skip_beyond, std::span<double> sums) {
  const int H = ctx.horizon;
  const double e_hl = 0.5 * ctx.ego_size.length_m, e_hw = 0.5 * ctx.ego_size.width_m;
  ObservedBoxes& boxes = BoxesOf(ctx, skip_beyond);
  for (std::size_t k = 0; k < sums.size(); ++k) {
    const std::span<const State> e = candidates.subspan(k * H, H);
    double collision = 0.0;
    for (int h = 0; h < H; ++h) {
      const State& eh = e[h];
      bool have_trig = false;
      double ec = 0.0, es = 0.0;
      for (std::size_t i = boxes.start[h]; i < boxes.start[h + 1]; ++i) {
        ObservedBoxes::Box& b = boxes.boxes[i];
        const double dx = b.x - eh.x_m, dy = b.y - eh.y_m;
        if (dx * dx + dy * dy > b.far2) continue;  // skipped below for any heading
        if (!b.have_trig) {
          b.c = std::cos(b.heading), b.s = std::sin(b.heading);
          b.have_trig = true;
        }
        const double along = std::abs(dx * b.c + dy * b.s) - b.hl;
        const double across = std::abs(dy * b.c - dx * b.s) - b.hw;
        if ((along > across ? along : across) > skip_beyond) continue;
        if (!have_trig) {
          ec = std::cos(eh.heading_rad);
          es = std::sin(eh.heading_rad);
          have_trig = true;
        }
        const double rel_cos = std::abs(b.c * ec + b.s * es);
        const double rel_sin = std::abs(b.s * ec - b.c * es);
        const double d = SeparatingAxisGap(eh.x_m, eh.y_m, ec, es, e_hl, e_hw, b.x, b.y, b.c, b.s,
                                           b.hl, b.hw, rel_cos, rel_sin);
        collision += CollisionKernel(kappa, d);
      }
    }
    sums[k] = collision;
  }
}

// Headings to [-π, π] (most already are), float32.
float WrappedHeading(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (std::abs(a) <= std::numbers::pi) return static_cast<float>(a);
  return static_cast<float>(a - kTwoPi * std::nearbyint(a * (1.0 / kTwoPi)));
}

// The candidates in structure-of-arrays form, rows [H][P], P = K rounded up
// to the block of the kernels that read them (padding lanes repeat the last
// candidate; their sums are dropped): world positions in float64 for the
// lane kernel, and for the collision kernel positions relative to the first
// candidate's position at the step (subtracted in float64, so that float32
// keeps ~1e-6 m over the ~10 m within which agents contribute anything,
// wherever the step is) and wrapped headings in float32. One pass over the
// candidates; one scratch per thread, so a replan allocates nothing once warm.
struct CandidateRows {
  std::size_t padded = 0;
  std::vector<double> x, y;
  std::vector<float> rel_x, rel_y, heading;
};
static_assert(collision_kernel::kBlock % lane_kernel::kBlock == 0);

const CandidateRows& RowsOf(std::span<const State> candidates, std::size_t K, int H, bool world,
                            bool relative) {
  thread_local CandidateRows rows;
  const std::size_t block = relative ? collision_kernel::kBlock : lane_kernel::kBlock;
  const std::size_t P = (K + block - 1) / block * block;
  const std::size_t n = P * static_cast<std::size_t>(H);
  rows.padded = P;
  if (world) rows.x.resize(n), rows.y.resize(n);
  if (relative) rows.rel_x.resize(n), rows.rel_y.resize(n), rows.heading.resize(n);
  for (std::size_t k = 0; k < P; ++k) {
    const State* e = candidates.data() + std::min(k, K - 1) * H;
    for (int h = 0; h < H; ++h) {
      const std::size_t i = static_cast<std::size_t>(h) * P + k;
      if (world) rows.x[i] = e[h].x_m, rows.y[i] = e[h].y_m;
      if (relative) {
        rows.rel_x[i] = static_cast<float>(e[h].x_m - candidates[h].x_m);
        rows.rel_y[i] = static_cast<float>(e[h].y_m - candidates[h].y_m);
        rows.heading[i] = WrappedHeading(e[h].heading_rad);
      }
    }
  }
  return rows;
}

// The same sums by the float32 kernel (collision_kernel.h), positions relative
// to the step's origin as in CandidateRows; the other boxes' cosines and sines
// by the kernel's own approximation.
void CollisionSums32(const RewardContext& ctx, std::span<const State> candidates,
                     const CandidateRows& rows, double kappa, double skip_beyond,
                     std::span<double> sums) {
  using collision_kernel::kBlock;
  const int H = ctx.horizon;
  struct Scratch {
    std::vector<float> bx, by, bh, bc, bs, bhl, bhw;
    std::vector<std::int32_t> start;
    std::vector<double> sums;
  };
  thread_local Scratch s;
  for (auto* v : {&s.bx, &s.by, &s.bh, &s.bc, &s.bs, &s.bhl, &s.bhw}) v->clear();
  s.start.assign(1, 0);
  for (int h = 0; h < H; ++h) {
    const double ox = candidates[h].x_m, oy = candidates[h].y_m;  // the step's origin
    for (const auto& o : ctx.others) {
      if (!o.observed[h]) continue;
      const State& st = o.states[h];
      s.bx.push_back(static_cast<float>(st.x_m - ox));
      s.by.push_back(static_cast<float>(st.y_m - oy));
      s.bh.push_back(WrappedHeading(st.heading_rad));
      s.bhl.push_back(static_cast<float>(0.5 * o.size.length_m));
      s.bhw.push_back(static_cast<float>(0.5 * o.size.width_m));
    }
    s.start.push_back(static_cast<std::int32_t>(s.bx.size()));
  }
  const std::size_t n = s.bh.size();
  s.bh.resize((n + kBlock - 1) / kBlock * kBlock, 0.0f);
  s.bc.resize(s.bh.size()), s.bs.resize(s.bh.size());
  const SimdIsa isa = ActiveSimdIsa();
  KernelCosSin(s.bh.data(), static_cast<int>(s.bh.size()), s.bc.data(), s.bs.data(), isa);
  collision_kernel::Input in;
  in.padded_candidates = static_cast<int>(rows.padded);
  in.horizon = H;
  in.ego_x = rows.rel_x.data(), in.ego_y = rows.rel_y.data(), in.ego_heading = rows.heading.data();
  in.box_start = s.start.data();
  in.box_x = s.bx.data(), in.box_y = s.by.data(), in.box_cos = s.bc.data();
  in.box_sin = s.bs.data(), in.box_hl = s.bhl.data(), in.box_hw = s.bhw.data();
  in.kappa = static_cast<float>(kappa);
  in.ego_hl = static_cast<float>(0.5 * ctx.ego_size.length_m);
  in.ego_hw = static_cast<float>(0.5 * ctx.ego_size.width_m);
  in.skip_beyond = static_cast<float>(skip_beyond);
  s.sums.resize(rows.padded);
  CollisionSums(in, s.sums.data(), isa);
  std::copy_n(s.sums.begin(), sums.size(), sums.begin());
}

// Σ_h of the lane term per candidate by the lane kernel (lane_kernel.h):
// exactly what LaneLocator::Query and LaneExcess give, summed in step order.
void LaneSums(const RewardContext& ctx, const CandidateRows& rows, std::span<double> sums) {
  thread_local std::vector<double> padded;
  padded.resize(rows.padded);
  lane_kernel::Input in;
  in.grid = ctx.lanes->grid();
  in.lane_width = ctx.lanes->widths_m();
  in.min_lane_width = ctx.lanes->min_width_m();
  in.ego_width = ctx.ego_size.width_m;
  in.candidates = static_cast<int>(sums.size());
  in.padded_candidates = static_cast<int>(rows.padded);
  in.horizon = ctx.horizon;
  in.x = rows.x.data(), in.y = rows.y.data();
  LaneExcessSums(in, padded.data(), ActiveSimdIsa());
  std::copy_n(padded.begin(), sums.size(), sums.begin());
}

}  // namespace

void TppReward::EvaluateFast(const RewardContext& ctx, std::span<const State> candidates,
                             std::span<double> rewards, bool float32) const {
  CheckShapes(ctx, candidates, rewards);
  const int H = ctx.horizon;
  const std::size_t K = rewards.size();
  const bool use_collision = params_.w_collision != 0.0 && !ctx.others.empty();
  const bool use_lane = params_.w_lane != 0.0 && ctx.lanes != nullptr && !ctx.lanes->empty();
  const bool collision32 = use_collision && float32;
  thread_local std::vector<double> collision, lane_sums;  // per thread, reused
  collision.assign(K, 0.0);
  lane_sums.assign(K, 0.0);
  const double ego_radius = std::hypot(0.5 * ctx.ego_size.length_m, 0.5 * ctx.ego_size.width_m);
  const double skip_beyond = use_collision
                                 ? SkipBeyond(params_, ctx.others.size(), ego_radius,
                                              float32 ? kSkippedMassFloat32 : kSkippedMassFloat64)
                                 : 0.0;
  if (K > 0 && (use_lane || collision32)) {
    const CandidateRows& rows = RowsOf(candidates, K, H, use_lane, collision32);
    if (use_lane) LaneSums(ctx, rows, lane_sums);
    if (collision32)
      CollisionSums32(ctx, candidates, rows, params_.collision_sharpness, skip_beyond, collision);
  }
  if (use_collision && !float32 && K > 0)
    CollisionSums64(ctx, candidates, params_.collision_sharpness, skip_beyond, collision);
  for (std::size_t k = 0; k < K; ++k) {
    const std::span<const State> e = candidates.subspan(k * H, H);
    const double lane = use_lane ? lane_sums[k] / H : 0.0;
    double progress = 0.0, control = 0.0;
    ProgressAndControl(ctx, e, &progress, &control);
    rewards[k] = -(params_.w_collision * (collision[k] / H) + params_.w_lane * lane +
                   params_.w_control * control) +
                 params_.w_progress * progress;
  }
}

}  // namespace hindsight
