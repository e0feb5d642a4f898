#include "reward/tpp.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "geometry/box.h"
#include "reward/simd.h"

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
  double effort = 0.0;
  const State* prev = &ctx.ego_now;
  for (int h = 0; h < H; ++h) {
    const double a = (e[h].speed_mps - prev->speed_mps) / ctx.dt_s;
    const double yaw_rate = WrapAngle(e[h].heading_rad - prev->heading_rad) / ctx.dt_s;
    effort += a * a + yaw_rate * yaw_rate;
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

// The other agents' observed boxes at each step h: boxes[start[h] ..
// start[h + 1]), centre, cos/sin of the heading and half extents, float64.
// Both collision sums read them; one scratch per thread, reused.
struct ObservedBoxes {
  struct Box {
    double x, y, c, s, hl, hw;
  };
  std::vector<Box> boxes;
  std::vector<std::size_t> start;
};

const ObservedBoxes& BoxesOf(const RewardContext& ctx) {
  thread_local ObservedBoxes out;
  out.boxes.clear();
  out.start.assign(1, 0);
  for (int h = 0; h < ctx.horizon; ++h) {
    for (const auto& o : ctx.others) {
      if (!o.observed[h]) continue;
      const State& st = o.states[h];
      out.boxes.push_back({st.x_m, st.y_m, std::cos(st.heading_rad), std::sin(st.heading_rad),
                           0.5 * o.size.length_m, 0.5 * o.size.width_m});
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
  const ObservedBoxes& boxes = BoxesOf(ctx);
  for (std::size_t k = 0; k < sums.size(); ++k) {
    const std::span<const State> e = candidates.subspan(k * H, H);
    double collision = 0.0;
    for (int h = 0; h < H; ++h) {
      const State& eh = e[h];
      bool have_trig = false;
      double ec = 0.0, es = 0.0;
      for (std::size_t i = boxes.start[h]; i < boxes.start[h + 1]; ++i) {
        const ObservedBoxes::Box& b = boxes.boxes[i];
        const double dx = b.x - eh.x_m, dy = b.y - eh.y_m;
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

// The same sums by the float32 kernel (collision_kernel.h): positions at
// step h relative to the first candidate's position at step h (subtracted in
// float64, so that float32 keeps ~1e-6 m over the ~10 m within which agents
// contribute anything, wherever the step is), headings wrapped to [-π, π].
void CollisionSums32(const RewardContext& ctx, std::span<const State> candidates, double kappa,
                     double skip_beyond, std::span<double> sums) {
  using collision_kernel::kBlock;
  const int H = ctx.horizon;
  const std::size_t K = sums.size();
  const std::size_t P = (K + kBlock - 1) / kBlock * kBlock;
  auto wrap = [](double a) {  // to [-π, π]; most headings already are
    constexpr double kTwoPi = 2.0 * std::numbers::pi;
    if (std::abs(a) <= std::numbers::pi) return static_cast<float>(a);
    return static_cast<float>(a - kTwoPi * std::nearbyint(a * (1.0 / kTwoPi)));
  };
  // One scratch per thread: a replan allocates nothing once it has warmed up.
  struct Scratch {
    std::vector<float> ex, ey, eh, bx, by, bc, bs, bhl, bhw;
    std::vector<std::int32_t> start;
    std::vector<double> sums;
  };
  thread_local Scratch s;
  s.ex.resize(P * H), s.ey.resize(P * H), s.eh.resize(P * H);
  for (int h = 0; h < H; ++h) {
    float* x = s.ex.data() + static_cast<std::size_t>(h) * P;
    float* y = s.ey.data() + static_cast<std::size_t>(h) * P;
    float* th = s.eh.data() + static_cast<std::size_t>(h) * P;
    const double ox = candidates[h].x_m, oy = candidates[h].y_m;  // the step's origin
    for (std::size_t k = 0; k < P; ++k) {
      // Padding lanes repeat the last candidate; their sums are dropped.
      const State& e = candidates[std::min(k, K - 1) * H + h];
      x[k] = static_cast<float>(e.x_m - ox);
      y[k] = static_cast<float>(e.y_m - oy);
      th[k] = wrap(e.heading_rad);
    }
  }
  const ObservedBoxes& boxes = BoxesOf(ctx);
  const std::size_t n = boxes.boxes.size();
  for (auto* v : {&s.bx, &s.by, &s.bc, &s.bs, &s.bhl, &s.bhw}) v->resize(n);
  s.start.resize(static_cast<std::size_t>(H) + 1);
  for (int h = 0; h < H; ++h) {
    const double ox = candidates[h].x_m, oy = candidates[h].y_m;
    for (std::size_t i = boxes.start[h]; i < boxes.start[h + 1]; ++i) {
      const ObservedBoxes::Box& b = boxes.boxes[i];
      s.bx[i] = static_cast<float>(b.x - ox), s.by[i] = static_cast<float>(b.y - oy);
      s.bc[i] = static_cast<float>(b.c), s.bs[i] = static_cast<float>(b.s);
      s.bhl[i] = static_cast<float>(b.hl), s.bhw[i] = static_cast<float>(b.hw);
    }
  }
  for (int h = 0; h <= H; ++h) s.start[h] = static_cast<std::int32_t>(boxes.start[h]);
  collision_kernel::Input in;
  in.padded_candidates = static_cast<int>(P);
  in.horizon = H;
  in.ego_x = s.ex.data(), in.ego_y = s.ey.data(), in.ego_heading = s.eh.data();
  in.box_start = s.start.data();
  in.box_x = s.bx.data(), in.box_y = s.by.data(), in.box_cos = s.bc.data();
  in.box_sin = s.bs.data(), in.box_hl = s.bhl.data(), in.box_hw = s.bhw.data();
  in.kappa = static_cast<float>(kappa);
  in.ego_hl = static_cast<float>(0.5 * ctx.ego_size.length_m);
  in.ego_hw = static_cast<float>(0.5 * ctx.ego_size.width_m);
  in.skip_beyond = static_cast<float>(skip_beyond);
  s.sums.resize(P);
  CollisionSums(in, s.sums.data(), ActiveSimdIsa());
  std::copy_n(s.sums.begin(), K, sums.begin());
}

}  // namespace

void TppReward::EvaluateFast(const RewardContext& ctx, std::span<const State> candidates,
                             std::span<double> rewards, bool float32) const {
  CheckShapes(ctx, candidates, rewards);
  const int H = ctx.horizon;
  const std::size_t K = rewards.size();
  const bool use_collision = params_.w_collision != 0.0 && !ctx.others.empty();
  std::vector<double> collision(K, 0.0);
  if (use_collision && K > 0) {
    const double ego_radius = std::hypot(0.5 * ctx.ego_size.length_m, 0.5 * ctx.ego_size.width_m);
    const double mass = float32 ? kSkippedMassFloat32 : kSkippedMassFloat64;
    const double skip_beyond = SkipBeyond(params_, ctx.others.size(), ego_radius, mass);
    (float32 ? CollisionSums32 : CollisionSums64)(ctx, candidates, params_.collision_sharpness,
                                                  skip_beyond, collision);
  }
  const bool use_lane = params_.w_lane != 0.0 && ctx.lanes != nullptr && !ctx.lanes->empty();
  for (std::size_t k = 0; k < K; ++k) {
    const std::span<const State> e = candidates.subspan(k * H, H);
    double lane = 0.0;
    if (use_lane) {
      for (int h = 0; h < H; ++h)
        lane += LaneExcess(ctx.lanes->Query(e[h].position()), ctx.ego_size.width_m);
      lane /= H;
    }
    double progress = 0.0, control = 0.0;
    ProgressAndControl(ctx, e, &progress, &control);
    rewards[k] = -(params_.w_collision * (collision[k] / H) + params_.w_lane * lane +
                   params_.w_control * control) +
                 params_.w_progress * progress;
  }
}

}  // namespace hindsight
