// Shared pieces of the `hindsight` command-line tool: exit codes, opening
// inputs as scene sources, printing tables. The commands only parse arguments
// and call the library.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "driving/log/deployment.h"
#include "driving/reward/reward.h"

namespace hindsight::cli {

/// Exit codes of every command (documented in docs/cli.md).
enum ExitCode : int {
  kOk = 0,
  kIoError = 1,       ///< a file or store could not be opened, read or written
  kUsageError = 2,    ///< bad command line
  kInvalidInput = 3,  ///< a log, store or score table breaks a rule of its format
  kInternal = 70,     ///< a bug: please report it
};

/// A bad option value (exit code 2, like any other bad command line).
/// Ends a command with `code` after it has said everything itself (e.g.
/// `check` listing one line per problem): main prints nothing more.
struct ExitQuietly {
  int code;
};

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs `parse` (which reads an option value and throws InvalidInput when it
/// is bad) and reports a bad value as a UsageError.
template <typename F>
auto ParseOption(F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const InvalidInput& e) {
    throw UsageError(e.what());
  }
}

/// Adds a command's options and names, in this one place, the options field
/// each one sets, so that an options struct's Validate() message reads in the
/// command's terms: "loop.epochs = 0: must be > 0" becomes "--epochs 0: must
/// be > 0". Keep it beside the command's arguments (it must outlive parsing).
class FlagBinder {
 public:
  FlagBinder() = default;
  explicit FlagBinder(CLI::App* cmd) : cmd_(cmd) {}

  /// cmd->add_option(flag, *value, help), recorded as setting `field` (the
  /// name Validate() uses, e.g. "loop.epochs").
  template <typename T>
  CLI::Option* Bind(const std::string& flag, T* value, const std::string& field,
                    const std::string& help) {
    Name(field, flag);
    return cmd_->add_option(flag, *value, help);
  }
  /// Records that `flag` sets `field` without adding it (an option parsed by
  /// hand, such as --bandwidth).
  void Name(const std::string& field, const std::string& flag);
  /// `why` with every recorded field written as one ("field = v" or
  /// "field[i]...", not right after a letter, digit, '_', '.' or '-') in the
  /// flag's terms: "field = v" -> "flag v", "field[i]" -> "flag[i]".
  std::string InFlagTerms(std::string why) const;
  /// Throws UsageError(prefix + InFlagTerms(why)) unless `why` is empty.
  void Check(const std::string& prefix, const std::string& why) const;

 private:
  CLI::App* cmd_ = nullptr;
  std::vector<std::pair<std::string, std::string>> fields_;  // (field, flag), longest field first
};

/// ParseOption for the value of `flag`: a bad value's message is prefixed
/// with the flag ("--bandwidth wide: must be ...").
template <typename F>
auto ParseFlag(const std::string& flag, F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const InvalidInput& e) {
    throw UsageError(flag + " " + e.what());
  }
}

/// Throws UsageError unless `path` is empty or ends in one of `extensions`.
void CheckOutputExtension(const std::string& option, const std::string& path,
                          const std::vector<std::string>& extensions);

/// Adds --exact (float64 rewards) and --reference (the slow float64
/// reference) to `cmd`, each setting `*precision`; without either the
/// rewards come from the float32 kernel.
void AddPrecisionFlags(CLI::App* cmd, RewardPrecision* precision);

/// Adds --seed to `cmd`, read into `*seed`: a decimal integer in
/// [0, 2^64 - 1], anything else (a sign, a fraction, 2^64) a usage error.
/// (CLI11 alone would wrap -1 and saturate 2^64 to 2^64 - 1 silently.)
CLI::Option* AddSeedOption(CLI::App* cmd, std::uint64_t* seed, const std::string& help);

/// The scene `id` of a store (read by id: no other scene is loaded) or of a
/// JSON / JSON Lines file (parsed and validated whole). Throws InvalidInput
/// "<command>: <input>: no scene "x"; known: "a", "b", ... (N scenes)", the
/// ids sharing the longest prefix with `id` first.
Deployment LoadScene(const std::string& command, const std::string& input, const std::string& id);

/// The index of the replan of `d` at simulation step `step`; throws
/// InvalidInput "<command>: <input>: scene "x": --step 7 is not a replan
/// step; nearest replan steps: 5, 10 (N replans, steps a..b)", or "... has no
/// replans".
std::size_t ReplanAtStep(const std::string& command, const std::string& input, const Deployment& d,
                         std::int64_t step);

/// Prints a table with a header row and right-aligned columns to stdout.
void PrintTable(const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows);

/// A number for a table cell: fixed with `digits` decimals, "-" for NaN.
std::string Cell(double value, int digits = 4);

void AddExampleCommand(CLI::App& app);
void AddImportCommand(CLI::App& app);
void AddExportCommand(CLI::App& app);
void AddCheckCommand(CLI::App& app);
void AddScoreCommand(CLI::App& app);
void AddMineCommand(CLI::App& app);
void AddMineCheckCommand(CLI::App& app);
void AddCompareCommand(CLI::App& app);
void AddSimulateCommand(CLI::App& app);
void AddRenderCommand(CLI::App& app);
void AddExplainCommand(CLI::App& app);
void AddReportCommand(CLI::App& app);
void AddTrainPredictorCommand(CLI::App& app);
void AddEvalPredictorCommand(CLI::App& app);
void AddFineTuneCommand(CLI::App& app);
void AddTrainVqVaeCommand(CLI::App& app);
void AddTrainCvaeCommand(CLI::App& app);
void AddSocialNavCommand(CLI::App& app);
void AddPerceptionCommand(CLI::App& app);
void AddCaseStudyCommand(CLI::App& app);
void AddMonitorCommand(CLI::App& app);

}  // namespace hindsight::cli
