#include "casestudy/protocol.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/random.h"

namespace hindsight::casestudy {
namespace {

// Streams of DeriveSeed(split_seed, ·) for the per-seed random draws.
constexpr std::uint64_t kRandomStream = 100;
constexpr std::uint64_t kAllStream = 200;
constexpr std::uint64_t kDoseStream = 300;

std::string ModelName(const std::string& key, int seed) { return fmt::format("{}-s{}", key, seed); }

}  // namespace

std::string DoseMethod(int high, int total) {
  return fmt::format("High {} + Random {}", high, total - high);
}

std::string CaseStudyOptions::Validate() const {
  if (scenes < 4) return fmt::format("scenes = {}: must be >= 4", scenes);
  if (!(duration_s > 0 && std::isfinite(duration_s)))
    return fmt::format("duration_s = {}: must be finite and > 0", duration_s);
  if (!(top > 0 && top < 1)) return fmt::format("top = {}: must be in (0, 1)", top);
  if (holdout_high < -1 || holdout_high == 0)
    return fmt::format("holdout_high = {}: must be >= 1 (or -1 = scaled)", holdout_high);
  if (holdout_low < -1 || holdout_low == 0)
    return fmt::format("holdout_low = {}: must be >= 1 (or -1 = scaled)", holdout_low);
  if (set_size < 1) return fmt::format("set_size = {}: must be >= 1", set_size);
  if (all_size < 0)
    return fmt::format("all_size = {}: must be >= 0 (0 = the whole pool)", all_size);
  for (int d : dose)
    if (d < 0 || d > set_size)
      return fmt::format("dose = {}: every entry must be in [0, set_size = {}]", d, set_size);
  if (seeds < 1 || seeds > 100) return fmt::format("seeds = {}: must be in [1, 100]", seeds);
  if (epochs < 1) return fmt::format("epochs = {}: must be >= 1", epochs);
  if (!(lr > 0 && std::isfinite(lr))) return fmt::format("lr = {}: must be finite and > 0", lr);
  if (batch_size < 1) return fmt::format("batch_size = {}: must be >= 1", batch_size);
  if (unfreeze.empty()) return "unfreeze = \"\": name a parameter group or \"auto\"";
  if (replicates < 1 || replicates > 1000)
    return fmt::format("replicates = {}: must be in [1, 1000]", replicates);
  if (!(source_val_fraction > 0 && source_val_fraction < 1))
    return fmt::format("source_val_fraction = {}: must be in (0, 1)", source_val_fraction);
  if (bootstrap_resamples < 100)
    return fmt::format("bootstrap_resamples = {}: must be >= 100", bootstrap_resamples);
  if (!(tail_grm_threshold >= 0 && std::isfinite(tail_grm_threshold)))
    return fmt::format("tail_grm_threshold = {}: must be finite and >= 0", tail_grm_threshold);
  if (threads < 0) return fmt::format("threads = {}: must be >= 0", threads);
  return {};
}

HoldoutSizes CaseStudyOptions::Holdout() const {
  HoldoutSizes sizes = ScaledHoldout(scenes);
  if (holdout_high > 0) sizes.high = holdout_high;
  if (holdout_low > 0) sizes.low = holdout_low;
  return sizes;
}

std::vector<FineTuneJob> PlanJobs(const StudyInputs& in, const CaseStudyOptions& o) {
  const std::vector<std::string>& pool = in.split.pool;
  const int k = o.set_size;
  if (static_cast<std::size_t>(k) > pool.size())
    ThrowInvalid("set_size = {}: the pool has only {} scenes", k, pool.size());
  if (static_cast<std::size_t>(o.all_size) > pool.size())
    ThrowInvalid("all_size = {}: the pool has only {} scenes", o.all_size, pool.size());
  const std::vector<std::string> low = LowestK(pool, k);
  const std::vector<std::string> high = HighestK(pool, k);
  const std::vector<std::string> flagged = FlaggedInPool(pool, in.flagged);
  // The flagged-only variant differs from High only when the pool holds
  // fewer flagged scenes than a set has.
  const bool flagged_variant = !flagged.empty() && flagged.size() < static_cast<std::size_t>(k);

  std::vector<FineTuneJob> jobs;
  auto add = [&](const std::string& key, const std::string& method, const char* family, int seed,
                 std::vector<std::string> scenes, const std::string& loss = "pred", int dose = -1) {
    FineTuneJob j;
    j.model = ModelName(key, seed);
    j.method = method;
    j.family = family;
    j.seed = seed;
    j.dose = dose;
    j.loss = loss;
    j.scenes = std::move(scenes);
    jobs.push_back(std::move(j));
  };
  for (int s = 1; s <= o.seeds; ++s) {
    const auto us = static_cast<std::uint64_t>(s);
    add("low", kLow, "main", s, low);
    add("random", kRandom, "main", s,
        RandomK(pool, k, DeriveSeed(o.split_seed, kRandomStream + us)));
    add("high", kHigh, "main", s, high);
    if (flagged_variant) add("high-flagged", kHighFlagged, "main", s, flagged);
    add("all", kAll, "main", s,
        o.all_size > 0 ? RandomK(pool, o.all_size, DeriveSeed(o.split_seed, kAllStream + us))
                       : pool);
  }
  if (o.ablations) {
    if (static_cast<std::size_t>(k) > in.pool_by_worst.size())
      ThrowInvalid("set_size = {}: the WstReg ranking has only {} scenes", k,
                   in.pool_by_worst.size());
    // The WstReg set in the pool's AvgReg order, like every other set.
    const std::vector<std::string> top_worst(in.pool_by_worst.begin(),
                                             in.pool_by_worst.begin() + k);
    std::vector<std::string> wst;
    for (const std::string& id : pool)
      if (std::find(top_worst.begin(), top_worst.end(), id) != top_worst.end()) wst.push_back(id);
    add("wstreg", kWst, "ablation", 1, wst);
    add("high-div", kHighDiv, "ablation", 1, high, "pred,div");
    add("high-col-div", kHighColDiv, "ablation", 1, high, "pred,div,ec");
  }
  for (int d : o.dose) {
    if (d == 0 || d == k) continue;  // the Random and High jobs
    for (int s = 1; s <= o.seeds; ++s) {
      const auto us = static_cast<std::uint64_t>(s);
      add(fmt::format("dose{:02d}", d), DoseMethod(d, k), "dose", s,
          DoseMix(pool, d, k, DeriveSeed(o.split_seed, kDoseStream + 1000 * us + d)), "pred", d);
    }
  }
  return jobs;
}

}  // namespace hindsight::casestudy
