// A numbered collection of scenes that can be loaded one at a time, from
// several worker threads at once: what the scorer (and later the trainer)
// streams over, so that memory stays bounded by the scenes in flight.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "driving/log/deployment.h"

namespace hindsight {

class SceneSource {
 public:
  virtual ~SceneSource() = default;
  /// Number of scenes.
  virtual std::size_t size() const = 0;
  /// What the scenes come from (a path), for messages and score tables.
  virtual std::string name() const = 0;
  /// Scene `index` in [0, size()). May be called concurrently with different
  /// `worker` values in [0, workers); calls with the same worker are
  /// sequential. Throws InvalidInput / IoError on bad content.
  virtual Deployment Load(std::size_t index, int worker) = 0;
  /// Where scene `index` comes from (its file), for messages.
  virtual std::string Origin(std::size_t index) const {
    (void)index;
    return name();
  }
  /// An estimate of each scene's scoring cost (any unit, >= 0), to share
  /// scenes out evenly over ranks; empty when the source cannot tell
  /// without loading the scenes.
  virtual std::vector<double> Costs() const { return {}; }
  /// Prepares for `workers` concurrent workers (e.g. one connection each).
  virtual void SetWorkers(int workers) { (void)workers; }
};

}  // namespace hindsight
