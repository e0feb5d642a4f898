// Calibrated failure thresholds (docs/fdr.md): the conformal p-value of each
// scene's score against a reference set of scenes where prediction is as good
// as it gets, and the scenes the Benjamini-Hochberg procedure selects at a
// false-discovery rate q. `hindsight mine --reference --fdr` prints them and
// `hindsight mine-check` measures whether the guarantee holds on real data.
//
// The guarantee (Bates, Candes, Lei, Romano, Sesia 2023, "Testing for
// outliers with conformal p-values"): when the test scenes that are not
// failures are exchangeable with the reference scenes, every such scene's
// conformal p-value is super-uniform, the p-values are positively dependent
// (PRDS) and BH keeps the expected fraction of false discoveries among the
// flagged scenes at or below q. Nothing is promised when the reference comes
// from another distribution (another suite mix, scene length, beta,
// predictor, ...): docs/fdr.md lists what breaks it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/failure_sets.h"
#include "metrics/mining.h"
#include "metrics/score_table.h"

namespace hindsight {

/// The conformal p-value of each test score against `reference`:
///   p_i = (1 + #{j : reference_j >= test_i}) / (n_ref + 1),
/// the +1 counting the test scene itself, so that P(p_i <= u) <= u for every
/// u when test_i is exchangeable with the reference. Ties count as >= (a tie
/// raises p: conservative). So p lies in [1 / (n_ref + 1), 1], and a higher
/// score never has a higher p. A NaN test score gets a NaN p-value.
/// Throws InvalidInput for an empty reference or a NaN reference value
/// (naming its index: drop the reference scenes without a value first).
/// O((n_ref + m) log n_ref).
std::vector<double> ConformalPValues(std::span<const double> test,
                                     std::span<const double> reference);

/// What BenjaminiHochberg selected. Per-input vectors have one entry per
/// p-value given, in input order.
struct BhSelection {
  double q = 0.0;     ///< the false-discovery rate asked for
  std::size_t m = 0;  ///< p-values that are not NaN (the hypotheses)
  std::size_t k = 0;  ///< k* = max{k : p_(k) <= k q / m}; 0 when no k qualifies
  double p_cutoff = std::numeric_limits<double>::quiet_NaN();  ///< p_(k*); NaN when k = 0
  /// rank_i = #{j : p_j <= p_i} (tied p-values share the largest rank of
  /// their group); 0 for NaN.
  std::vector<std::size_t> rank;
  /// The step-up line at the rank: rank_i q / m (NaN for NaN).
  std::vector<double> threshold;
  /// The BH-adjusted p-value (q-value): min over k >= rank_i of m p_(k) / k,
  /// capped at 1; the scene is flagged at every q' >= it (NaN for NaN).
  std::vector<double> adjusted;
  std::vector<bool> flagged;  ///< p_i <= p_cutoff (never for NaN)
};

/// Benjamini-Hochberg at false-discovery rate q: sort the m non-NaN p-values
/// ascending, k* = max{k : p_(k) <= k q / m}, and flag every p-value
/// <= p_(k*) (so tied p-values are flagged together; k* always ends a tie
/// group). A step-up procedure: p_(k) may pass although p_(k-1) alone would
/// not. The comparison allows 1e-12 relative, so that a decimal tie such as
/// 0.03 <= 3 x 0.05 / 5 counts as equal although the doubles differ in their
/// last bit. Throws InvalidInput for q outside (0, 1) (or NaN) and for a
/// p-value outside [0, 1].
BhSelection BenjaminiHochberg(std::span<const double> p, double q);

/// The fewest test scenes that must all score above every reference score
/// for BH at q to flag anything, with m test scenes and n_ref references:
/// the smallest p-value is 1 / (n_ref + 1), and k such p-values pass when
/// 1 / (n_ref + 1) <= k q / m, so k_min = ceil(m / (q (n_ref + 1))) (at
/// least 1). BH cannot flag anything at all when 1 / (n_ref + 1) > q (then
/// k_min > m for every m); a lone failure can be flagged only when
/// n_ref + 1 >= m / q. Returns 0 for m = 0. Precondition: 0 < q < 1.
std::size_t MinFlaggable(std::size_t m, std::size_t n_ref, double q);

/// Parses a false-discovery rate: a decimal number strictly between 0 and 1.
/// Throws InvalidInput "1.5: must be a number in (0, 1)" otherwise.
double ParseFdrLevel(std::string_view text);

/// The group of a scene id for a stratified (Mondrian) reference: the id
/// without its trailing "-<digits>" (the suites' "<template>-<index>":
/// "merge-0058" -> "merge"), else the whole id.
std::string SceneGroup(std::string_view scene);

/// How `hindsight mine --reference --fdr` selects.
struct FdrOptions {
  double q = 0.1;                          ///< target false-discovery rate, 0 < q < 1
  std::string metric = "grm";              ///< one of kRankingMetrics
  Aggregate aggregate = Aggregate::kMean;  ///< AvgReg (`_avg`) or WstReg (`_wst`)
  /// Stratified (Mondrian) p-values: each test scene against the reference
  /// scenes of its own SceneGroup only (`mine --by-template`); valid when the
  /// non-failures are exchangeable with the reference *within* each group,
  /// whatever the groups' proportions. BH then runs over all m scenes.
  bool by_group = false;
  /// Empty when valid, else "q = 1.5: must be in (0, 1)" or the metric's error.
  std::string Validate() const;
};

/// One test scene.
struct FdrScene {
  std::size_t index = 0;   ///< row in the test table
  double score = 0.0;      ///< its value in the ranking column (NaN: no value)
  double p = 0.0;          ///< conformal p-value (NaN when score is NaN)
  double threshold = 0.0;  ///< BH line at its rank, rank q / m (NaN when score is NaN)
  double adjusted = 0.0;   ///< BH-adjusted p-value (NaN when score is NaN)
  bool flagged = false;
};

/// What MineFdr found.
struct FdrResult {
  std::string column;                  ///< the ranking column (RankingColumn)
  double q = 0.0;                      ///< as asked
  std::size_t m = 0;                   ///< test scenes with a value
  std::size_t unscored = 0;            ///< test scenes without one (NaN: never flagged)
  std::size_t n_ref = 0;               ///< reference scenes with a value
  std::size_t reference_unscored = 0;  ///< reference scenes without one (left out)
  std::size_t k = 0;                   ///< scenes flagged
  double p_cutoff = std::numeric_limits<double>::quiet_NaN();  ///< flagged iff p <= it (NaN: none)
  /// The score threshold the selection implies: a scene is flagged iff its
  /// score > score_cutoff, the (c+1)-th highest reference score where
  /// c = p_cutoff (n_ref + 1) - 1 (-inf when p_cutoff = 1; NaN when k = 0,
  /// and by group, where each group has its own threshold).
  double score_cutoff = std::numeric_limits<double>::quiet_NaN();
  /// MinFlaggable(m, n_ref, q); by group, with the largest group's n_ref.
  std::size_t min_flaggable = 0;
  std::size_t groups = 0;        ///< test groups compared (by_group), else 0
  std::vector<FdrScene> scenes;  ///< every test row, in table order
  /// The flagged rows, score descending, ties by scene id (as mine ranks).
  std::vector<std::size_t> flagged;
  /// Non-empty when a lone failure can never be flagged (min_flaggable > 1):
  /// the reason and how many reference scenes would lift it.
  std::string warning;
};

/// `hindsight mine --reference --fdr`: the conformal p-value of each test
/// scene's ranking-column score against the reference table's scores of the
/// same column (reference scenes without a value are left out and counted),
/// and the BH selection at options.q over the test scenes with a value.
/// With options.by_group each test scene's reference is the reference scenes
/// of its SceneGroup; the checks below apply to the largest group, and the
/// warning to the smallest.
/// Throws InvalidInput (callers prefix the file names) for invalid options,
/// a test scene whose group has no reference scene (by_group),
/// a table without the column ("reference: has no column grm_wst ..."), an
/// empty reference, a reference too small for any p-value to reach q ("with
/// 8 reference scenes the smallest p-value is 1/9 = 0.111 > q = 0.1: BH can
/// never flag a scene; the reference needs at least 9 scenes with a value"),
/// and tables scored with different options for the metric (beta for grm,
/// min_k for minade/minfde, trfd_p for trfd).
FdrResult MineFdr(const ScoreTable& test, const ScoreTable& reference, const FdrOptions& options);

/// The rerunnable check of docs/fdr.md (`hindsight mine-check`): random
/// reference/test splits of one pool of null scores.
struct FdrCheckOptions {
  std::vector<double> q = {0.05, 0.1, 0.2};  ///< levels, each in (0, 1)
  int splits = 200;                          ///< random splits, >= 1
  std::size_t test_size = 96;                ///< scenes per test set, >= 1
  /// Power study: this many alternative scenes replace null scenes in each
  /// test set (each count in [1, test_size]; empty: no power study).
  std::vector<std::size_t> planted = {10};
  std::uint64_t seed = 1;  ///< split r shuffles with Rng(DeriveSeed(seed, r))
  /// Empty when valid, else e.g. "splits = 0: must be >= 1".
  std::string Validate() const;
};

/// Under the global null (every test scene a null scene), per level q.
struct FdrNullRow {
  double q = 0.0;
  int splits = 0;
  int any_flagged = 0;        ///< splits with at least one scene flagged
  double fwer = 0.0;          ///< any_flagged / splits (= the FDR under the global null)
  double margin = 0.0;        ///< 1.96 sqrt(q (1 - q) / splits), the binomial 95 % margin at q
  double mean_flagged = 0.0;  ///< scenes flagged per split
  bool holds = false;         ///< fwer <= q + margin
};

/// Planted alternatives, per (level q, planted count).
struct FdrPowerRow {
  double q = 0.0;
  std::size_t planted = 0;  ///< alternative scenes in each test set
  int splits = 0;
  double mean_found = 0.0;  ///< planted scenes flagged per split
  double power = 0.0;       ///< mean_found / planted
  double mean_false = 0.0;  ///< null scenes flagged per split
  double fdr = 0.0;         ///< mean over splits of FDP = false / max(1, flagged)
  double fdr_margin = 0.0;  ///< 1.96 x the standard error of that mean
  double bound = 0.0;       ///< BH's bound q m0 / m, m0 = test_size - planted
  bool holds = false;       ///< fdr <= bound + fdr_margin
};

/// What CheckFdrCalibration measured.
struct FdrCheck {
  std::size_t pool = 0;          ///< null scores given (NaN left out)
  std::size_t alternatives = 0;  ///< alternative scores given (NaN left out)
  std::size_t test_size = 0;
  std::size_t reference_size = 0;  ///< pool - test_size, the same in every split
  std::vector<FdrNullRow> null;    ///< one per q
  std::vector<FdrPowerRow> power;  ///< per q, then per planted count
};

/// Split r: shuffle the pool (Fisher-Yates with Rng(DeriveSeed(seed, r)));
/// the first test_size scores are the test set, the rest the reference.
/// Null: BH over the test set's conformal p-values, per q. Power: the first
/// test_size - n pool scores plus n alternatives drawn without replacement
/// (from the same generator) form the test set against the same reference.
/// NaN scores are left out of both inputs first. The splits share scenes,
/// so they are not independent: the margins are nominal. Throws
/// InvalidInput for invalid options, a pool of at most test_size scores, or
/// fewer alternatives than the largest planted count.
FdrCheck CheckFdrCalibration(std::span<const double> pool, std::span<const double> alternatives,
                             const FdrCheckOptions& options);

/// The deployment suite against the whole pool, per q: how many scenes BH
/// flags and how that set compares with mine's top set.
struct FdrVersusTop {
  double q = 0.0;
  std::size_t flagged = 0;
  double p_cutoff = 0.0;
  double score_cutoff = 0.0;
  std::size_t top = 0;                    ///< scenes in the top set
  std::size_t both = 0;                   ///< in both sets
  std::vector<std::size_t> only_flagged;  ///< test rows flagged, not in the top set (score order)
  std::vector<std::size_t> only_top;      ///< test rows in the top set, not flagged (score order)
};

/// The table-level check (`hindsight mine-check`): the ranking column of
/// `metric` under `aggregate` from both tables, CheckFdrCalibration on it,
/// and, when `deployment` has scenes, MineFdr of it against the whole pool
/// next to MineTable(deployment, metric, top) per q. Throws InvalidInput as
/// MineFdr and CheckFdrCalibration do.
struct FdrTableCheck {
  std::string column;
  FdrCheck check;
  std::vector<FdrVersusTop> versus_top;  ///< one per q
};
FdrTableCheck CheckFdrTables(const ScoreTable& pool, const ScoreTable& deployment,
                             std::string_view metric, Aggregate aggregate,
                             const FdrCheckOptions& options, const TopSpec& top);

}  // namespace hindsight
