// Open-loop evaluation of any predictor (cv, idm, learned, TorchScript) on a
// Dataset, through the Predictor interface: each sample's snapshot with the
// ego's logged future as the single conditioning plan (torch-free).
#pragma once

#include <cstddef>
#include <functional>

#include "driving/prediction/predictor.h"
#include "learned/predictor/dataset.h"
#include "metrics/displacement.h"

namespace hindsight::learned {

/// Mean displacement errors over every (sample, human) with an observed
/// future row (FDE at its last observed row; ComputeDisplacement), metres:
/// the most likely mode and the minimum over all K modes.
struct OpenLoopErrors {
  DisplacementErrors mean;  ///< ade_m, fde_m (most likely), min_ade_m, min_fde_m (min of K)
  std::size_t humans = 0;   ///< (sample, human) pairs averaged
  std::size_t samples = 0;
  int max_modes = 0;                ///< the largest K the predictor returned
  double seconds_per_sample = 0.0;  ///< prediction time (wall, summed over workers)
};

/// Evaluates the predictors made by `factory` (one per worker; `threads`, 0
/// = all cores) on every sample of `data`. Deterministic for any thread count
/// up to floating-point summation order (sums are taken per sample, in
/// sample order). `progress(done, total)` after each sample when set. Throws
/// what the predictor throws.
OpenLoopErrors EvaluateOpenLoop(const PredictorFactory& factory, const Dataset& data,
                                int threads = 0,
                                const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace hindsight::learned
