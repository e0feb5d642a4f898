// Small VQ-VAE and CVAE models trained once per test binary (on first use)
// and shared by the tests; their checkpoints live in the temporary directory
// until the binary exits.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "learned/planners/cvae.h"
#include "learned/planners/vqvae.h"
#include "perception/world.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::learned::planners::testing {

/// A path for `name` in the temporary directory, unique to this process.
inline std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("hindsight_genplan_test." + std::to_string(::getpid()) + "." + name))
      .string();
}

/// Removes the file at `path` (no error when absent).
inline void RemoveFile(const std::string& path) {
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
}

/// The VQ-VAE of the tests: 4000 demos (seed 0), hidden 64, 30 epochs of 64
/// (2 s on one core).
struct TrainedVqVae {
  std::vector<socialnav::SocialNavDemo> demos;
  VqVaeTrainOptions options;
  VqVaeTrainReport report;
  std::string path = TempPath("vqvae.pt");
  ~TrainedVqVae() { RemoveFile(path); }
};

inline VqVaeTrainOptions SmallVqVaeOptions() {
  VqVaeTrainOptions o;
  o.model.hidden = 64;
  o.loop.epochs = 30;
  o.loop.batch_size = 64;
  return o;
}

inline const TrainedVqVae& SmallVqVae() {
  static const TrainedVqVae* model = [] {
    static TrainedVqVae m;
    m.demos = socialnav::RuleBasedGenerator().Generate(4000, 0);
    m.options = SmallVqVaeOptions();
    m.report = TrainVqVae(m.demos, socialnav::SocialNavWorld(), m.options, m.path);
    return &m;
  }();
  return *model;
}

/// The CVAE of the tests: 2000 demonstrations (seed 0), hidden 32, 40 epochs
/// of 128 (0.6 s).
struct TrainedCvae {
  CvaeTrainOptions options;
  CvaeTrainReport report;
  std::string path = TempPath("cvae.pt");
  ~TrainedCvae() { RemoveFile(path); }
};

inline const TrainedCvae& SmallCvae() {
  static const TrainedCvae* model = [] {
    static TrainedCvae m;
    const perception::PerceptionWorld world;
    m.options.model.hidden = 32;
    m.options.loop.epochs = 40;
    m.options.loop.batch_size = 128;
    m.report = TrainCvae(world.Generate(2000, 0), world, m.options, m.path);
    return &m;
  }();
  return *model;
}

/// A checkpoint trained for two epochs on a few hundred demonstrations
/// (~0.1 s): a valid model for tests of a sampler's contract, not of its
/// quality. Removed when the binary exits.
struct TinyModel {
  std::string path;
  ~TinyModel() { RemoveFile(path); }
};

inline const std::string& TinyVqVaePath() {
  static const TinyModel model = [] {
    VqVaeTrainOptions o;
    o.model.hidden = 16;
    o.loop.epochs = 2;
    o.loop.batch_size = 64;
    TinyModel m{TempPath("tiny_vqvae.pt")};
    TrainVqVae(socialnav::RuleBasedGenerator().Generate(300, 0), socialnav::SocialNavWorld(), o,
               m.path);
    return m;
  }();
  return model.path;
}

inline const std::string& TinyCvaePath() {
  static const TinyModel model = [] {
    const perception::PerceptionWorld world;
    CvaeTrainOptions o;
    o.model.hidden = 16;
    o.loop.epochs = 2;
    o.loop.batch_size = 64;
    TinyModel m{TempPath("tiny_cvae.pt")};
    TrainCvae(world.Generate(300, 0), world, o, m.path);
    return m;
  }();
  return model.path;
}

}  // namespace hindsight::learned::planners::testing
