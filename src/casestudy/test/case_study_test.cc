// End to end on a tiny configuration: 8 scenes of 4 s, a tiny predictor, one
// epoch, one seed, two replicates. Checks that tables.json agrees with its
// own per-scene rows, that a rerun reuses everything and gives the same
// tables, and that a run killed with SIGKILL resumes to the same tables.
#include "casestudy/case_study.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/error.h"
#include "learned/predictor/test/test_data.h"
#include "learned/predictor/training.h"
#include "storage/atomic_file.h"

extern char** environ;

namespace hindsight::casestudy {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr const char* kChildDirVar = "HINDSIGHT_CASESTUDY_CHILD_DIR";
constexpr const char* kChildModelVar = "HINDSIGHT_CASESTUDY_CHILD_MODEL";

CaseStudyOptions Tiny() {
  CaseStudyOptions o;
  o.scenes = 8;
  o.duration_s = 4.0;
  o.top = 0.25;  // 2 flagged
  o.holdout_high = 1;
  o.holdout_low = 2;
  o.set_size = 2;
  o.dose = {0, 1, 2};
  o.seeds = 1;
  o.epochs = 1;
  o.lr = 1e-3;
  o.batch_size = 8;
  o.replicates = 2;
  o.bootstrap_resamples = 200;
  o.threads = 2;
  return o;
}

std::string Dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("hindsight_casestudy_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d.string();
}

const std::string& BaseModel() {
  static const std::string path = [] {
    const std::string p = learned::testing::TempPath("casestudy_base");
    learned::TrainOptions o;
    o.model = learned::testing::TinyConfig();
    o.epochs = 1;
    o.batch_size = 8;
    o.threads = 1;
    learned::TrainPredictor(learned::testing::SimulatedDataset(2), {}, o, p);
    return p;
  }();
  return path;
}

// tables.json without the wall-clock stage timings.
Json Tables(const std::string& dir) {
  Json j = Json::parse(ReadWholeFile(dir + "/tables.json"));
  j.erase("stages");
  return j;
}

double Num(const Json& v) { return v.is_null() ? NAN : v.get<double>(); }

TEST(CaseStudyTest, TablesAgreeWithTheirRowsAndRerunsReuseEverything) {
  const std::string dir = Dir("e2e");
  const CaseStudyResult r = RunCaseStudy(
      BaseModel(), dir, Tiny(),
      std::getenv("HINDSIGHT_TEST_LOG") ? stderr : nullptr);  // progress lines on request
  const Json t = Tables(dir);
  EXPECT_EQ(t["format"], "hindsight.casestudy/1");
  ASSERT_EQ(t["split"]["heldout_high"].size(), 1u);
  ASSERT_EQ(t["split"]["heldout_low"].size(), 2u);
  // 5 main methods (High flagged-only included: 1 flagged scene left in the
  // pool < set size 2) + 3 ablations + the dose mix of 1.
  EXPECT_EQ(r.jobs.size(), 9u);
  // Every model x replicate x held-out scene has a row.
  EXPECT_EQ(t["rows"].size(), 10u * 2 * 3);
  // Table 2's collision cost of each (group, method) recomputed from the rows:
  // per model the mean over scenes of the replicate mean, then the mean over seeds.
  for (const Json& row : t["table2"]) {
    std::map<std::string, std::map<std::string, std::vector<double>>> by_model_scene;
    for (const Json& s : t["rows"])
      if (s["method"] == row["method"] && s["group"] == row["group"])
        by_model_scene[s["model"]][s["scene"]].push_back(Num(s["collision_cost"]));
    ASSERT_FALSE(by_model_scene.empty()) << row.dump();
    double over_models = 0;
    for (const auto& [model, scenes] : by_model_scene) {
      double over_scenes = 0;
      for (const auto& [scene, reps] : scenes) {
        double m = 0;
        for (double v : reps) m += v;
        over_scenes += m / reps.size();
      }
      over_models += over_scenes / scenes.size();
    }
    EXPECT_NEAR(Num(row["collision_cost_mean"]), over_models / by_model_scene.size(), 1e-12)
        << row.dump();
  }
  // Open loop: base + 5 main methods, two splits each (no source data given).
  EXPECT_EQ(t["open_loop"].size(), 6u * 2);
  EXPECT_FALSE(t["table1"].empty());
  EXPECT_FALSE(t["tests"].empty());
  EXPECT_EQ(t["dose_response"].size(), 3u);
  EXPECT_TRUE(fs::exists(dir + "/tables.md"));
  // The page: the deployment's figures with the tables as a case-study section.
  ASSERT_EQ(r.report_html, dir + "/report.html");
  const std::string page = ReadWholeFile(r.report_html);
  EXPECT_NE(page.find("id=\"grm-distribution\""), std::string::npos);
  EXPECT_NE(page.find("id=\"casestudy-1\""), std::string::npos);
  EXPECT_NE(page.find("title=\"min_separation_m\""), std::string::npos);  // closed-loop columns

  // A rerun reuses every artefact and writes the same tables.
  const CaseStudyResult again = RunCaseStudy(BaseModel(), dir, Tiny(), nullptr);
  for (const StageTime& s : again.stages) {
    if (s.stage == "fine-tune" || s.stage == "re-deploy on the held-out scenes") {
      EXPECT_EQ(s.ran, 0) << s.stage;
    }
  }
  EXPECT_EQ(Tables(dir), t);

  // Other options in the same folder are refused.
  CaseStudyOptions other = Tiny();
  other.epochs = 2;
  EXPECT_THROW(RunCaseStudy(BaseModel(), dir, other, nullptr), InvalidInput);
  fs::remove_all(dir);
}

// Runs the study when started by KilledRunResumesToTheSameTables.
TEST(CaseStudyChild, DISABLED_Run) {
  const char* dir = std::getenv(kChildDirVar);
  const char* model = std::getenv(kChildModelVar);
  if (!dir || !model) GTEST_SKIP() << "runs only as the child of KilledRunResumesToTheSameTables";
  RunCaseStudy(model, dir, Tiny(), nullptr);
}

TEST(CaseStudyTest, KilledRunResumesToTheSameTables) {
  const std::string reference = Dir("reference");
  const auto start = std::chrono::steady_clock::now();
  RunCaseStudy(BaseModel(), reference, Tiny(), nullptr);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // The same study in a child process, killed part-way through.
  const std::string dir = Dir("killed");
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  const std::string filter = "--gtest_filter=CaseStudyChild.DISABLED_Run";
  const std::string disabled = "--gtest_also_run_disabled_tests";
  char* argv[] = {const_cast<char*>(exe.c_str()), const_cast<char*>(filter.c_str()),
                  const_cast<char*>(disabled.c_str()), nullptr};
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) env_strings.emplace_back(*e);
  env_strings.push_back(std::string(kChildDirVar) + "=" + dir);
  env_strings.push_back(std::string(kChildModelVar) + "=" + BaseModel());
  std::vector<char*> envp;
  for (std::string& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv, envp.data()), 0);
  // Kill it about half way (the child also loads torch, so it is no faster).
  std::this_thread::sleep_for(std::chrono::duration<double>(0.5 * seconds + 0.5));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  RunCaseStudy(BaseModel(), dir, Tiny(), nullptr);
  EXPECT_EQ(Tables(dir)["rows"], Tables(reference)["rows"]);
  EXPECT_EQ(Tables(dir)["table2"], Tables(reference)["table2"]);
  EXPECT_EQ(Tables(dir)["open_loop"], Tables(reference)["open_loop"]);
  fs::remove_all(dir);
  fs::remove_all(reference);
}

}  // namespace
}  // namespace hindsight::casestudy
