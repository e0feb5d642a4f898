// The whole `hindsight` command line as one call, shared by the two programs
// (main.cc: hindsight; mpi_main.cc: hindsight-mpi, the same commands across
// MPI ranks): registers every command, parses, runs, and turns every error
// into one line and an exit code.
#include "apps/hindsight/run.h"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <string_view>

#include "apps/hindsight/cli.h"
#include "core/error.h"
#include "learned/planners/register.h"
#include "learned/predictor/learned_predictor.h"
#include "perception/register.h"
#include "socialnav/world/register.h"

namespace hindsight::cli {
namespace {

Communicator* world = nullptr;

// Out of memory anywhere: one line and exit 1, not an abort. (nlohmann's
// parser copies values inside noexcept code, so a std::bad_alloc there would
// terminate the process; a new-handler runs before any exception exists.)
// Outputs are atomic and stores transactional, so exiting here loses nothing
// that was committed.
void OutOfMemory() {
  static constexpr char kMessage[] =
      "hindsight: error: out of memory (an input too large for this machine's memory or its "
      "memory limit)\n";
  [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
  std::_Exit(kIoError);
}

// The subcommand argv names (its first word not starting with '-'), or "".
std::string_view SubcommandOf(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (argv[i][0] != '-') return argv[i];
  return "";
}

}  // namespace

Communicator& World() {
  static LocalCommunicator local;
  return world != nullptr ? *world : local;
}

int Run(int argc, char** argv, Communicator& ranks) {
  world = &ranks;
  std::set_new_handler(OutOfMemory);
  // Errors say which rank they come from when there are several.
  const std::string who = ranks.size() > 1 && ranks.rank() > 0
                              ? fmt::format("hindsight (rank {} of {})", ranks.rank(), ranks.size())
                              : std::string("hindsight");
  if (const std::string_view command = SubcommandOf(argc, argv);
      ranks.size() > 1 && !command.empty() && command != "score" && command != "simulate") {
    std::fprintf(stderr,
                 "%s: error: %.*s does not run across ranks (%d under mpirun): only score and "
                 "simulate do; run it without mpirun\n",
                 who.c_str(), static_cast<int>(command.size()), command.data(), ranks.size());
    return kUsageError;
  }
  CLI::App app{
      "hindsight: finds the moments in a robot's deployment logs where a trajectory-prediction\n"
      "error changed what the robot should have done (regret, \"Not All Errors Are Made Equal\",\n"
      "CoRL 2024), and compares them with ADE/FDE and TRFD.\n"
      "Exit codes: 0 ok, 1 I/O error, 2 usage error, 3 invalid input, 70 internal error."};
  app.require_subcommand(1);
  learned::RegisterLearnedPredictors();          // "learned:<checkpoint>", "torchscript:<module>"
  socialnav::RegisterRuleSamplers();             // "socialnav-rules"
  perception::RegisterRuleSamplers();            // "perception-rules"
  learned::planners::RegisterLearnedSamplers();  // "vqvae:<checkpoint>", "cvae:<checkpoint>"
  app.set_version_flag("--version", "hindsight 0.1.0");
  AddExampleCommand(app);
  AddImportCommand(app);
  AddExportCommand(app);
  AddCheckCommand(app);
  AddScoreCommand(app);
  AddMineCommand(app);
  AddMineCheckCommand(app);
  AddCompareCommand(app);
  AddSimulateCommand(app);
  AddRenderCommand(app);
  AddExplainCommand(app);
  AddReportCommand(app);
  AddTrainPredictorCommand(app);
  AddEvalPredictorCommand(app);
  AddFineTuneCommand(app);
  AddCaseStudyCommand(app);
  AddTrainVqVaeCommand(app);
  AddTrainCvaeCommand(app);
  AddSocialNavCommand(app);
  AddPerceptionCommand(app);
  AddMonitorCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "%s: error: %s (see hindsight --help)\n", who.c_str(), what.c_str());
    return kUsageError;
  } catch (const ExitQuietly& e) {
    return e.code;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    return kUsageError;
  } catch (const Unavailable& e) {  // e.g. a LibTorch command without the plugin
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    return kUsageError;
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    return kInvalidInput;
  } catch (const IoError& e) {
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    return kIoError;
  } catch (const CLI::Error& e) {
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    return kUsageError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", who.c_str(), e.what());
    return kInternal;
  }
  return kOk;
}

}  // namespace hindsight::cli
