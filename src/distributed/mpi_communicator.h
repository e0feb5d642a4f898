// The Communicator of a run under `mpirun`: MPI_COMM_WORLD. Only
// hindsight-mpi links this (and MPI); everything else sees communicator.h.
#pragma once

#include <string>
#include <string_view>

#include "distributed/communicator.h"

namespace hindsight {

class MpiCommunicator final : public Communicator {
 public:
  /// Initialises MPI (MPI_Init_thread, serialised calls from any thread).
  /// Throws Unavailable when MPI cannot start or lacks that thread level.
  MpiCommunicator(int* argc, char*** argv);
  /// MPI_Finalize.
  ~MpiCommunicator() override;
  MpiCommunicator(const MpiCommunicator&) = delete;
  MpiCommunicator& operator=(const MpiCommunicator&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  /// Messages of any size (sent as a length, then pieces of at most 1 GiB).
  void Send(int to, std::string_view bytes) override;
  std::string Receive(int from) override;
  std::string Broadcast(std::string bytes) override;
  /// Ends every rank of the run with `code` (MPI_Abort): what a rank does
  /// after an error, so that none waits for it forever.
  [[noreturn]] void Abort(int code);

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace hindsight
