#include "generative/sampler.h"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "core/error.h"

namespace hindsight {

const ActionDim& JointActionSamples::dim(int d) const {
  HINDSIGHT_CHECK(d >= 0 && d < dims());
  return d < num_robot_dims() ? robot_dims[d] : human_dims[d - num_robot_dims()];
}

double JointActionSamples::at(int s, int t, int d) const {
  HINDSIGHT_CHECK(s >= 0 && s < num_samples && t >= 0 && t < horizon && d >= 0 && d < dims());
  return values[(static_cast<size_t>(s) * horizon + t) * dims() + d];
}

std::span<const double> JointActionSamples::row(int s, int t) const {
  HINDSIGHT_CHECK(s >= 0 && s < num_samples && t >= 0 && t < horizon);
  const size_t d = static_cast<size_t>(dims());
  return std::span<const double>(values).subspan((static_cast<size_t>(s) * horizon + t) * d, d);
}

std::string JointActionSamples::Validate() const {
  if (num_samples < 1) return fmt::format("num_samples = {}: must be >= 1", num_samples);
  if (horizon < 1) return fmt::format("horizon = {}: must be >= 1", horizon);
  if (robot_dims.empty()) return "robot_dims is empty: need at least one robot dimension";
  std::set<std::string> names;
  for (int d = 0; d < dims(); ++d) {
    const bool robot = d < num_robot_dims();
    const int i = robot ? d : d - num_robot_dims();
    const std::string& name = dim(d).name;
    if (name.empty()) return fmt::format("{}_dims[{}].name is empty", robot ? "robot" : "human", i);
    if (!names.insert(name).second) {
      return fmt::format("{}_dims[{}].name = '{}': duplicate dimension name",
                         robot ? "robot" : "human", i, name);
    }
  }
  const size_t expected = static_cast<size_t>(num_samples) * horizon * dims();
  if (values.size() != expected) {
    return fmt::format(
        "values.size() = {}: expected num_samples * horizon * dims = {} * {} * {} = {}",
        values.size(), num_samples, horizon, dims(), expected);
  }
  for (int s = 0; s < num_samples; ++s) {
    for (int t = 0; t < horizon; ++t) {
      for (int d = 0; d < dims(); ++d) {
        const double v = at(s, t, d);
        if (!std::isfinite(v)) {
          return fmt::format("values[s={}, t={}, d={} '{}'] = {}: must be finite", s, t, d,
                             dim(d).name, v);
        }
      }
    }
  }
  return "";
}

double ActionTrajectory::at(int t, int d) const {
  HINDSIGHT_CHECK(t >= 0 && t < horizon && d >= 0 && d < dims);
  return values[static_cast<size_t>(t) * dims + d];
}

std::span<const double> ActionTrajectory::step(int t) const {
  HINDSIGHT_CHECK(t >= 0 && t < horizon);
  return std::span<const double>(values).subspan(static_cast<size_t>(t) * dims,
                                                 static_cast<size_t>(dims));
}

std::string ActionTrajectory::Validate(std::string_view field, int expected_horizon,
                                       int expected_dims) const {
  if (horizon != expected_horizon) {
    return fmt::format("{}.horizon = {}: expected {}", field, horizon, expected_horizon);
  }
  if (dims != expected_dims) {
    return fmt::format("{}.dims = {}: expected {}", field, dims, expected_dims);
  }
  const size_t expected = static_cast<size_t>(std::max(horizon, 0)) * std::max(dims, 0);
  if (values.size() != expected) {
    return fmt::format("{}.values.size() = {}: expected horizon * dims = {} * {} = {}", field,
                       values.size(), horizon, dims, expected);
  }
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return fmt::format("{}.values[t={}, d={}] = {}: must be finite", field, i / dims, i % dims,
                         values[i]);
    }
  }
  return "";
}

SamplerContext& SamplerContext::Set(std::string_view name, double value) {
  for (auto& [n, v] : values) {
    if (n == name) {
      v = value;
      return *this;
    }
  }
  values.emplace_back(std::string(name), value);
  return *this;
}

std::optional<double> SamplerContext::Find(std::string_view name) const {
  for (const auto& [n, v] : values) {
    if (n == name) return v;
  }
  return std::nullopt;
}

double SamplerContext::Get(std::string_view name) const {
  if (const auto v = Find(name)) return *v;
  std::string present;
  for (const auto& [n, v] : values) present += (present.empty() ? "" : ", ") + n;
  ThrowInvalid("SamplerContext: no value '{}' (has: {})", name,
               present.empty() ? "nothing" : present);
}

std::string SamplerContext::Validate() const {
  std::set<std::string_view> names;
  for (size_t i = 0; i < values.size(); ++i) {
    const auto& [n, v] = values[i];
    if (n.empty()) return fmt::format("values[{}].name is empty", i);
    if (!names.insert(n).second) return fmt::format("values[{}].name = '{}': duplicate", i, n);
    if (!std::isfinite(v)) return fmt::format("values[{}] '{}' = {}: must be finite", i, n, v);
  }
  return "";
}

namespace {

bool SameDims(const std::vector<ActionDim>& a, const std::vector<ActionDim>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].name != b[i].name || a[i].is_angle != b[i].is_angle) return false;
  }
  return true;
}

std::string DimNames(const std::vector<ActionDim>& dims) {
  std::string out = "[";
  for (size_t i = 0; i < dims.size(); ++i) {
    out += (i ? ", " : "") + dims[i].name + (dims[i].is_angle ? " (angle)" : "");
  }
  return out + "]";
}

void CheckSamples(const JointActionSamples& samples, std::string_view who) {
  if (const std::string e = samples.Validate(); !e.empty()) ThrowInvalid("{}: {}", who, e);
}

}  // namespace

JointActionSamples JointSampler::Sample(const SamplerContext& context, int num_samples,
                                        Rng& rng) const {
  const std::string who = fmt::format("sampler '{}'", name());
  if (num_samples < 1) ThrowInvalid("{}: num_samples = {}: must be >= 1", who, num_samples);
  if (const std::string e = context.Validate(); !e.empty()) {
    ThrowInvalid("{}: SamplerContext.{}", who, e);
  }
  JointActionSamples out = DoSample(context, num_samples, rng);
  if (out.num_samples != num_samples) {
    ThrowInvalid("{} returned num_samples = {}: expected {}", who, out.num_samples, num_samples);
  }
  if (out.horizon != horizon()) {
    ThrowInvalid("{} returned horizon = {}: expected horizon() = {}", who, out.horizon, horizon());
  }
  if (!SameDims(out.robot_dims, robot_dims())) {
    ThrowInvalid("{} returned robot_dims = {}: expected robot_dims() = {}", who,
                 DimNames(out.robot_dims), DimNames(robot_dims()));
  }
  if (!SameDims(out.human_dims, human_dims())) {
    ThrowInvalid("{} returned human_dims = {}: expected human_dims() = {}", who,
                 DimNames(out.human_dims), DimNames(human_dims()));
  }
  CheckSamples(out, who + " returned samples with");
  return out;
}

std::vector<ActionTrajectory> RobotTrajectories(const JointActionSamples& samples) {
  CheckSamples(samples, "RobotTrajectories: JointActionSamples");
  const int dr = samples.num_robot_dims();
  std::vector<ActionTrajectory> out(samples.num_samples);
  for (int s = 0; s < samples.num_samples; ++s) {
    ActionTrajectory& a = out[s];
    a.horizon = samples.horizon;
    a.dims = dr;
    a.values.reserve(static_cast<size_t>(samples.horizon) * dr);
    for (int t = 0; t < samples.horizon; ++t) {
      const auto r = samples.row(s, t);
      a.values.insert(a.values.end(), r.begin(), r.begin() + dr);
    }
  }
  return out;
}

ActionTrajectory MeanRobotTrajectory(const JointActionSamples& samples) {
  CheckSamples(samples, "MeanRobotTrajectory: JointActionSamples");
  const int dr = samples.num_robot_dims();
  ActionTrajectory a{samples.horizon, dr, std::vector<double>(samples.horizon * dr, 0.0)};
  for (int t = 0; t < samples.horizon; ++t) {
    for (int d = 0; d < dr; ++d) {
      double sum = 0.0, sum_sin = 0.0, sum_cos = 0.0;
      for (int s = 0; s < samples.num_samples; ++s) {
        const double v = samples.at(s, t, d);
        sum += v;
        sum_sin += std::sin(v);
        sum_cos += std::cos(v);
      }
      a.values[t * dr + d] = samples.robot_dims[d].is_angle
                                 ? std::atan2(sum_sin, sum_cos)
                                 : sum / static_cast<double>(samples.num_samples);
    }
  }
  return a;
}

std::vector<ActionTrajectory> ConstantActionGrid(
    const std::vector<std::vector<double>>& values_per_dim, int horizon) {
  if (horizon < 1) ThrowInvalid("ConstantActionGrid: horizon = {}: must be >= 1", horizon);
  if (values_per_dim.empty()) ThrowInvalid("ConstantActionGrid: values_per_dim is empty");
  double count = 1.0;
  for (size_t d = 0; d < values_per_dim.size(); ++d) {
    if (values_per_dim[d].empty()) {
      ThrowInvalid("ConstantActionGrid: values_per_dim[{}] is empty", d);
    }
    for (size_t i = 0; i < values_per_dim[d].size(); ++i) {
      if (!std::isfinite(values_per_dim[d][i])) {
        ThrowInvalid("ConstantActionGrid: values_per_dim[{}][{}] = {}: must be finite", d, i,
                     values_per_dim[d][i]);
      }
    }
    count *= static_cast<double>(values_per_dim[d].size());
  }
  if (count > 1e6) {
    ThrowInvalid("ConstantActionGrid: {} trajectories: at most 1e6", count);
  }
  const int dims = static_cast<int>(values_per_dim.size());
  std::vector<ActionTrajectory> out;
  out.reserve(static_cast<size_t>(count));
  std::vector<size_t> index(dims, 0);
  while (true) {
    ActionTrajectory a{horizon, dims, {}};
    a.values.reserve(static_cast<size_t>(horizon) * dims);
    for (int t = 0; t < horizon; ++t) {
      for (int d = 0; d < dims; ++d) a.values.push_back(values_per_dim[d][index[d]]);
    }
    out.push_back(std::move(a));
    int d = dims - 1;
    while (d >= 0 && ++index[d] == values_per_dim[d].size()) index[d--] = 0;
    if (d < 0) break;
  }
  return out;
}

}  // namespace hindsight
