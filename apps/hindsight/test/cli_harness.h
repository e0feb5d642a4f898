// The harness of the end-to-end tests of the `hindsight` command-line tool
// (cli_test.cc, render_cli_test.cc): run the real binary (HINDSIGHT_CLI) in
// a fresh temporary directory and read what it printed and wrote.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#ifndef HINDSIGHT_CLI
#error "HINDSIGHT_CLI (the path of the hindsight binary) must be defined"
#endif
#ifndef HINDSIGHT_SOURCE_DIR
#error "HINDSIGHT_SOURCE_DIR (the source tree) must be defined"
#endif

namespace hindsight::cli_harness {

namespace fs = std::filesystem;

/// The documented exit codes of the tool.
inline constexpr int kOk = 0, kIoError = 1, kUsageError = 2, kInvalidInput = 3;

/// What one run of the binary did.
struct RunResult {
  int exit_code = -1;  ///< the exit status, or 128 + signal when killed by a signal
  std::string out;     ///< standard output
  std::string err;     ///< standard error
};

/// The bytes of the file at `path` (a test failure, and "", when unreadable).
inline std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Writes `text` to `path`, replacing it (a fatal test failure when it cannot).
inline void WriteFile(const fs::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  ASSERT_TRUE(out.good()) << "cannot write " << path;
}

/// The lines of `text`, without their '\n'.
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// Splits on runs of blanks (the printed tables).
inline std::vector<std::string> Words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

/// Splits on each `sep` (CSV); a trailing `sep` ends with an empty field.
inline std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) fields.push_back(field);
  if (!line.empty() && line.back() == sep) fields.emplace_back();
  return fields;
}

/// A shell word: 'text' with embedded quotes escaped.
inline std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// The path of `relative` in the source tree.
inline std::string SourcePath(const std::string& relative) {
  return std::string(HINDSIGHT_SOURCE_DIR) + "/" + relative;
}

/// Runs `hindsight args...` in `dir` with stdin from /dev/null and stdout /
/// stderr redirected to files there (so stderr is never a terminal), with
/// the environment variables `env` ("NAME=value") added, and under
/// `wrapper` (a command line that runs the rest, e.g. "prlimit --as=N").
inline RunResult RunIn(const fs::path& dir, const std::vector<std::string>& args,
                       const std::vector<std::string>& env = {}, const std::string& wrapper = "") {
  const fs::path out = dir / ".stdout", err = dir / ".stderr";
  std::string command = "cd " + ShellQuote(dir.string()) + " && ";
  if (!env.empty()) command += "env";
  for (const auto& e : env) command += " " + ShellQuote(e);
  if (!wrapper.empty()) command += " " + wrapper;
  command += " " + ShellQuote(HINDSIGHT_CLI);
  for (const auto& a : args) command += " " + ShellQuote(a);
  command += " </dev/null >" + ShellQuote(out.string()) + " 2>" + ShellQuote(err.string());
  const int status = std::system(command.c_str());
  RunResult r;
  if (status != -1 && WIFEXITED(status))
    r.exit_code = WEXITSTATUS(status);
  else if (status != -1 && WIFSIGNALED(status))
    r.exit_code = 128 + WTERMSIG(status);
  r.out = ReadFile(out);
  r.err = ReadFile(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

/// The contract of every failure: exactly one line on stderr, "hindsight:
/// error: ..." containing each of `needles`, the documented `exit_code`,
/// nothing on stdout, and no crash (no "terminate called", no internal
/// error).
inline void ExpectOneLineError(const RunResult& r, int exit_code,
                               std::initializer_list<std::string_view> needles) {
  using ::testing::EndsWith;
  using ::testing::HasSubstr;
  using ::testing::Not;
  using ::testing::StartsWith;
  EXPECT_EQ(r.exit_code, exit_code) << "stderr: " << r.err;
  EXPECT_THAT(r.err, StartsWith("hindsight: error: "));
  EXPECT_THAT(r.err, EndsWith("\n"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr: " << r.err;
  for (const auto needle : needles) EXPECT_THAT(r.err, HasSubstr(std::string(needle)));
  EXPECT_THAT(r.err, Not(HasSubstr("terminate called")));
  EXPECT_THAT(r.err, Not(HasSubstr("internal error")));
  EXPECT_EQ(r.out, "") << "a failed command printed to stdout";
}

/// A fixture with a fresh temporary directory per test (removed after it)
/// in which Run runs the binary.
class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "." + info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = fs::temp_directory_path() / ("hindsight_cli_test-" + std::to_string(getpid()) + "-" +
                                        std::to_string(counter++) + "-" + name);
    fs::remove_all(dir_);
    ASSERT_TRUE(fs::create_directories(dir_)) << dir_;
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  /// `name` in the test's directory.
  fs::path Path(const std::string& name) const { return dir_ / name; }

  /// Runs `hindsight args...` in the test's directory (see RunIn).
  RunResult Run(const std::vector<std::string>& args,
                const std::vector<std::string>& env = {}) const {
    return RunIn(dir_, args, env);
  }

  /// Runs a command that must succeed (a test failure otherwise); returns
  /// its result.
  RunResult RunOk(const std::vector<std::string>& args) const {
    RunResult r = Run(args);
    std::string joined;
    for (const auto& a : args) joined += " " + a;
    EXPECT_EQ(r.exit_code, kOk) << "hindsight" << joined << "\nstderr: " << r.err;
    return r;
  }

  fs::path dir_;  ///< the test's directory
};

}  // namespace hindsight::cli_harness
