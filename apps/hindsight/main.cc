// hindsight: find the prediction errors that hurt the robot.
// Parses the command line and turns every error into one line and an exit code.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>

#include "apps/hindsight/cli.h"
#include "core/error.h"
#include "genplan/register.h"
#include "learned/learned_predictor.h"
#include "socialnav/register.h"

namespace {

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
  std::_Exit(hindsight::cli::kIoError);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hindsight;
  std::set_new_handler(OutOfMemory);
  CLI::App app{
      "hindsight: finds the moments in a robot's deployment logs where a trajectory-prediction\n"
      "error changed what the robot should have done (regret, \"Not All Errors Are Made Equal\",\n"
      "CoRL 2024), and compares them with ADE/FDE and TRFD.\n"
      "Exit codes: 0 ok, 1 I/O error, 2 usage error, 3 invalid input, 70 internal error."};
  app.require_subcommand(1);
  learned::RegisterLearnedPredictors();  // "learned:<checkpoint>", "torchscript:<module>"
  socialnav::RegisterRuleSamplers();     // "socialnav-rules", "perception-rules"
  genplan::RegisterLearnedSamplers();    // "vqvae:<checkpoint>", "cvae:<checkpoint>"
  app.set_version_flag("--version", "hindsight 0.1.0");
  cli::AddExampleCommand(app);
  cli::AddImportCommand(app);
  cli::AddExportCommand(app);
  cli::AddCheckCommand(app);
  cli::AddScoreCommand(app);
  cli::AddMineCommand(app);
  cli::AddCompareCommand(app);
  cli::AddSimulateCommand(app);
  cli::AddRenderCommand(app);
  cli::AddReportCommand(app);
  cli::AddTrainPredictorCommand(app);
  cli::AddEvalPredictorCommand(app);
  cli::AddFineTuneCommand(app);
  cli::AddCaseStudyCommand(app);
  cli::AddTrainVqVaeCommand(app);
  cli::AddTrainCvaeCommand(app);
  cli::AddSocialNavCommand(app);
  cli::AddPerceptionCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "hindsight: error: %s (see hindsight --help)\n", what.c_str());
    return cli::kUsageError;
  } catch (const cli::ExitQuietly& e) {
    return e.code;
  } catch (const cli::UsageError& e) {
    std::fprintf(stderr, "hindsight: error: %s\n", e.what());
    return cli::kUsageError;
  } catch (const Unavailable& e) {  // e.g. a LibTorch command without the plugin
    std::fprintf(stderr, "hindsight: error: %s\n", e.what());
    return cli::kUsageError;
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "hindsight: error: %s\n", e.what());
    return cli::kInvalidInput;
  } catch (const IoError& e) {
    std::fprintf(stderr, "hindsight: error: %s\n", e.what());
    return cli::kIoError;
  } catch (const CLI::Error& e) {
    std::fprintf(stderr, "hindsight: error: %s\n", e.what());
    return cli::kUsageError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hindsight: internal error: %s\n", e.what());
    return cli::kInternal;
  }
  return cli::kOk;
}
