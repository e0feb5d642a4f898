// The kill -9 harness (issue 14 item 3, "interruption loses nothing"): each
// long command is killed with SIGKILL at seeded random moments and rerun, the
// same command line, until it completes; what it leaves must then be
// byte-identical to an uninterrupted run, with no temporary or half-written
// file beside it.
//
// Per command: one uninterrupted run gives the reference outputs and its
// wall time T; then runs are killed after delays drawn uniformly from
// [5 ms, T] (std::mt19937_64, a fixed seed per command) until there were
// kKills kills. A run that ends before its kill ends a chain of resumes: the
// outputs are compared with the reference and removed, and the next run
// starts from nothing. After the last kill the command is rerun to the end
// and compared once more. Outputs are compared as bytes, except stores,
// which are compared through their export (the SQLite page layout of a store
// filled in another order may legitimately differ), and the case study's
// stage table (the wall time of the run that wrote it, WithoutStageTimes);
// the folder must hold exactly the reference's files (no `*.tmp.<pid>`,
// `-journal`, `.partial.pt`). At least one kill must have found something
// written already (else nothing was resumed). The tiny configurations run in
// about 1 to 2 s; the trainings have many short epochs, so that most kills
// land in training rather than in loading LibTorch.
//
// HINDSIGHT_KILL_SEED and HINDSIGHT_KILL_COUNT (environment) replace the
// seeds and the number of kills, to look at more moments by hand. Skipped
// under AddressSanitizer, whose timing moves every moment; the LibTorch
// commands are skipped in a build without the plugin.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "apps/hindsight/test/cli_harness.h"

#if defined(__SANITIZE_ADDRESS__)
#define HINDSIGHT_KILL_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HINDSIGHT_KILL_TEST_ASAN 1
#endif
#endif

// Skips a test of a LibTorch command in a build without the plugin.
#ifdef HINDSIGHT_WITH_TORCH
#define HINDSIGHT_SKIP_WITHOUT_TORCH()
#else
#define HINDSIGHT_SKIP_WITHOUT_TORCH() \
  GTEST_SKIP() << "built without LibTorch (HINDSIGHT_WITH_TORCH off): no plugin to train with"
#endif

namespace hindsight {
namespace {

namespace fs = std::filesystem;
using namespace cli_harness;
using Clock = std::chrono::steady_clock;

constexpr int kKills = 10;             // kills per command (at least)
constexpr double kMinDelay_s = 0.005;  // the earliest kill after the start

// A model small enough to train in a test.
const std::vector<std::string> kTinyModel = {"--d-model", "16", "--hidden", "32",
                                             "--layers",  "1",  "--modes",  "3"};

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// An environment override of a positive number, or `fallback`.
std::uint64_t FromEnvironment(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  return std::strtoull(v, nullptr, 10);
}

// The case study's tables.json and tables.md end with the stages of the run
// that wrote them (wall time, jobs run and reused): a record of that run, not
// a result (two uninterrupted runs differ in it too; case_study_test compares
// without it as well). Everything else is compared byte for byte.
std::string WithoutStageTimes(const std::string& rel, std::string bytes) {
  const std::string name = fs::path(rel).filename().string();
  if (name == "tables.json") {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(bytes, nullptr, false);
    EXPECT_TRUE(j.is_object() && j.contains("stages")) << rel << ": no stages";
    if (!j.is_object()) return bytes;
    j.erase("stages");
    return j.dump(1) + "\n";  // as the study writes it
  }
  if (name == "tables.md") {
    const std::string header = "\n## Stages\n\n";
    const std::size_t table = bytes.find(header);
    EXPECT_NE(table, std::string::npos) << rel << ": no stage table";
    if (table == std::string::npos) return bytes;
    const std::size_t end = bytes.find("\n\n", table + header.size());
    bytes.erase(table + header.size(),
                end == std::string::npos ? end : end - table - header.size());
  }
  return bytes;
}

// How one run that may be killed ended.
struct Attempt {
  bool killed = false;  // SIGKILLed by the harness while it ran
  int exit_code = -1;   // when it ended by itself: its exit status (128 + signal if signalled)
  double seconds = 0.0;
};

// Runs `hindsight args...` in `dir` (stdin and stdout /dev/null, stderr to
// `err_path`) and kills it with SIGKILL after `kill_after_s` seconds, or as
// soon as `kill_now` (when given) returns true, unless it ended before.
Attempt RunKillingAfter(const fs::path& dir, const std::vector<std::string>& args,
                        double kill_after_s, const fs::path& err_path,
                        const std::function<bool()>& kill_now = {}) {
  // Everything the child needs is built before the fork.
  std::vector<std::string> words = {HINDSIGHT_CLI};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const std::string cwd = dir.string(), err = err_path.string();

  const auto start = Clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ADD_FAILURE() << "fork failed";
    return {};
  }
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open("/dev/null", O_WRONLY);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || e < 0 || ::chdir(cwd.c_str()) != 0) ::_exit(126);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(e, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  Attempt a;
  int status = 0;
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(kill_after_s));
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (Clock::now() >= deadline || (kill_now && kill_now())) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      // It may have ended on its own just before: then it was not killed.
      a.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  a.seconds = Seconds(start);
  if (WIFEXITED(status)) a.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) a.exit_code = 128 + WTERMSIG(status);
  return a;
}

// What a command left, as compared: file path (relative to the output
// folder) -> its bytes, or for a store its export.
using Outputs = std::map<std::string, std::string>;

// How a command is run and what it writes.
struct KilledCommand {
  std::vector<std::string> args;  // run in the test's folder, writing under out/
  std::string store_export;       // "export" (driving stores) or "socialnav export"
  std::uint64_t seed = 0;         // of the kill moments
};

class KillResumeTest : public CliFixture {
 protected:
  // The inputs, each made on first use (ctest runs every test in its own
  // process): "src.db", a source store (4 scenes of 4 s, no replans:
  // training data); "dep.jsonl", the export of a deployment store of 6 scenes
  // (import's input); "base.pt", a tiny model trained 2 epochs on src.db.
  static std::string Input(const std::string& name) {
    if (inputs_ == nullptr) {
      inputs_ = new fs::path(fs::temp_directory_path() /
                             ("hindsight_kill_resume_test-" + std::to_string(getpid())));
      fs::remove_all(*inputs_);
      fs::create_directories(*inputs_);
    }
    const fs::path path = *inputs_ / name;
    auto run = [](const std::vector<std::string>& args) {
      const RunResult r = RunIn(*inputs_, args);
      EXPECT_EQ(r.exit_code, kOk) << "making an input: " << r.err;
    };
    if (fs::exists(path)) return path.string();
    if (name == "src.db") {
      run({"simulate", "--behavior", "source", "--predictor", "cv", "--scenes", "4", "--duration",
           "4", "--quiet", "--no-replans", "--out", "src.db"});
    } else if (name == "dep.jsonl") {
      run({"simulate", "--scenes", "6", "--duration", "4", "--quiet", "--out", "dep.db"});
      run({"export", "dep.db", "--out", "dep.jsonl"});
    } else if (name == "base.pt") {
      std::vector<std::string> train = {
          "train-predictor", "--data", Input("src.db"), "--epochs", "2",
          "--val-fraction",  "0.3",    "--out",         "base.pt"};
      train.insert(train.end(), kTinyModel.begin(), kTinyModel.end());
      run(train);
    } else {
      ADD_FAILURE() << "no input " << name;
    }
    return path.string();
  }
  static void TearDownTestSuite() {
    if (inputs_ == nullptr) return;
    std::error_code ignored;
    fs::remove_all(*inputs_, ignored);
    delete inputs_;
    inputs_ = nullptr;
  }

  void SetUp() override {
#ifdef HINDSIGHT_KILL_TEST_ASAN
    GTEST_SKIP() << "kill -9 harness skipped under AddressSanitizer: its timing moves every "
                    "kill moment (run it in a build without sanitizers)";
#endif
    CliFixture::SetUp();
    fs::create_directories(Path("out"));
    fs::create_directories(Path("dumps"));
  }

  // Everything under out/, a store by its export.
  Outputs Snapshot(const KilledCommand& c) {
    Outputs o;
    const fs::path out = Path("out");
    for (const auto& e : fs::recursive_directory_iterator(out)) {
      if (e.is_directory()) continue;
      const std::string rel = fs::relative(e.path(), out).string();
      const std::string name = e.path().filename().string();
      EXPECT_TRUE(e.is_regular_file()) << rel << " is not a regular file";
      EXPECT_EQ(name.find(".tmp"), std::string::npos) << "a temporary file was left: " << rel;
      EXPECT_EQ(name.find("-journal"), std::string::npos) << "a store journal was left: " << rel;
      EXPECT_EQ(name.find(".partial"), std::string::npos) << "a half-done output was left: " << rel;
      if (e.path().extension() == ".db") {
        std::vector<std::string> args;
        if (c.store_export == "socialnav export") args.push_back("socialnav");
        const fs::path dump = Path("dumps") / "store.jsonl";
        args.insert(args.end(), {"export", e.path().string(), "--out", dump.string()});
        const RunResult r = RunIn(Path("dumps"), args);
        EXPECT_EQ(r.exit_code, kOk) << c.store_export << " " << rel << ": " << r.err;
        o[rel + " (export)"] = ReadFile(dump);
        fs::remove(dump);
      } else {
        o[rel] = WithoutStageTimes(rel, ReadFile(e.path()));
      }
    }
    return o;
  }

  void ExpectSameOutputs(const Outputs& want, const Outputs& got, const std::string& when) {
    std::vector<std::string> want_names, got_names;
    for (const auto& [k, v] : want) want_names.push_back(k);
    for (const auto& [k, v] : got) got_names.push_back(k);
    EXPECT_EQ(got_names, want_names) << when << ": other files than an uninterrupted run";
    for (const auto& [name, bytes] : want) {
      const auto it = got.find(name);
      if (it == got.end()) continue;
      EXPECT_TRUE(it->second == bytes)
          << when << ": " << name << " differs from an uninterrupted run (" << it->second.size()
          << " bytes, the uninterrupted run's " << bytes.size() << ")";
    }
  }

  void RemoveOutputs() {
    fs::remove_all(Path("out"));
    fs::create_directories(Path("out"));
  }

  // The harness of the file comment for one command.
  void KillAndResume(const KilledCommand& c) {
    const auto harness_start = Clock::now();
    std::string line;
    for (const auto& a : c.args) line += " " + a;
    SCOPED_TRACE("hindsight" + line);

    auto t0 = Clock::now();
    RunResult r = Run(c.args);
    const double uninterrupted_s = Seconds(t0);
    ASSERT_EQ(r.exit_code, kOk) << r.err;
    const Outputs want = Snapshot(c);
    ASSERT_FALSE(want.empty()) << "the command wrote nothing under out/";
    RemoveOutputs();

    const std::uint64_t seed = FromEnvironment("HINDSIGHT_KILL_SEED", c.seed);
    const int kills_wanted = static_cast<int>(FromEnvironment("HINDSIGHT_KILL_COUNT", kKills));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> delay_s(kMinDelay_s,
                                                   std::max(kMinDelay_s, uninterrupted_s));
    const fs::path err = Path("dumps") / "stderr";
    std::string moments;  // what happened, for a failure's message
    int kills = 0, completed = 0, attempts = 0;
    int kills_after_output = 0;  // kills with something under out/ already: a resume to do
    while (kills < kills_wanted) {
      const double d = delay_s(rng);
      const Attempt a = RunKillingAfter(dir_, c.args, d, err);
      ++attempts;
      if (a.killed) {
        ++kills;
        kills_after_output += fs::is_empty(Path("out")) ? 0 : 1;
        moments += Format(" killed@%.3fs", d);
        continue;
      }
      moments += Format(" done@%.3fs", a.seconds);
      ASSERT_EQ(a.exit_code, kOk) << "a rerun after kills failed (seed " << seed << ":" << moments
                                  << "): " << ReadFile(err);
      // The chain of resumes completed: all there, identical.
      ExpectSameOutputs(want, Snapshot(c),
                        "after kills (seed " + std::to_string(seed) + ":" + moments + ")");
      if (HasFailure()) return;
      ++completed;
      moments += " |";
      RemoveOutputs();
    }
    // A command that writes its first output late in its run (finetune:
    // after ~75 % of it) may see none of the random kills land after that;
    // then one more kill, as soon as it has written a file (not a
    // temporary), so that a resume is always exercised.
    const auto wrote_something = [&] {
      std::error_code ec;
      for (const auto& e : fs::recursive_directory_iterator(Path("out"), ec))
        if (e.is_regular_file(ec) &&
            e.path().filename().string().find(".tmp.") == std::string::npos)
          return true;
      return false;
    };
    for (int tries = 0; kills_after_output == 0 && tries < 3; ++tries) {
      const Attempt a =
          RunKillingAfter(dir_, c.args, 20 * uninterrupted_s + 10, err, wrote_something);
      ++attempts;
      if (a.killed) {
        ++kills;
        kills_after_output += wrote_something() ? 1 : 0;
        moments += " killed@written";
        continue;
      }
      ASSERT_EQ(a.exit_code, kOk) << "a run failed (seed " << seed << ":" << moments
                                  << "): " << ReadFile(err);
      RemoveOutputs();  // it finished before the kill landed: try again
    }
    t0 = Clock::now();
    r = Run(c.args);
    const double last_s = Seconds(t0);
    ASSERT_EQ(r.exit_code, kOk) << "the last rerun failed (seed " << seed << ":" << moments
                                << "): " << r.err;
    ExpectSameOutputs(want, Snapshot(c),
                      "after kills (seed " + std::to_string(seed) + ":" + moments + ")");
    EXPECT_GE(kills_after_output, 1) << "no kill found anything written: nothing was resumed";
    std::printf(
        "[ kill -9  ] %s: %d kills (%d after it had written something) in %d runs (%d chains "
        "completed before the last), kill moments in [%.3f, %.3f] s, seed %llu; uninterrupted "
        "%.2f s, the last rerun %.2f s, harness %.1f s\n",
        c.args[0] == "socialnav" ? "socialnav simulate" : c.args[0].c_str(), kills,
        kills_after_output, attempts, completed, kMinDelay_s, uninterrupted_s,
        static_cast<unsigned long long>(seed), uninterrupted_s, last_s, Seconds(harness_start));
    std::fflush(stdout);
  }

  static std::string Format(const char* format, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
  }

  static fs::path* inputs_;
};
fs::path* KillResumeTest::inputs_ = nullptr;

TEST_F(KillResumeTest, SimulateResumesToTheSameStore) {
  KillAndResume(
      {{"simulate", "--scenes", "12", "--duration", "4", "--quiet", "--out", "out/deploy.db"},
       "export",
       1401});
}

TEST_F(KillResumeTest, ImportResumesToTheSameStore) {
  KillAndResume({{"import", Input("dep.jsonl"), "--store", "out/imported.db"}, "export", 1402});
}

TEST_F(KillResumeTest, SocialNavSimulateResumesToTheSameStore) {
  KillAndResume({{"socialnav", "simulate", "--planner", "socialnav-rules", "--out", "out/sn.db",
                  "--cases", "--random", "400", "--samples", "100", "--seed", "5", "--quiet"},
                 "socialnav export",
                 1403});
}

TEST_F(KillResumeTest, TrainPredictorResumesToTheSameCheckpoint) {
  HINDSIGHT_SKIP_WITHOUT_TORCH();
  std::vector<std::string> args = {
      "train-predictor", "--data", Input("src.db"), "--epochs", "30",
      "--val-fraction",  "0.3",    "--resume",      "--out",    "out/model.pt"};
  args.insert(args.end(), kTinyModel.begin(), kTinyModel.end());
  KillAndResume({args, "export", 1404});
}

TEST_F(KillResumeTest, FineTuneResumesToTheSameCheckpoint) {
  HINDSIGHT_SKIP_WITHOUT_TORCH();
  KillAndResume({{"finetune", "--model", Input("base.pt"), "--data", Input("src.db"), "--scenes",
                  "stopped_truck-0000,intersection-0001,parked_cars-0002", "--unfreeze", "decoder",
                  "--epochs", "40", "--resume", "--out", "out/ft.pt"},
                 "export",
                 1405});
}

TEST_F(KillResumeTest, CaseStudyResumesToTheSameFiles) {
  HINDSIGHT_SKIP_WITHOUT_TORCH();
  KillAndResume({{"casestudy",
                  "--model",
                  Input("base.pt"),
                  "--source-data",
                  Input("src.db"),
                  "--out",
                  "out/study",
                  "--scenes",
                  "6",
                  "--duration",
                  "4",
                  "--top",
                  "0.34",
                  "--holdout-high",
                  "1",
                  "--holdout-low",
                  "1",
                  "--set-size",
                  "2",
                  "--dose",
                  "0,1,2",
                  "--seeds",
                  "1",
                  "--epochs",
                  "2",
                  "--replicates",
                  "1",
                  "--bootstrap",
                  "100",
                  "--no-ablations"},
                 "export",
                 1406});
}

}  // namespace
}  // namespace hindsight
