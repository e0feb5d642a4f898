#include "distributed/mpi_communicator.h"

#include <fmt/format.h>
#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>

#include "core/error.h"

namespace hindsight {
namespace {

constexpr int kTag = 7;
constexpr std::size_t kPieceBytes = std::size_t{1} << 30;  // MPI counts are int

void Check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(rc, text, &length);
  throw IoError(fmt::format("MPI {} failed: {}", what, std::string(text, length)));
}

}  // namespace

MpiCommunicator::MpiCommunicator(int* argc, char*** argv) {
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
    throw Unavailable("MPI does not start (MPI_Init_thread failed)");
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw Unavailable(
        "this MPI library cannot be called from several threads in turn "
        "(MPI_THREAD_SERIALIZED), which hindsight-mpi needs");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiCommunicator::~MpiCommunicator() { MPI_Finalize(); }

void MpiCommunicator::Send(int to, std::string_view bytes) {
  const std::uint64_t size = bytes.size();
  Check(MPI_Send(&size, 1, MPI_UINT64_T, to, kTag, MPI_COMM_WORLD), "send");
  for (std::size_t at = 0; at < bytes.size(); at += kPieceBytes) {
    const int n = static_cast<int>(std::min(kPieceBytes, bytes.size() - at));
    Check(MPI_Send(bytes.data() + at, n, MPI_BYTE, to, kTag, MPI_COMM_WORLD), "send");
  }
}

std::string MpiCommunicator::Receive(int from) {
  std::uint64_t size = 0;
  Check(MPI_Recv(&size, 1, MPI_UINT64_T, from, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "receive");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  for (std::size_t at = 0; at < bytes.size(); at += kPieceBytes) {
    const int n = static_cast<int>(std::min(kPieceBytes, bytes.size() - at));
    Check(MPI_Recv(bytes.data() + at, n, MPI_BYTE, from, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
          "receive");
  }
  return bytes;
}

std::string MpiCommunicator::Broadcast(std::string bytes) {
  std::uint64_t size = bytes.size();
  Check(MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "broadcast");
  bytes.resize(static_cast<std::size_t>(size));
  for (std::size_t at = 0; at < bytes.size(); at += kPieceBytes) {
    const int n = static_cast<int>(std::min(kPieceBytes, bytes.size() - at));
    Check(MPI_Bcast(bytes.data() + at, n, MPI_BYTE, 0, MPI_COMM_WORLD), "broadcast");
  }
  return bytes;
}

void MpiCommunicator::Abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);  // MPI_Abort does not return; this is for the compiler
}

}  // namespace hindsight
