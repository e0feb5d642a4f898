#include "apps/hindsight/cli.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "core/error.h"
#include "driving/io/scene_sources.h"
#include "driving/io/store.h"
#include "driving/report/render.h"
#include "storage/id_list.h"

namespace hindsight::cli {
void PrintTable(const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c)
      width[c] = std::max(width[c], row[c].size());
  auto print_row = [&](const std::vector<std::string>& row) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c == 0)
        line += fmt::format("{:<{}}", row[c], width[c]);
      else
        line += fmt::format("  {:>{}}", row[c], width[c]);
    }
    std::fprintf(stdout, "%s\n", line.c_str());
  };
  print_row(header);
  for (const auto& row : rows) print_row(row);
}

void CheckOutputExtension(const std::string& option, const std::string& path,
                          const std::vector<std::string>& extensions) {
  if (path.empty()) return;
  for (const auto& ext : extensions)
    if (path.ends_with(ext)) return;
  throw UsageError(
      fmt::format("{} {}: must end in {}", option, path, fmt::join(extensions, " or ")));
}

void AddPrecisionFlags(CLI::App* cmd, RewardPrecision* precision) {
  auto* exact = cmd->add_flag_callback(
      "--exact", [precision] { *precision = RewardPrecision::kFloat64; },
      "Rewards in float64 (the far-agent skip moves none by more than 1e-18) instead of the\n"
      "default float32 SIMD kernel (within 1e-5 of the reference; same bits on every CPU)");
  auto* reference = cmd->add_flag_callback(
      "--reference", [precision] { *precision = RewardPrecision::kReference; },
      "Rewards by the slow float64 reference evaluation (no skipping; the oracle)");
  exact->excludes(reference);
}

CLI::Option* AddSeedOption(CLI::App* cmd, std::uint64_t* seed, const std::string& help) {
  static const CLI::Validator kSeed(
      [](std::string& text) -> std::string {
        constexpr std::string_view kMax = "18446744073709551615";  // 2^64 - 1
        const bool digits =
            !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        const std::size_t first = text.find_first_not_of('0');  // leading zeros do not count
        const std::string_view v =
            first == std::string::npos ? "0" : std::string_view(text).substr(first);
        if (digits && (v.size() < kMax.size() || (v.size() == kMax.size() && v <= kMax))) return {};
        return fmt::format("got '{}'; use an integer in [0, {}]", text, kMax);
      },
      "SEED");
  return cmd->add_option("--seed", *seed, help)->check(kSeed)->capture_default_str();
}

void FlagBinder::Name(const std::string& field, const std::string& flag) {
  fields_.emplace_back(field, flag);
  // Longest first, so that "samples" does not take the end of "max_drawn_samples".
  std::stable_sort(fields_.begin(), fields_.end(),
                   [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
}

std::string FlagBinder::InFlagTerms(std::string why) const {
  auto in_name = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
  };
  for (const auto& [field, flag] : fields_) {
    for (std::size_t at = why.find(field); at != std::string::npos; at = why.find(field, at)) {
      const std::size_t end = at + field.size();
      // Not inside a longer name, nor a flag already written ("--figure-samples").
      const bool assignment = why.compare(end, 3, " = ") == 0;
      const bool element = end < why.size() && why[end] == '[';
      if ((at > 0 && (in_name(why[at - 1]) || why[at - 1] == '-')) || !(assignment || element)) {
        at = end;
        continue;
      }
      why.replace(at, field.size() + (assignment ? 3 : 0), assignment ? flag + " " : flag);
      at += flag.size();
    }
  }
  return why;
}

void FlagBinder::Check(const std::string& prefix, const std::string& why) const {
  if (!why.empty()) throw UsageError(prefix + InFlagTerms(why));
}

std::string Cell(double value, int digits) {
  if (std::isnan(value)) return "-";
  return fmt::format("{:.{}f}", value, digits);
}

namespace {

constexpr std::size_t kIdsShown = 5;  // known scene ids listed for an unknown one
constexpr int kStepsShown = 4;        // nearest replan steps listed for a bad --step

// A few of `known`, those sharing the longest prefix with `wanted` first
// (then in store order), as "a", "b", ... (N scenes).
std::string SomeIds(const std::vector<std::string>& known, const std::string& wanted) {
  auto common = [&](const std::string& id) {
    std::size_t n = 0;
    while (n < id.size() && n < wanted.size() && id[n] == wanted[n]) ++n;
    return n;
  };
  if (known.empty()) return "it has no scenes";
  std::vector<std::string> nearest = known;
  std::stable_sort(nearest.begin(), nearest.end(), [&](const std::string& a, const std::string& b) {
    return common(a) > common(b);
  });
  return fmt::format("known: {} ({} scene{})", QuoteSomeIds(nearest, kIdsShown), known.size(),
                     known.size() == 1 ? "" : "s");
}

}  // namespace

Deployment LoadScene(const std::string& command, const std::string& input, const std::string& id) {
  const bool store = IsSqliteFile(input) || input.ends_with(".db") || input.ends_with(".sqlite");
  std::vector<std::string> known;
  if (store) {
    const auto s = DeploymentStore::Open(input, DeploymentStore::Mode::kReadOnly);
    if (s.Has(id)) return s.Get(id);
    known = s.Ids();
  } else {
    auto source = OpenSceneSource({input});
    for (std::size_t i = 0; i < source->size(); ++i) {
      Deployment d = source->Load(i, 0);
      if (d.scene == id) return d;
      known.push_back(d.scene);
    }
  }
  ThrowInvalid("{}: {}: no scene \"{}\"; {}", command, input, id, SomeIds(known, id));
}

std::size_t ReplanAtStep(const std::string& command, const std::string& input, const Deployment& d,
                         std::int64_t step) {
  if (const auto replan = FindReplanAtStep(d, step)) return *replan;
  if (d.replans.empty())
    ThrowInvalid("{}: {}: scene \"{}\" has no replans", command, input, d.scene);
  ThrowInvalid(
      "{}: {}: scene \"{}\": --step {} is not a replan step; nearest replan steps: {} ({} replans, "
      "steps {}..{})",
      command, input, d.scene, step, fmt::join(NearestReplanSteps(d, step, kStepsShown), ", "),
      d.replans.size(), d.replans.front().step, d.replans.back().step);
}

}  // namespace hindsight::cli
