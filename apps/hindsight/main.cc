// hindsight: find the prediction errors that hurt the robot.
// One process; started by `mpirun -np N` (N > 1) it becomes hindsight-mpi,
// the same program over MPI ranks, when this build has it.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "apps/hindsight/cli.h"
#include "apps/hindsight/run.h"
#include "distributed/communicator.h"

namespace {

// The number of ranks a launcher (OpenMPI's mpirun, MPICH's Hydra) started
// this process among, or 1 when none did.
int LauncherRanks() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name); v != nullptr) return std::max(1, std::atoi(v));
  return 1;
}

// Where hindsight-mpi is: beside this program.
std::string MpiProgram() {
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return "";
  std::string path(self, static_cast<std::size_t>(n));
  return path.substr(0, path.rfind('/') + 1) + "hindsight-mpi";
}

}  // namespace

int main(int argc, char** argv) {
  if (const int ranks = LauncherRanks(); ranks > 1) {
    const std::string mpi = MpiProgram();
    if (!mpi.empty() && ::access(mpi.c_str(), X_OK) == 0) {
      ::execv(mpi.c_str(), argv);  // returns only when it fails
      std::perror(("hindsight: error: cannot start " + mpi).c_str());
      return hindsight::cli::kIoError;
    }
    std::fprintf(stderr,
                 "hindsight: error: started by mpirun with %d ranks, but this build has no MPI "
                 "support (%s is missing; install libopenmpi-dev openmpi-bin and rebuild)\n",
                 ranks, mpi.empty() ? "hindsight-mpi" : mpi.c_str());
    return hindsight::cli::kUsageError;
  }
  hindsight::LocalCommunicator one;
  return hindsight::cli::Run(argc, argv, one);
}
