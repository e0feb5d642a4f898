// FNV-1a (64-bit), the stable hash of the social-navigation study: the samples digest
// of a log (planner.h) and the seeds of real deployments, which come from
// their ids (deployments.h) so that adding a file never changes another
// file's seeds. Internal to socialnav/study.
#pragma once

#include <cstdint>
#include <string_view>

namespace hindsight::socialnav::study::internal {

/// An FNV-1a 64 hash fed byte by byte.
class Fnv1a64 {
 public:
  /// Feeds the 8 bytes of `word`, least significant first.
  void AddWord(std::uint64_t word) {
    for (int byte = 0; byte < 8; ++byte) AddByte(static_cast<std::uint8_t>(word >> (8 * byte)));
  }
  /// Feeds the bytes of `text`.
  void AddText(std::string_view text) {
    for (const char c : text) AddByte(static_cast<std::uint8_t>(c));
  }
  std::uint64_t value() const { return h_; }

 private:
  void AddByte(std::uint8_t b) {
    h_ ^= b;
    h_ *= 0x100000001b3ULL;  // the FNV 64-bit prime
  }
  std::uint64_t h_ = 0xcbf29ce484222325ULL;  // the FNV 64-bit offset basis
};

}  // namespace hindsight::socialnav::study::internal
