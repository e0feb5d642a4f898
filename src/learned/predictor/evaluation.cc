#include "learned/predictor/evaluation.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <mutex>
#include <vector>

#include "core/parallel.h"

namespace hindsight::learned {

OpenLoopErrors EvaluateOpenLoop(const PredictorFactory& factory, const Dataset& data, int threads,
                                const std::function<void(std::size_t, std::size_t)>& progress) {
  const int workers = ResolveThreadCount(threads);
  std::vector<std::unique_ptr<Predictor>> predictors(workers);
  struct PerSample {
    DisplacementErrors sum;
    std::size_t humans = 0;
    int modes = 0;
    double seconds = 0.0;
  };
  std::vector<PerSample> per(data.samples.size());
  std::mutex mutex;
  std::size_t done = 0;
  ParallelFor(data.samples.size(), workers, [&](std::size_t i, int worker) {
    if (!predictors[worker]) predictors[worker] = factory();
    const Sample& s = data.samples[i];
    const auto t0 = std::chrono::steady_clock::now();
    const Prediction p = predictors[worker]->Predict(s.snapshot, s.ego_future);
    PerSample& r = per[i];
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.modes = p.num_modes;
    const std::size_t H = static_cast<std::size_t>(p.horizon), K = p.num_modes;
    for (int a = 0; a < p.num_humans; ++a) {
      const std::span<const Point2> modes(&p.positions[static_cast<std::size_t>(a) * K * H], K * H);
      const std::span<const double> probs(&p.probs[static_cast<std::size_t>(a) * K], K);
      const auto d = ComputeDisplacement(modes, probs, s.futures[a], s.future_observed[a],
                                         static_cast<int>(K));
      if (!d) continue;
      r.sum.ade_m += d->errors.ade_m;
      r.sum.fde_m += d->errors.fde_m;
      r.sum.min_ade_m += d->errors.min_ade_m;
      r.sum.min_fde_m += d->errors.min_fde_m;
      ++r.humans;
    }
    if (progress) {
      std::lock_guard<std::mutex> lock(mutex);
      progress(++done, data.samples.size());
    }
  });
  OpenLoopErrors out;
  double seconds = 0.0;
  for (const PerSample& r : per) {
    out.mean.ade_m += r.sum.ade_m;
    out.mean.fde_m += r.sum.fde_m;
    out.mean.min_ade_m += r.sum.min_ade_m;
    out.mean.min_fde_m += r.sum.min_fde_m;
    out.humans += r.humans;
    out.max_modes = std::max(out.max_modes, r.modes);
    seconds += r.seconds;
  }
  out.samples = data.samples.size();
  if (out.humans > 0) {
    const double n = static_cast<double>(out.humans);
    out.mean.ade_m /= n;
    out.mean.fde_m /= n;
    out.mean.min_ade_m /= n;
    out.mean.min_fde_m /= n;
  }
  if (out.samples > 0) out.seconds_per_sample = seconds / static_cast<double>(out.samples);
  return out;
}

}  // namespace hindsight::learned
