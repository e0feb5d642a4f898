#include "distributed/communicator.h"

#include <stdexcept>

namespace hindsight {

std::string Communicator::Broadcast(std::string bytes) {
  if (rank() != 0) return Receive(0);
  for (int r = 1; r < size(); ++r) Send(r, bytes);
  return bytes;
}

void LocalCommunicator::Send(int /*to*/, std::string_view /*bytes*/) {
  throw std::logic_error("LocalCommunicator::Send: a plain run has no other rank");
}

std::string LocalCommunicator::Receive(int /*from*/) {
  throw std::logic_error("LocalCommunicator::Receive: a plain run has no other rank");
}

}  // namespace hindsight
