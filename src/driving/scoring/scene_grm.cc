#include "driving/scoring/scene_grm.h"

#include <algorithm>
#include <numeric>

namespace hindsight {

std::vector<std::size_t> TopGrmReplans(std::span<const ReplanReplay> replay, int count) {
  std::vector<std::size_t> order(replay.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return replay[a].regret.grm > replay[b].regret.grm;
  });
  order.resize(std::min<std::size_t>(order.size(), static_cast<std::size_t>(std::max(0, count))));
  return order;
}

StepAggregate SummarizeGrm(std::span<const ReplanReplay> replay) {
  std::vector<double> grm;
  grm.reserve(replay.size());
  for (const ReplanReplay& r : replay) grm.push_back(r.regret.grm);
  return AggregateSteps(grm);
}

}  // namespace hindsight
