// Training samples for the learned predictor from any store (torch-free):
// at every sample step of a scene, the snapshot a predictor would have seen
// (every human's history, the map), the ego's actual future (the
// conditioning) and each human's actual future (the target). The same builder
// reads `source` stores (training) and deployment stores (fine-tuning,
// evaluation), so every consumer sees the same samples.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "driving/log/deployment.h"
#include "driving/log/scene_source.h"
#include "driving/map/lane_geometry.h"
#include "driving/prediction/predictor.h"

namespace hindsight::learned {

/// Which samples a scene gives. Defaults: docs/method.md §2's replanning rate,
/// history and horizon.
struct DatasetOptions {
  double sample_period_s = 0.5;    ///< time between sample steps (a multiple of the log's dt_s)
  double history_s = 1.0;          ///< history given (s; the featurizer uses the last 1 s)
  double horizon_s = 3.0;          ///< future predicted (s): H = horizon_s / dt_s steps
  double context_radius_m = 80.0;  ///< humans farther than this from the ego are left out
  int max_humans = 24;             ///< the nearest this many humans within the radius
  /// Empty when valid, else "sample_period_s = 0: must be > 0".
  std::string Validate() const;
};

/// One training sample.
struct Sample {
  std::string scene;  ///< the scene id
  std::int64_t step = 0;
  std::shared_ptr<const LaneNetwork> lanes;  ///< keeps snapshot.lanes alive
  SceneSnapshot snapshot;                    ///< humans: observed at `step`, nearest first
  EgoPlans ego_future;                       ///< one plan: the ego's logged rows step+1 .. step+H
  /// [A][H] world positions of each human at step+1 .. step+H, and whether
  /// that row was observed (unobserved rows carry no loss).
  std::vector<std::vector<Point2>> futures;
  std::vector<std::vector<std::uint8_t>> future_observed;
};

/// The samples of one log: every sample step t (t = 0, period, 2 period, ...)
/// with the ego observed over t .. t + H and at least one human observed at
/// t. Throws InvalidInput (naming the scene) when the options do not fit the
/// log (sample_period_s or horizon_s not a whole multiple of dt_s).
std::vector<Sample> BuildSamples(const Deployment& log, const DatasetOptions& options);

/// Samples of many scenes, with a scene-level train/validation split.
struct Dataset {
  std::vector<Sample> samples;
  std::vector<std::string> scenes;  ///< the scenes the samples came from, in source order
  std::size_t num_humans() const;   ///< Σ over samples of the humans in them
};

/// Whether scene `id` is in the validation split: a stable hash (FNV-1a of
/// the id, mixed with `seed`) below `fraction` of its range. The same id is
/// in the same split in every store, so a scene never moves between splits.
bool InValidationSplit(const std::string& id, double fraction, std::uint64_t seed = 0);

/// The scene-level split of `data`: (train, validation) by
/// InValidationSplit(scene, fraction, seed); samples keep their order.
std::pair<Dataset, Dataset> SplitByScene(Dataset data, double fraction, std::uint64_t seed = 0);

/// Which scenes of a source to read.
struct SceneFilter {
  enum class Split { kAll, kTrain, kValidation } split = Split::kAll;
  double val_fraction = 0.1;  ///< in [0, 1]
  std::uint64_t split_seed = 0;
  std::vector<std::string> scenes;  ///< when non-empty: only these ids (each must exist)
};

/// Reads the scenes of `source` that pass `filter` (in parallel, `threads`
/// workers, 0 = all cores) into one Dataset, samples in scene order then
/// step order (the same for any thread count). `progress(done, total)` is
/// called after each scene when set. Throws InvalidInput when filter.scenes
/// names a scene the source lacks, or as BuildSamples.
Dataset LoadDataset(SceneSource& source, const SceneFilter& filter, const DatasetOptions& options,
                    int threads = 0,
                    const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace hindsight::learned
