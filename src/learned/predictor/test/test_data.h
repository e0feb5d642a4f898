// Small simulated data for the learned module's tests: a few short
// closed-loop scenes (cv predictor, source drivers) turned into samples.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "driving/prediction/constant_velocity.h"
#include "driving/scenarios/scenarios.h"
#include "driving/sim/closed_loop.h"
#include "learned/predictor/dataset.h"
#include "learned/predictor/model_config.h"

namespace hindsight::learned::testing {

/// `scenes` scenes of 4 s (+ the 3 s tail) from the default suite.
inline Dataset SimulatedDataset(int scenes, int first_scene = 0) {
  SuiteOptions suite;
  suite.behavior = "source";
  suite.duration_s = 4.0;
  suite.scenes = first_scene + scenes;
  ConstantVelocityPredictor cv;
  Dataset data;
  for (int i = first_scene; i < first_scene + scenes; ++i) {
    const Deployment log = SimulateScenario(MakeScenario(suite, i), cv).log;
    data.scenes.push_back(log.scene);
    for (Sample& s : BuildSamples(log, DatasetOptions{})) data.samples.push_back(std::move(s));
  }
  return data;
}

/// A path for `name` in the temporary directory, unique to this process.
inline std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          (name + "." + std::to_string(::getpid()) + ".pt"))
      .string();
}

/// A model small enough to train in a test.
inline ModelConfig TinyConfig() {
  ModelConfig c;
  c.d_model = 16;
  c.heads = 2;
  c.layers = 1;
  c.hidden = 32;
  c.modes = 3;
  return c;
}

}  // namespace hindsight::learned::testing
