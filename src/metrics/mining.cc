#include "metrics/mining.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>
#include <system_error>

#include "core/error.h"

namespace hindsight {
namespace {

constexpr const char* kTopRule =
    "use an integer count >= 1 (e.g. 20) or a fraction in (0, 1) (e.g. 0.2)";

}  // namespace

TopSpec TopSpec::Fraction(double f) {
  if (!(f > 0.0 && f < 1.0)) ThrowInvalid("--top: expected a fraction 0 < F < 1, got {}", f);
  TopSpec spec;
  spec.kind = Kind::kFraction;
  spec.fraction = f;
  return spec;
}

TopSpec TopSpec::Count(std::size_t n) {
  if (n < 1) ThrowInvalid("--top: expected a count N >= 1, got {}", n);
  TopSpec spec;
  spec.kind = Kind::kCount;
  spec.count = n;
  return spec;
}

TopSpec TopSpec::Parse(std::string_view text) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (text.empty()) ThrowInvalid("--top: got an empty value; {}", kTopRule);
  const bool all_digits =
      std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (all_digits) {
    std::size_t n = 0;
    const auto [ptr, ec] = std::from_chars(begin, end, n);
    if (ec != std::errc() || ptr != end) ThrowInvalid("--top: count '{}' is too large", text);
    if (n < 1) ThrowInvalid("--top: got '{}'; {}", text, kTopRule);
    return Count(n);
  }
  double f = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, f);
  if (ec != std::errc() || ptr != end) {
    ThrowInvalid("--top: '{}' is not a number; {}", text, kTopRule);
  }
  if (!(f > 0.0 && f < 1.0)) ThrowInvalid("--top: got '{}'; {}", text, kTopRule);
  return Fraction(f);
}

std::size_t TopSpec::Resolve(std::size_t num_scored) const {
  if (num_scored == 0) return 0;
  if (kind == Kind::kCount) return std::min(count, num_scored);
  const double x = fraction * static_cast<double>(num_scored);
  const double nearest = std::round(x);
  const double taken = std::abs(x - nearest) <= 1e-9 * std::max(1.0, x) ? nearest : std::ceil(x);
  const auto n = static_cast<std::size_t>(std::max(1.0, taken));
  return std::min(n, num_scored);
}

std::vector<std::size_t> MineTop(std::span<const double> scores,
                                 std::span<const std::string> scene_ids, const TopSpec& top) {
  if (scores.size() != scene_ids.size()) {
    ThrowInvalid("MineTop: expected one scene id per score, got {} scores and {} scene ids",
                 scores.size(), scene_ids.size());
  }
  std::vector<std::size_t> ranked;
  ranked.reserve(scores.size());
  for (std::size_t i = 0; i < scores.size(); ++i) {
    if (!std::isnan(scores[i])) ranked.push_back(i);
  }
  std::stable_sort(ranked.begin(), ranked.end(), [&](std::size_t a, std::size_t b) {
    if (scores[a] != scores[b]) return scores[a] > scores[b];
    return scene_ids[a] < scene_ids[b];
  });
  ranked.resize(top.Resolve(ranked.size()));
  return ranked;
}

std::vector<std::size_t> MineFlagged(std::span<const double> values) {
  std::vector<std::size_t> flagged;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i] >= 0.5) flagged.push_back(i);  // false for NaN
  }
  return flagged;
}

}  // namespace hindsight
