#include "metrics/conformal.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "core/error.h"
#include "core/random.h"

namespace hindsight {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// BH compares p_(k) with k q / m up to this relative slack (see the header).
constexpr double kBhSlack = 1e-12;

bool PassesLine(double p, std::size_t k, double q, std::size_t m) {
  return p <= static_cast<double>(k) * q / static_cast<double>(m) * (1.0 + kBhSlack);
}

std::string QRule(double q) {
  if (q > 0.0 && q < 1.0) return {};
  return fmt::format("q = {}: must be in (0, 1)", q);
}

std::vector<double> WithoutNaN(std::span<const double> values) {
  std::vector<double> out;
  out.reserve(values.size());
  for (const double v : values)
    if (!std::isnan(v)) out.push_back(v);
  return out;
}

// The parameter of the score tables that changes `metric`'s values: both
// tables must agree on it.
void CheckSameScoring(const ScoreParams& test, const ScoreParams& reference,
                      std::string_view metric) {
  if (metric == "grm" && test.beta != reference.beta) {
    ThrowInvalid(
        "the test table was scored with beta = {}, the reference with beta = {}: score both with "
        "the same options",
        test.beta, reference.beta);
  }
  if ((metric == "minade" || metric == "minfde") && test.min_k != reference.min_k) {
    ThrowInvalid(
        "the test table was scored with min_k = {}, the reference with min_k = {}: score both "
        "with the same options",
        test.min_k, reference.min_k);
  }
  if (metric == "trfd" && test.trfd_p != reference.trfd_p) {
    ThrowInvalid(
        "the test table was scored with trfd_p = {}, the reference with trfd_p = {}: score both "
        "with the same options",
        test.trfd_p, reference.trfd_p);
  }
}

// The fewest reference scenes n with which a lone test scene above all of
// them passes BH's first line among m: 1 / (n + 1) <= q / m, n >= m / q - 1.
std::size_t ReferenceNeeded(std::size_t m, double q) {
  const double guess = std::ceil(static_cast<double>(m) / q) - 3.0;
  std::size_t n = guess > 0 ? static_cast<std::size_t>(guess) : 0;
  while (!PassesLine(1.0 / (static_cast<double>(n) + 1.0), 1, q, m)) ++n;
  return n;
}

}  // namespace

std::vector<double> ConformalPValues(std::span<const double> test,
                                     std::span<const double> reference) {
  if (reference.empty()) ThrowInvalid("conformal p-values: the reference is empty");
  std::vector<double> sorted(reference.begin(), reference.end());
  for (std::size_t j = 0; j < sorted.size(); ++j) {
    if (std::isnan(sorted[j])) {
      ThrowInvalid(
          "conformal p-values: reference value {} is NaN (leave the reference scenes without a "
          "value out)",
          j);
    }
  }
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(sorted.size());
  std::vector<double> p(test.size(), kNaN);
  for (std::size_t i = 0; i < test.size(); ++i) {
    if (std::isnan(test[i])) continue;
    // #{j : reference_j >= s} = n - #{j : reference_j < s}.
    const auto below = std::lower_bound(sorted.begin(), sorted.end(), test[i]) - sorted.begin();
    p[i] = (1.0 + (n - static_cast<double>(below))) / (n + 1.0);
  }
  return p;
}

BhSelection BenjaminiHochberg(std::span<const double> p, double q) {
  if (const std::string why = QRule(q); !why.empty()) ThrowInvalid("Benjamini-Hochberg: {}", why);
  BhSelection s;
  s.q = q;
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (std::isnan(p[i])) continue;
    if (p[i] < 0.0 || p[i] > 1.0)
      ThrowInvalid("Benjamini-Hochberg: p-value {} = {}: must be in [0, 1]", i, p[i]);
    order.push_back(i);
  }
  s.m = order.size();
  s.rank.assign(p.size(), 0);
  s.threshold.assign(p.size(), kNaN);
  s.adjusted.assign(p.size(), kNaN);
  s.flagged.assign(p.size(), false);
  if (s.m == 0) return s;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  // Ranks: a tie group shares the largest rank of its members.
  for (std::size_t r = 0; r < s.m;) {
    std::size_t end = r + 1;
    while (end < s.m && p[order[end]] == p[order[r]]) ++end;
    for (std::size_t t = r; t < end; ++t) s.rank[order[t]] = end;
    r = end;
  }
  // Step-up: the largest rank k whose p_(k) passes its line.
  for (std::size_t r = s.m; r >= 1; --r) {
    if (PassesLine(p[order[r - 1]], r, q, s.m)) {
      s.k = r;
      s.p_cutoff = p[order[r - 1]];
      break;
    }
  }
  // Adjusted p-values: running minimum of m p_(k) / k from the top rank down.
  double running = 1.0;
  std::vector<double> adjusted_at(s.m);
  for (std::size_t r = s.m; r >= 1; --r) {
    running =
        std::min(running, static_cast<double>(s.m) * p[order[r - 1]] / static_cast<double>(r));
    adjusted_at[r - 1] = running;
  }
  for (std::size_t r = 0; r < s.m; ++r) {
    const std::size_t i = order[r];
    s.threshold[i] = static_cast<double>(s.rank[i]) * q / static_cast<double>(s.m);
    s.adjusted[i] = adjusted_at[s.rank[i] - 1];
    s.flagged[i] = s.k > 0 && p[i] <= s.p_cutoff;
  }
  return s;
}

std::size_t MinFlaggable(std::size_t m, std::size_t n_ref, double q) {
  if (m == 0) return 0;
  // The smallest k >= 1 with 1 / (n_ref + 1) <= k q / m, as PassesLine has it.
  const double smallest_p = 1.0 / (static_cast<double>(n_ref) + 1.0);
  std::size_t k = static_cast<std::size_t>(
      std::max(1.0, std::floor(static_cast<double>(m) / (q * (static_cast<double>(n_ref) + 1.0)))));
  while (k > 1 && PassesLine(smallest_p, k - 1, q, m)) --k;
  while (!PassesLine(smallest_p, k, q, m)) ++k;
  return k;
}

double ParseFdrLevel(std::string_view text) {
  const std::string s(text);
  std::size_t used = 0;
  double q = kNaN;
  try {
    q = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size() || !(q > 0.0 && q < 1.0))
    ThrowInvalid("{}: must be a number in (0, 1)", s);
  return q;
}

std::string SceneGroup(std::string_view scene) {
  const std::size_t dash = scene.rfind('-');
  if (dash == std::string_view::npos || dash + 1 == scene.size()) return std::string(scene);
  for (std::size_t i = dash + 1; i < scene.size(); ++i)
    if (scene[i] < '0' || scene[i] > '9') return std::string(scene);
  return std::string(scene.substr(0, dash));
}

std::string FdrOptions::Validate() const {
  if (std::string why = QRule(q); !why.empty()) return why;
  try {
    RankingColumn(metric, aggregate);
  } catch (const InvalidInput& e) {
    return fmt::format("metric = {}", e.what());
  }
  return {};
}

FdrResult MineFdr(const ScoreTable& test, const ScoreTable& reference, const FdrOptions& options) {
  if (const std::string why = options.Validate(); !why.empty()) ThrowInvalid("fdr: {}", why);
  FdrResult r;
  r.q = options.q;
  r.column = RankingColumn(options.metric, options.aggregate);
  std::vector<double> score, ref_all;
  try {
    score = ScoreColumn(test, r.column);
  } catch (const InvalidInput& e) {
    ThrowInvalid("test scores: {}", e.what());
  }
  try {
    ref_all = ScoreColumn(reference, r.column);
  } catch (const InvalidInput& e) {
    ThrowInvalid("reference: {}", e.what());
  }
  CheckSameScoring(test.params, reference.params, options.metric);
  const std::vector<double> ref = WithoutNaN(ref_all);
  r.n_ref = ref.size();
  r.reference_unscored = ref_all.size() - ref.size();
  if (ref.empty()) {
    ThrowInvalid("reference: no scene has a {} value ({} scenes): the reference is empty", r.column,
                 ref_all.size());
  }
  // The reference each test scene is compared with: all of it, or (by_group)
  // the reference scenes of its own group.
  std::map<std::string, std::vector<double>> by_group;
  if (options.by_group) {
    for (std::size_t j = 0; j < ref_all.size(); ++j)
      if (!std::isnan(ref_all[j])) by_group[SceneGroup(reference.scenes[j])].push_back(ref_all[j]);
  } else {
    by_group[""] = ref;
  }
  std::string smallest_group, largest_group;
  std::size_t smallest = std::numeric_limits<std::size_t>::max(), largest = 0;
  std::set<std::string> used;
  for (std::size_t i = 0; i < score.size(); ++i) {
    if (std::isnan(score[i])) continue;
    const std::string g = options.by_group ? SceneGroup(test.scenes[i]) : "";
    const auto it = by_group.find(g);
    if (it == by_group.end()) {
      ThrowInvalid("scene {} (group {}): no reference scene of that group has a {} value",
                   test.scenes[i], g, r.column);
    }
    if (!used.insert(g).second) continue;
    if (it->second.size() < smallest) smallest = it->second.size(), smallest_group = g;
    if (it->second.size() > largest) largest = it->second.size(), largest_group = g;
  }
  if (used.empty()) smallest = largest = r.n_ref;  // no test scene has a value
  r.groups = options.by_group ? used.size() : 0;
  const auto of_group = [&](const std::string& g) {
    return options.by_group ? fmt::format(" of group {}", g) : std::string();
  };
  if (!PassesLine(1.0 / (static_cast<double>(largest) + 1.0), 1, options.q, 1)) {
    ThrowInvalid(
        "with {} reference scenes{} the smallest p-value is 1/{} = {:.3g} > q = {}: BH can never "
        "flag a scene; the reference needs at least {} scenes with a {} value{}",
        largest, of_group(largest_group), largest + 1, 1.0 / (static_cast<double>(largest) + 1.0),
        options.q, ReferenceNeeded(1, options.q), r.column, options.by_group ? " per group" : "");
  }
  std::vector<double> p(score.size(), kNaN);
  for (const auto& [g, values] : by_group) {
    if (!used.contains(g)) continue;
    std::vector<std::size_t> rows;
    std::vector<double> scores;
    for (std::size_t i = 0; i < score.size(); ++i) {
      if (std::isnan(score[i]) || (options.by_group && SceneGroup(test.scenes[i]) != g)) continue;
      rows.push_back(i);
      scores.push_back(score[i]);
    }
    const std::vector<double> pg = ConformalPValues(scores, values);
    for (std::size_t t = 0; t < rows.size(); ++t) p[rows[t]] = pg[t];
  }
  const BhSelection bh = BenjaminiHochberg(p, options.q);
  r.m = bh.m;
  r.unscored = score.size() - bh.m;
  r.k = bh.k;
  r.p_cutoff = bh.p_cutoff;
  r.min_flaggable = MinFlaggable(r.m, largest, options.q);
  if (MinFlaggable(r.m, smallest, options.q) > 1) {
    r.warning = fmt::format(
        "with {} reference scenes{} and {} test scenes BH at q = {} can flag only when at least {} "
        "test scenes score above every reference scene (the smallest p-value, 1/{}, must be <= "
        "k q / m): a lone failure is never flagged; for that the reference needs {} scenes{}",
        smallest, of_group(smallest_group), r.m, options.q, MinFlaggable(r.m, smallest, options.q),
        smallest + 1, ReferenceNeeded(r.m, options.q), options.by_group ? " per group" : "");
  }
  if (r.k > 0 && !options.by_group) {
    // p_cutoff = (1 + c) / (n_ref + 1): flagged iff #{ref >= s} <= c iff s > the
    // (c+1)-th highest reference score.
    const auto c = static_cast<std::size_t>(
        std::llround(r.p_cutoff * (static_cast<double>(r.n_ref) + 1.0)) - 1);
    std::vector<double> desc = ref;
    std::sort(desc.begin(), desc.end(), std::greater<>());
    r.score_cutoff = c < desc.size() ? desc[c] : -std::numeric_limits<double>::infinity();
  }
  r.scenes.resize(score.size());
  for (std::size_t i = 0; i < score.size(); ++i) {
    r.scenes[i] = {i, score[i], p[i], bh.threshold[i], bh.adjusted[i], bh.flagged[i]};
    if (bh.flagged[i]) r.flagged.push_back(i);
  }
  std::sort(r.flagged.begin(), r.flagged.end(), [&](std::size_t a, std::size_t b) {
    if (score[a] != score[b]) return score[a] > score[b];
    if (test.scenes[a] != test.scenes[b]) return test.scenes[a] < test.scenes[b];
    return a < b;
  });
  return r;
}

std::string FdrCheckOptions::Validate() const {
  if (q.empty()) return "q: must list at least one level";
  for (std::size_t i = 0; i < q.size(); ++i)
    if (std::string why = QRule(q[i]); !why.empty())
      return fmt::format("q[{}] = {}: must be in (0, 1)", i, q[i]);
  if (splits < 1) return fmt::format("splits = {}: must be >= 1", splits);
  if (test_size < 1) return fmt::format("test_size = {}: must be >= 1", test_size);
  for (std::size_t i = 0; i < planted.size(); ++i)
    if (planted[i] < 1 || planted[i] > test_size)
      return fmt::format("planted[{}] = {}: must be >= 1 and at most test_size = {}", i, planted[i],
                         test_size);
  return {};
}

FdrCheck CheckFdrCalibration(std::span<const double> pool_in,
                             std::span<const double> alternatives_in,
                             const FdrCheckOptions& options) {
  if (const std::string why = options.Validate(); !why.empty()) ThrowInvalid("fdr check: {}", why);
  const std::vector<double> pool = WithoutNaN(pool_in);
  const std::vector<double> alternatives = WithoutNaN(alternatives_in);
  FdrCheck c;
  c.pool = pool.size();
  c.alternatives = alternatives.size();
  c.test_size = options.test_size;
  if (pool.size() <= options.test_size) {
    ThrowInvalid("fdr check: {} null scores with a value leave no reference for test sets of {}",
                 pool.size(), options.test_size);
  }
  c.reference_size = pool.size() - options.test_size;
  std::size_t most_planted = 0;
  for (const std::size_t n : options.planted) most_planted = std::max(most_planted, n);
  if (alternatives.size() < most_planted) {
    ThrowInvalid("fdr check: {} alternative scores with a value, fewer than the {} to plant",
                 alternatives.size(), most_planted);
  }
  const std::size_t nq = options.q.size(), np = options.planted.size();
  std::vector<int> any(nq, 0);
  std::vector<double> flagged_sum(nq, 0.0);
  // Per (q, planted): sums of found, false, FDP and FDP^2.
  std::vector<double> found(nq * np, 0.0), false_sum(nq * np, 0.0), fdp(nq * np, 0.0),
      fdp2(nq * np, 0.0);
  std::vector<std::size_t> idx(pool.size()), alt(alternatives.size());
  for (int split = 0; split < options.splits; ++split) {
    Rng rng(DeriveSeed(options.seed, static_cast<std::uint64_t>(split)));
    std::iota(idx.begin(), idx.end(), 0);
    for (std::size_t i = idx.size() - 1; i > 0; --i) std::swap(idx[i], idx[rng.Below(i + 1)]);
    std::vector<double> test(options.test_size), ref(c.reference_size);
    for (std::size_t i = 0; i < options.test_size; ++i) test[i] = pool[idx[i]];
    for (std::size_t i = 0; i < c.reference_size; ++i) ref[i] = pool[idx[options.test_size + i]];
    const std::vector<double> p_null = ConformalPValues(test, ref);
    for (std::size_t a = 0; a < nq; ++a) {
      const BhSelection bh = BenjaminiHochberg(p_null, options.q[a]);
      any[a] += bh.k > 0 ? 1 : 0;
      flagged_sum[a] += static_cast<double>(bh.k);
    }
    if (np == 0) continue;
    std::iota(alt.begin(), alt.end(), 0);
    for (std::size_t i = alt.size() - 1; i > 0; --i) std::swap(alt[i], alt[rng.Below(i + 1)]);
    for (std::size_t b = 0; b < np; ++b) {
      const std::size_t n = options.planted[b];
      const std::size_t nulls = options.test_size - n;
      std::vector<double> mixed(test.begin(), test.begin() + static_cast<std::ptrdiff_t>(nulls));
      for (std::size_t i = 0; i < n; ++i) mixed.push_back(alternatives[alt[i]]);
      const std::vector<double> p = ConformalPValues(mixed, ref);
      for (std::size_t a = 0; a < nq; ++a) {
        const BhSelection bh = BenjaminiHochberg(p, options.q[a]);
        std::size_t fl = 0, fa = 0;
        for (std::size_t i = 0; i < mixed.size(); ++i) {
          if (!bh.flagged[i]) continue;
          (i < nulls ? fa : fl) += 1;
        }
        const double e =
            static_cast<double>(fa) / static_cast<double>(std::max<std::size_t>(1, fa + fl));
        found[a * np + b] += static_cast<double>(fl);
        false_sum[a * np + b] += static_cast<double>(fa);
        fdp[a * np + b] += e;
        fdp2[a * np + b] += e * e;
      }
    }
  }
  const double reps = options.splits;
  for (std::size_t a = 0; a < nq; ++a) {
    FdrNullRow row;
    row.q = options.q[a];
    row.splits = options.splits;
    row.any_flagged = any[a];
    row.fwer = any[a] / reps;
    row.margin = 1.96 * std::sqrt(row.q * (1.0 - row.q) / reps);
    row.mean_flagged = flagged_sum[a] / reps;
    row.holds = row.fwer <= row.q + row.margin;
    c.null.push_back(row);
    for (std::size_t b = 0; b < np; ++b) {
      FdrPowerRow pr;
      pr.q = options.q[a];
      pr.planted = options.planted[b];
      pr.splits = options.splits;
      pr.mean_found = found[a * np + b] / reps;
      pr.power = pr.mean_found / static_cast<double>(pr.planted);
      pr.mean_false = false_sum[a * np + b] / reps;
      pr.fdr = fdp[a * np + b] / reps;
      const double var = std::max(0.0, fdp2[a * np + b] / reps - pr.fdr * pr.fdr);
      pr.fdr_margin = options.splits > 1 ? 1.96 * std::sqrt(var / (reps - 1.0)) : 0.0;
      pr.bound = pr.q * static_cast<double>(options.test_size - pr.planted) /
                 static_cast<double>(options.test_size);
      pr.holds = pr.fdr <= pr.bound + pr.fdr_margin;
      c.power.push_back(pr);
    }
  }
  return c;
}

FdrTableCheck CheckFdrTables(const ScoreTable& pool, const ScoreTable& deployment,
                             std::string_view metric, Aggregate aggregate,
                             const FdrCheckOptions& options, const TopSpec& top) {
  FdrTableCheck t;
  t.column = RankingColumn(metric, aggregate);
  std::vector<double> null_scores, alt_scores;
  try {
    null_scores = ScoreColumn(pool, t.column);
  } catch (const InvalidInput& e) {
    ThrowInvalid("pool: {}", e.what());
  }
  try {
    alt_scores = ScoreColumn(deployment, t.column);
  } catch (const InvalidInput& e) {
    ThrowInvalid("deployment: {}", e.what());
  }
  CheckSameScoring(deployment.params, pool.params, metric);
  t.check = CheckFdrCalibration(null_scores, alt_scores, options);
  if (deployment.scenes.empty()) return t;
  const MineResult mined = MineTable(deployment, metric, top, aggregate);
  std::set<std::size_t> top_rows;
  for (const MinedScene& s : mined.scenes) top_rows.insert(s.index);
  for (const double q : options.q) {
    FdrOptions o;
    o.q = q;
    o.metric = std::string(metric);
    o.aggregate = aggregate;
    const FdrResult r = MineFdr(deployment, pool, o);
    FdrVersusTop v;
    v.q = q;
    v.flagged = r.k;
    v.p_cutoff = r.p_cutoff;
    v.score_cutoff = r.score_cutoff;
    v.top = mined.scenes.size();
    const std::set<std::size_t> flagged(r.flagged.begin(), r.flagged.end());
    for (const std::size_t i : r.flagged) {
      if (top_rows.contains(i))
        ++v.both;
      else
        v.only_flagged.push_back(i);
    }
    for (const MinedScene& s : mined.scenes)
      if (!flagged.contains(s.index)) v.only_top.push_back(s.index);
    t.versus_top.push_back(std::move(v));
  }
  return t;
}

}  // namespace hindsight
