#include "casestudy/splits.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <unordered_set>
#include <utility>

#include "core/error.h"
#include "core/random.h"

namespace hindsight::casestudy {
namespace {

void RequireUniqueIds(const std::vector<std::string>& ids, const char* function, const char* name) {
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (!seen.insert(ids[i]).second) {
      ThrowInvalid("{}: {}[{}] = \"{}\": scene id repeats (ids must be unique)", function, name, i,
                   ids[i]);
    }
  }
}

void RequireCount(int k, std::size_t available, const char* function, const char* field,
                  const char* what) {
  if (k < 0 || static_cast<std::size_t>(k) > available) {
    ThrowInvalid("{}: {} = {}: must be in [0, {}] (the {} {})", function, field, k, available,
                 available, what);
  }
}

/// k of `positions` uniformly without replacement (partial Fisher–Yates with
/// `rng`), returned ascending. Requires k <= positions.size().
std::vector<std::size_t> Draw(std::vector<std::size_t> positions, int k, Rng& rng) {
  const std::size_t m = positions.size();
  const auto kk = static_cast<std::size_t>(k);
  HINDSIGHT_CHECK(kk <= m);
  for (std::size_t i = 0; i < kk; ++i) std::swap(positions[i], positions[i + rng.Below(m - i)]);
  positions.resize(kk);
  std::sort(positions.begin(), positions.end());
  return positions;
}

std::vector<std::size_t> Range(std::size_t begin, std::size_t end) {
  std::vector<std::size_t> r(end - begin);
  std::iota(r.begin(), r.end(), begin);
  return r;
}

std::vector<std::string> Pick(const std::vector<std::string>& ids,
                              const std::vector<std::size_t>& positions) {
  std::vector<std::string> r;
  r.reserve(positions.size());
  for (std::size_t p : positions) r.push_back(ids[p]);
  return r;
}

}  // namespace

std::vector<std::string> RankDescending(std::vector<RankedScene> scenes) {
  {
    std::vector<std::string> ids;
    ids.reserve(scenes.size());
    for (const RankedScene& s : scenes) ids.push_back(s.id);
    RequireUniqueIds(ids, "RankDescending", "scenes.id");
  }
  std::sort(scenes.begin(), scenes.end(), [](const RankedScene& x, const RankedScene& y) {
    const bool x_nan = std::isnan(x.score);
    const bool y_nan = std::isnan(y.score);
    if (x_nan != y_nan) return y_nan;
    if (!x_nan && x.score != y.score) return x.score > y.score;
    return x.id < y.id;
  });
  std::vector<std::string> ids;
  ids.reserve(scenes.size());
  for (RankedScene& s : scenes) ids.push_back(std::move(s.id));
  return ids;
}

std::string HoldoutSizes::Validate() const {
  if (high < 0) return fmt::format("high = {}: must be >= 0", high);
  if (low < 0) return fmt::format("low = {}: must be >= 0", low);
  return "";
}

HoldoutSizes ScaledHoldout(int scenes) {
  if (scenes < 0) ThrowInvalid("ScaledHoldout: scenes = {}: must be >= 0", scenes);
  const int floor = scenes >= 2 ? 1 : 0;
  HoldoutSizes s;
  s.high = std::max(floor, static_cast<int>(std::lround(3.0 * scenes / 96.0)));
  s.low = std::max(floor, static_cast<int>(std::lround(17.0 * scenes / 96.0)));
  return s;
}

Split StratifiedHoldout(const std::vector<std::string>& ranked, int flagged, HoldoutSizes sizes,
                        std::uint64_t seed) {
  constexpr const char* kFn = "StratifiedHoldout";
  if (const std::string e = sizes.Validate(); !e.empty()) ThrowInvalid("HoldoutSizes.{}", e);
  RequireCount(flagged, ranked.size(), kFn, "flagged", "ranked scenes");
  const auto f = static_cast<std::size_t>(flagged);
  const std::size_t others = ranked.size() - f;
  if (sizes.high > flagged) {
    ThrowInvalid("{}: sizes.high = {}: exceeds the {} flagged scenes", kFn, sizes.high, flagged);
  }
  if (static_cast<std::size_t>(sizes.low) > others) {
    ThrowInvalid("{}: sizes.low = {}: exceeds the {} unflagged scenes ({} ranked, {} flagged)", kFn,
                 sizes.low, others, ranked.size(), flagged);
  }
  RequireUniqueIds(ranked, kFn, "ranked");

  Rng high_rng(DeriveSeed(seed, 0));
  Rng low_rng(DeriveSeed(seed, 1));
  const std::vector<std::size_t> high = Draw(Range(0, f), sizes.high, high_rng);
  const std::vector<std::size_t> low = Draw(Range(f, ranked.size()), sizes.low, low_rng);

  std::vector<bool> held(ranked.size(), false);
  for (std::size_t p : high) held[p] = true;
  for (std::size_t p : low) held[p] = true;
  Split split;
  split.heldout_high = Pick(ranked, high);
  split.heldout_low = Pick(ranked, low);
  for (std::size_t i = 0; i < ranked.size(); ++i) {
    if (!held[i]) split.pool.push_back(ranked[i]);
  }
  return split;
}

std::vector<std::string> LowestK(const std::vector<std::string>& pool, int k) {
  RequireCount(k, pool.size(), "LowestK", "k", "pool scenes");
  RequireUniqueIds(pool, "LowestK", "pool");
  return Pick(pool, Range(pool.size() - static_cast<std::size_t>(k), pool.size()));
}

std::vector<std::string> HighestK(const std::vector<std::string>& pool, int k) {
  RequireCount(k, pool.size(), "HighestK", "k", "pool scenes");
  RequireUniqueIds(pool, "HighestK", "pool");
  return Pick(pool, Range(0, static_cast<std::size_t>(k)));
}

std::vector<std::string> RandomK(const std::vector<std::string>& pool, int k, std::uint64_t seed) {
  RequireCount(k, pool.size(), "RandomK", "k", "pool scenes");
  RequireUniqueIds(pool, "RandomK", "pool");
  return DoseMix(pool, 0, k, seed);  // the same draw with no forced scenes
}

std::vector<std::string> DoseMix(const std::vector<std::string>& pool, int high_count, int total,
                                 std::uint64_t seed) {
  constexpr const char* kFn = "DoseMix";
  RequireCount(total, pool.size(), kFn, "total", "pool scenes");
  RequireCount(high_count, static_cast<std::size_t>(total), kFn, "high_count", "scenes of total");
  RequireUniqueIds(pool, kFn, "pool");
  const auto h = static_cast<std::size_t>(high_count);
  Rng rng(seed);
  std::vector<std::size_t> positions = Range(0, h);
  for (std::size_t p : Draw(Range(h, pool.size()), total - high_count, rng)) {
    positions.push_back(p);
  }
  return Pick(pool, positions);
}

std::vector<std::string> FlaggedInPool(const std::vector<std::string>& pool,
                                       const std::vector<std::string>& flagged_ids) {
  RequireUniqueIds(pool, "FlaggedInPool", "pool");
  const std::unordered_set<std::string> flagged(flagged_ids.begin(), flagged_ids.end());
  std::vector<std::string> r;
  for (const std::string& id : pool) {
    if (flagged.contains(id)) r.push_back(id);
  }
  return r;
}

}  // namespace hindsight::casestudy
