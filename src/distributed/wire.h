// The bytes ranks send each other: a little-endian writer and a bounds-checked
// reader of plain values, and one deployment log in that form (every field,
// exactly: doubles travel as their 8 bytes, so a scene decoded on rank 0 is
// bit-identical to the one simulated elsewhere). Rank-to-rank only: this is
// not a file format (stores and JSON are, docs/format.md).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "driving/log/deployment.h"

namespace hindsight {

/// Appends values to a byte string.
class WireWriter {
 public:
  void U64(std::uint64_t v);
  void I64(std::int64_t v) { U64(static_cast<std::uint64_t>(v)); }
  void F64(double v);
  void Text(std::string_view s);
  void F64s(std::span<const double> v);  ///< count, then the values
  const std::string& bytes() const { return bytes_; }
  std::string Take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads what WireWriter wrote, in the same order. Throws InvalidInput
/// "<what>: message truncated" (or "... has N bytes left over" from Finish)
/// when the bytes do not match, so a mismatch between ranks is one line.
class WireReader {
 public:
  WireReader(std::string_view bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}
  std::uint64_t U64();
  std::int64_t I64() { return static_cast<std::int64_t>(U64()); }
  double F64();
  std::string Text();
  std::vector<double> F64s();
  /// A count of items each at least `min_item_bytes` long: checked against
  /// what is left, so a corrupt count cannot allocate without bound.
  std::size_t Count(std::size_t min_item_bytes);
  /// Throws unless every byte was read.
  void Finish() const;

 private:
  void Need(std::size_t n) const;
  std::string_view bytes_;
  std::size_t at_ = 0;
  std::string what_;
};

/// Every field of `d`, in WireWriter form.
void WriteDeployment(const Deployment& d, WireWriter* out);
/// The deployment WriteDeployment wrote (not re-validated: it was valid
/// where it was written).
Deployment ReadDeployment(WireReader* in);

}  // namespace hindsight
