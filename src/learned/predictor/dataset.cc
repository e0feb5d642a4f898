#include "learned/predictor/dataset.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <set>

#include "core/error.h"
#include "core/parallel.h"
#include "core/types.h"

namespace hindsight::learned {
namespace {

// The track of agent `index` of `log` at `step`: rows max(0, step - history)
// .. step with their observed flags.
AgentTrack TrackOf(const Deployment& log, int index, std::int64_t step, int history_steps) {
  const Agent& agent = log.agents[index];
  AgentTrack t;
  t.agent = index;
  t.id = agent.id;
  t.type = agent.type;
  t.size = agent.size;
  for (std::int64_t r = std::max<std::int64_t>(0, step - history_steps); r <= step; ++r) {
    t.history.push_back(agent.rows[r]);
    t.observed.push_back(agent.observed[r]);
  }
  return t;
}

}  // namespace

std::string DatasetOptions::Validate() const {
  if (!(sample_period_s > 0.0 && sample_period_s <= 3600.0))
    return fmt::format("sample_period_s = {}: must be in (0, 3600]", sample_period_s);
  if (!(history_s >= 0.0 && history_s <= 3600.0))
    return fmt::format("history_s = {}: must be in [0, 3600]", history_s);
  if (!(horizon_s > 0.0 && horizon_s <= 3600.0))
    return fmt::format("horizon_s = {}: must be in (0, 3600]", horizon_s);
  if (!(context_radius_m > 0.0))
    return fmt::format("context_radius_m = {}: must be > 0", context_radius_m);
  if (max_humans < 1) return fmt::format("max_humans = {}: must be >= 1", max_humans);
  return "";
}

std::vector<Sample> BuildSamples(const Deployment& log, const DatasetOptions& options) {
  if (std::string e = options.Validate(); !e.empty()) ThrowInvalid("dataset options: {}", e);
  const int period = WholeSteps(options.sample_period_s, log.dt_s);
  const int H = WholeSteps(options.horizon_s, log.dt_s);
  if (period < 1 || H < 1)
    ThrowInvalid(
        "scene \"{}\": sample_period_s = {} and horizon_s = {} must be whole multiples "
        "of its dt_s = {}",
        log.scene, options.sample_period_s, options.horizon_s, log.dt_s);
  const int history_steps = static_cast<int>(std::llround(options.history_s / log.dt_s));
  const int ego = log.ego_index();
  const Agent& ego_agent = log.agents[ego];
  const std::int64_t rows = static_cast<std::int64_t>(ego_agent.num_rows());
  auto lanes = std::make_shared<const LaneNetwork>(log.map);

  std::vector<Sample> samples;
  for (std::int64_t t = 0; t + H < rows; t += period) {
    bool ego_ok = true;
    for (std::int64_t r = t; r <= t + H && ego_ok; ++r) ego_ok = ego_agent.observed[r] != 0;
    if (!ego_ok) continue;
    const State& ego_now = ego_agent.rows[t];
    // Humans observed now within the radius, nearest first (ties: log order).
    std::vector<std::pair<double, int>> near;
    for (int i = 0; i < static_cast<int>(log.agents.size()); ++i) {
      if (i == ego || !log.agents[i].ObservedAt(t)) continue;
      const State& s = log.agents[i].rows[t];
      const double d = std::hypot(s.x_m - ego_now.x_m, s.y_m - ego_now.y_m);
      if (d <= options.context_radius_m) near.emplace_back(d, i);
    }
    if (near.empty()) continue;
    std::stable_sort(near.begin(), near.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    if (static_cast<int>(near.size()) > options.max_humans) near.resize(options.max_humans);

    Sample& s = samples.emplace_back();
    s.scene = log.scene;
    s.step = t;
    s.lanes = lanes;
    s.snapshot.dt_s = log.dt_s;
    s.snapshot.step = t;
    s.snapshot.lanes = lanes.get();
    s.snapshot.ego = TrackOf(log, ego, t, history_steps);
    s.ego_future.num_plans = 1;
    s.ego_future.horizon = H;
    s.ego_future.states.assign(ego_agent.rows.begin() + t + 1, ego_agent.rows.begin() + t + 1 + H);
    for (const auto& [d, i] : near) {
      s.snapshot.humans.push_back(TrackOf(log, i, t, history_steps));
      auto& future = s.futures.emplace_back(H);
      auto& seen = s.future_observed.emplace_back(H, 0);
      const Agent& a = log.agents[i];
      for (int h = 0; h < H; ++h) {
        const std::int64_t r = t + 1 + h;
        if (a.ObservedAt(r)) {
          future[h] = a.rows[r].position();
          seen[h] = 1;
        }
      }
    }
  }
  return samples;
}

std::size_t Dataset::num_humans() const {
  std::size_t n = 0;
  for (const Sample& s : samples) n += s.snapshot.humans.size();
  return n;
}

bool InValidationSplit(const std::string& id, double fraction, std::uint64_t seed) {
  std::uint64_t h = 1469598103934665603ULL ^ (seed * 0x9E3779B97F4A7C15ULL);
  for (unsigned char c : id) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  h ^= h >> 33;  // finalise so that short ids spread over the whole range
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  return static_cast<double>(h >> 11) * 0x1.0p-53 < fraction;
}

std::pair<Dataset, Dataset> SplitByScene(Dataset data, double fraction, std::uint64_t seed) {
  std::pair<Dataset, Dataset> out;
  for (const std::string& id : data.scenes)
    (InValidationSplit(id, fraction, seed) ? out.second : out.first).scenes.push_back(id);
  for (Sample& s : data.samples)
    (InValidationSplit(s.scene, fraction, seed) ? out.second : out.first)
        .samples.push_back(std::move(s));
  return out;
}

Dataset LoadDataset(SceneSource& source, const SceneFilter& filter, const DatasetOptions& options,
                    int threads, const std::function<void(std::size_t, std::size_t)>& progress) {
  if (std::string e = options.Validate(); !e.empty()) ThrowInvalid("dataset options: {}", e);
  if (!(filter.val_fraction >= 0.0 && filter.val_fraction <= 1.0))
    ThrowInvalid("val_fraction = {}: must be in [0, 1]", filter.val_fraction);
  const std::set<std::string> wanted(filter.scenes.begin(), filter.scenes.end());
  const std::size_t n = source.size();
  const int workers = ResolveThreadCount(threads);
  source.SetWorkers(workers);
  std::vector<std::vector<Sample>> per_scene(n);
  std::vector<std::string> ids(n);
  std::vector<std::uint8_t> kept(n, 0);
  std::mutex mutex;
  std::size_t done = 0;
  ParallelFor(n, workers, [&](std::size_t i, int worker) {
    Deployment log = source.Load(i, worker);
    ids[i] = log.scene;
    bool keep = wanted.empty() || wanted.count(log.scene) > 0;
    if (keep && filter.split != SceneFilter::Split::kAll) {
      const bool val = InValidationSplit(log.scene, filter.val_fraction, filter.split_seed);
      keep = val == (filter.split == SceneFilter::Split::kValidation);
    }
    if (keep) {
      per_scene[i] = BuildSamples(log, options);
      kept[i] = 1;
    }
    if (progress) {
      std::lock_guard<std::mutex> lock(mutex);
      progress(++done, n);
    }
  });
  if (!wanted.empty()) {
    const std::set<std::string> have(ids.begin(), ids.end());
    for (const std::string& id : filter.scenes)
      if (have.count(id) == 0) ThrowInvalid("scene \"{}\": not in {}", id, source.name());
  }
  Dataset data;
  for (std::size_t i = 0; i < n; ++i) {
    if (!kept[i]) continue;
    data.scenes.push_back(ids[i]);
    for (Sample& s : per_scene[i]) data.samples.push_back(std::move(s));
  }
  return data;
}

}  // namespace hindsight::learned
