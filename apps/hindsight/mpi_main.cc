// hindsight-mpi: the hindsight command line over MPI ranks
// (`mpirun -np N hindsight score ...` starts it through hindsight). score and
// simulate split their scenes over the ranks and rank 0 writes every output;
// docs/cli.md, "Across machines".
#include <cstdio>
#include <memory>

#include "apps/hindsight/cli.h"
#include "apps/hindsight/run.h"
#include "core/error.h"
#include "distributed/mpi_communicator.h"

int main(int argc, char** argv) {
  std::unique_ptr<hindsight::MpiCommunicator> world;
  try {
    world = std::make_unique<hindsight::MpiCommunicator>(&argc, &argv);
  } catch (const hindsight::Error& e) {
    std::fprintf(stderr, "hindsight: error: %s\n", e.what());
    return hindsight::cli::kUsageError;
  }
  const int code = hindsight::cli::Run(argc, argv, *world);
  // A rank that failed ends them all: the others may be waiting for it.
  if (code != hindsight::cli::kOk && world->size() > 1) world->Abort(code);
  return code;
}
