// The ranks of a run spread over processes (and machines): who this process
// is, and point-to-point messages of bytes between ranks. The scoring and
// simulation drivers (score_ranks.h, simulate_ranks.h) see only this
// interface; the MPI implementation (mpi_communicator.h) lives in its own
// library that only `hindsight-mpi` links, so nothing else depends on MPI.
#pragma once

#include <string>
#include <string_view>

namespace hindsight {

class Communicator {
 public:
  virtual ~Communicator() = default;
  /// This process's rank, in [0, size()). Rank 0 gathers and writes outputs.
  virtual int rank() const = 0;
  /// Number of ranks (1 for a plain run).
  virtual int size() const = 0;
  /// Sends `bytes` to rank `to` (!= rank()). May block until `to` receives
  /// them. Messages between two ranks arrive in the order they were sent.
  virtual void Send(int to, std::string_view bytes) = 0;
  /// The next message rank `from` (!= rank()) sent to this rank; blocks.
  virtual std::string Receive(int from) = 0;
  /// Rank 0's `bytes` on every rank (what the others pass is ignored). The
  /// default sends them from rank 0 to each rank in turn.
  virtual std::string Broadcast(std::string bytes);
};

/// The communicator of a plain run: rank 0 of 1. Send and Receive throw
/// std::logic_error (there is no other rank).
class LocalCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void Send(int to, std::string_view bytes) override;
  std::string Receive(int from) override;
};

}  // namespace hindsight
