#include "reward/tpp.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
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
  CheckShapes(ctx, candidates, rewards);
  const int H = ctx.horizon;
  const double kappa = params_.collision_sharpness;
  const double e_hl = 0.5 * ctx.ego_size.length_m, e_hw = 0.5 * ctx.ego_size.width_m;
  const double e_radius = std::hypot(e_hl, e_hw);

  // Skipping rule. On the other box's own axes v1, v2 the gap is at least
  //   d >= max(|Δ·v1| - hl_j, |Δ·v2| - hw_j) - R_e
  // (two of the four separating-axis terms, with the ego's projected
  // half-extent bounded by its circumradius R_e). Past d_cut the kernel is
  // below ε = 1e-18 / (w_collision · M), so all skipped pairs together move a
  // reward by at most 1e-18: below the float64 resolution of any reward of
  // magnitude >= 1e-2, so in practice the fast and exact rewards are the same
  // numbers and discontinuous scores (TRFD's strict ">", the argmax) agree
  // too. The bound needs no trigonometry of the candidate.
  const std::size_t num_others = ctx.others.size();
  const bool use_collision = params_.w_collision != 0.0 && num_others > 0;
  double d_cut = std::numeric_limits<double>::infinity();
  if (use_collision && kappa > 0) {
    const double eps = 1e-18 / (std::abs(params_.w_collision) * static_cast<double>(num_others));
    d_cut = std::log(1.0 / eps) / kappa;
  }
  // Observed other boxes per step, structure of arrays: [h][i].
  struct OtherBox {
    double x, y, c, s, hl, hw;
  };
  const double skip_beyond = d_cut + e_radius;  // infinite when nothing may be skipped
  std::vector<std::size_t> start(static_cast<std::size_t>(H) + 1, 0);
  std::vector<OtherBox> boxes;
  if (use_collision) {
    boxes.reserve(num_others * H);
    for (int h = 0; h < H; ++h) {
      for (const auto& o : ctx.others) {
        if (!o.observed[h]) continue;
        const State& st = o.states[h];
        boxes.push_back({st.x_m, st.y_m, std::cos(st.heading_rad), std::sin(st.heading_rad),
                         0.5 * o.size.length_m, 0.5 * o.size.width_m});
      }
      start[h + 1] = boxes.size();
    }
  }
  const bool use_lane = params_.w_lane != 0.0 && ctx.lanes != nullptr && !ctx.lanes->empty();

  for (std::size_t k = 0; k < rewards.size(); ++k) {
    const std::span<const State> e = candidates.subspan(k * H, H);
    double collision = 0.0;
    if (use_collision) {
      for (int h = 0; h < H; ++h) {
        const State& eh = e[h];
        bool have_trig = false;
        double ec = 0.0, es = 0.0;
        for (std::size_t i = start[h]; i < start[h + 1]; ++i) {
          const OtherBox& b = boxes[i];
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
      collision /= H;
    }
    double lane = 0.0;
    if (use_lane) {
      for (int h = 0; h < H; ++h)
        lane += LaneExcess(ctx.lanes->Query(e[h].position()), ctx.ego_size.width_m);
      lane /= H;
    }
    double progress = 0.0, control = 0.0;
    ProgressAndControl(ctx, e, &progress, &control);
    rewards[k] =
        -(params_.w_collision * collision + params_.w_lane * lane + params_.w_control * control) +
        params_.w_progress * progress;
  }
}

}  // namespace hindsight
