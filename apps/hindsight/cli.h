// Shared pieces of the `hindsight` command-line tool: exit codes, opening
// inputs as scene sources, printing tables. The commands only parse arguments
// and call the library.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

#include "log/scene_source.h"

namespace hindsight::cli {

/// Exit codes of every command (documented in docs/cli.md).
enum ExitCode : int {
  kOk = 0,
  kIoError = 1,       ///< a file or store could not be opened, read or written
  kUsageError = 2,    ///< bad command line
  kInvalidInput = 3,  ///< a log, store or score table breaks a rule of its format
  kInternal = 70,     ///< a bug: please report it
};

/// Prints a table with a header row and right-aligned columns to stdout.
void PrintTable(const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows);

/// A number for a table cell: fixed with `digits` decimals, "-" for NaN.
std::string Cell(double value, int digits = 4);

void AddExampleCommand(CLI::App& app);
void AddImportCommand(CLI::App& app);
void AddExportCommand(CLI::App& app);
void AddScoreCommand(CLI::App& app);
void AddMineCommand(CLI::App& app);
void AddCompareCommand(CLI::App& app);

}  // namespace hindsight::cli
