// The `hindsight` command line as a function, so that two programs share it:
// `hindsight` (one process) and `hindsight-mpi` (the same commands, score and
// simulate split over MPI ranks).
#pragma once

#include "distributed/communicator.h"

namespace hindsight::cli {

/// Registers every command, parses argv, runs the command and turns every
/// error into one line on stderr ("hindsight: error: ...", with the rank when
/// there are several) and an exit code (cli.h ExitCode). `ranks` is the run's
/// communicator: score and simulate spread over it; any other command
/// refuses to run on more than one rank.
int Run(int argc, char** argv, Communicator& ranks);

/// The communicator Run was given (a plain LocalCommunicator before).
Communicator& World();

}  // namespace hindsight::cli
