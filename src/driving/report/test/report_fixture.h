// Test inputs of the dataset report: a fresh temporary folder, the built-in
// example dataset in a store, scored into a score table file, and the
// case-study fixture (test/data/casestudy/tables.json). Header-only, shared by
// the unit tests and the browser check.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "driving/example/example_dataset.h"
#include "driving/io/scene_sources.h"
#include "driving/io/score_files.h"
#include "driving/io/store.h"
#include "driving/scoring/scorer.h"

namespace hindsight::testing {

/// A new empty folder under the system's temporary folder, named for the
/// running test and the process.
inline std::filesystem::path FreshTempDir(const std::string& tag) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = std::string("hindsight-report-") + tag + "-" +
                           (info ? std::string(info->name()) : std::string("x")) + "-" +
                           std::to_string(::getpid());
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The case-study fixture's folder.
inline std::filesystem::path CaseStudyFixtureDir() {
  return std::filesystem::path(HINDSIGHT_SOURCE_DIR) / "src/driving/report/test/data/casestudy";
}

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// `scenes` example scenes in dir/demo.db, scored (default metrics, one
/// thread) into dir/scores.csv.
struct ScoredExample {
  std::filesystem::path store;
  std::filesystem::path scores;
  ScoreTable table;
};

inline ScoredExample MakeScoredExample(const std::filesystem::path& dir, int scenes) {
  ScoredExample out{dir / "demo.db", dir / "scores.csv", {}};
  {
    auto store = DeploymentStore::Open(out.store, DeploymentStore::Mode::kCreate);
    ExampleOptions o;
    o.scenes = scenes;
    for (int i = 0; i < scenes; ++i) store.Put(MakeExampleScene(o, i));
  }
  auto source = OpenSceneSource({out.store.string()});
  ScoreOptions options;
  options.threads = 1;
  ScoreScenes(*source, options, &out.table, nullptr, nullptr);
  out.table.params.source = out.store.string();
  WriteScoreTable(out.table, out.scores);
  return out;
}

}  // namespace hindsight::testing
