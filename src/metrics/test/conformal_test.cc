#include "metrics/conformal.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "core/test/error_of.h"

namespace hindsight {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using testing::ErrorOf;
using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Element-wise equality where NaN matches NaN.
void ExpectSame(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (std::isnan(want[i])) {
      EXPECT_TRUE(std::isnan(got[i])) << "index " << i << ": " << got[i];
    } else {
      EXPECT_DOUBLE_EQ(got[i], want[i]) << "index " << i;
    }
  }
}

// --- conformal p-values --------------------------------------------------------------

TEST(ConformalPValuesTest, CountsReferenceScoresAtOrAboveWithThePlusOne) {
  // n_ref = 4, so p = (1 + #{ref >= s}) / 5:
  //   s = 0: all 4 >= 0 -> 5/5;  s = 2: {2, 3, 4} -> 4/5 (the tie counts);
  //   s = 3.5: {4} -> 2/5;  s = 5: none -> 1/5 (the smallest p possible);
  //   s = 4: {4} -> 2/5 (a tie with the maximum is not the smallest p).
  ExpectSame(
      ConformalPValues(std::vector<double>{0, 2, 3.5, 5, kNaN, 4}, std::vector<double>{3, 1, 4, 2}),
      {1.0, 0.8, 0.4, 0.2, kNaN, 0.4});
}

TEST(ConformalPValuesTest, DuplicateReferenceValuesAllCountForATie) {
  // ref {1, 1, 1, 2}: s = 1 ties three and is below one -> (1 + 4) / 5;
  // s = 1.5 -> (1 + 1) / 5; s = 2 -> 2/5; s = 2.5 -> 1/5; s = 0.5 -> 1.
  ExpectSame(
      ConformalPValues(std::vector<double>{1, 1.5, 2, 2.5, 0.5}, std::vector<double>{1, 2, 1, 1}),
      {1.0, 0.4, 0.4, 0.2, 1.0});
}

TEST(ConformalPValuesTest, OneReferenceScene) {
  // n_ref = 1: p is 1/2 above the reference, 1 at or below it.
  ExpectSame(ConformalPValues(std::vector<double>{0.3, 0.4, 0.2}, std::vector<double>{0.3}),
             {1.0, 0.5, 1.0});
}

TEST(ConformalPValuesTest, AHigherScoreNeverHasAHigherPValue) {
  Rng rng(11);
  std::vector<double> ref(50), test(200);
  for (double& v : ref) v = std::floor(rng.Uniform() * 10);  // many ties
  for (double& v : test) v = std::floor(rng.Uniform() * 12) - 1;
  const std::vector<double> p = ConformalPValues(test, ref);
  for (std::size_t i = 0; i < test.size(); ++i) {
    EXPECT_GE(p[i], 1.0 / 51);
    EXPECT_LE(p[i], 1.0);
    for (std::size_t j = 0; j < test.size(); ++j)
      if (test[i] > test[j]) {
        EXPECT_LE(p[i], p[j]);
      }
  }
}

TEST(ConformalPValuesTest, RejectsAnEmptyReferenceAndNaNReferenceValues) {
  EXPECT_THAT(ErrorOf([] { ConformalPValues(std::vector<double>{1}, std::vector<double>{}); }),
              HasSubstr("reference is empty"));
  EXPECT_THAT(ErrorOf([] {
                ConformalPValues(std::vector<double>{1}, std::vector<double>{0.1, kNaN});
              }),
              HasSubstr("reference value 1 is NaN"));
  // No test scores: nothing to compute, not an error.
  EXPECT_TRUE(ConformalPValues(std::vector<double>{}, std::vector<double>{1}).empty());
}

// --- Benjamini-Hochberg --------------------------------------------------------------

TEST(BenjaminiHochbergTest, TextbookExampleAtQ005) {
  // p = 0.01, 0.04, 0.03, 0.005, 0.5, m = 5, q = 0.05: sorted 0.005, 0.01,
  // 0.03, 0.04, 0.5 against the lines k q / m = 0.01, 0.02, 0.03, 0.04, 0.05.
  // Ranks 1..4 pass (3 and 4 with equality), rank 5 does not: k* = 4, the
  // cutoff p_(4) = 0.04 flags the first four inputs.
  const BhSelection s = BenjaminiHochberg(std::vector<double>{0.01, 0.04, 0.03, 0.005, 0.5}, 0.05);
  EXPECT_EQ(s.m, 5u);
  EXPECT_EQ(s.k, 4u);
  EXPECT_DOUBLE_EQ(s.p_cutoff, 0.04);
  EXPECT_THAT(s.flagged, ElementsAre(true, true, true, true, false));
  EXPECT_THAT(s.rank, ElementsAre(2u, 4u, 3u, 1u, 5u));
  ExpectSame(s.threshold, {0.02, 0.04, 0.03, 0.01, 0.05});
  // Adjusted: m p_(k) / k = 0.025, 0.025, 0.05, 0.05, 0.5 by rank, then the
  // running minimum from the top: 0.025, 0.025, 0.05, 0.05, 0.5.
  ExpectSame(s.adjusted, {0.025, 0.05, 0.05, 0.025, 0.5});
}

TEST(BenjaminiHochbergTest, TextbookExampleAtQ004StopsAtTheSecond) {
  // Lines 0.008, 0.016, 0.024, 0.032, 0.04: 0.005 and 0.01 pass, 0.03 > 0.024,
  // 0.04 > 0.032, 0.5 > 0.04: k* = 2.
  const BhSelection s = BenjaminiHochberg(std::vector<double>{0.01, 0.04, 0.03, 0.005, 0.5}, 0.04);
  EXPECT_EQ(s.k, 2u);
  EXPECT_DOUBLE_EQ(s.p_cutoff, 0.01);
  EXPECT_THAT(s.flagged, ElementsAre(true, false, false, true, false));
}

TEST(BenjaminiHochbergTest, IsStepUpNotStepDown) {
  // q = 0.1, m = 4, lines 0.025, 0.05, 0.075, 0.1: p_(2) = 0.06 fails its
  // line but p_(3) = 0.07 passes, so k* = 3 and 0.06 is flagged too.
  const BhSelection s = BenjaminiHochberg(std::vector<double>{0.9, 0.07, 0.02, 0.06}, 0.1);
  EXPECT_EQ(s.k, 3u);
  EXPECT_THAT(s.flagged, ElementsAre(false, true, true, true));
}

TEST(BenjaminiHochbergTest, TiedPValuesShareTheLargestRankAndAreFlaggedTogether) {
  // q = 0.05, m = 3, lines 0.0167, 0.0333, 0.05: 0.02 alone would fail the
  // first line, but the tie group has rank 2 and 0.02 <= 0.0333.
  const BhSelection s = BenjaminiHochberg(std::vector<double>{0.02, 0.9, 0.02}, 0.05);
  EXPECT_THAT(s.rank, ElementsAre(2u, 3u, 2u));
  EXPECT_EQ(s.k, 2u);
  EXPECT_THAT(s.flagged, ElementsAre(true, false, true));
}

TEST(BenjaminiHochbergTest, NaNIsNotAHypothesisAndNeverFlagged) {
  // m = 2 (the NaN does not count): lines 0.025, 0.05; 0.01 passes, 0.5 not.
  const BhSelection s = BenjaminiHochberg(std::vector<double>{kNaN, 0.01, 0.5}, 0.05);
  EXPECT_EQ(s.m, 2u);
  EXPECT_EQ(s.k, 1u);
  EXPECT_THAT(s.flagged, ElementsAre(false, true, false));
  EXPECT_THAT(s.rank, ElementsAre(0u, 1u, 2u));
  ExpectSame(s.threshold, {kNaN, 0.025, 0.05});
  // With m counting the NaN (m = 3) the line would be 0.0167 and 0.01 would
  // still pass, but 0.02 would not: check that m really is 2.
  EXPECT_EQ(BenjaminiHochberg(std::vector<double>{kNaN, 0.02, 0.5}, 0.05).k, 1u);
  const BhSelection none = BenjaminiHochberg(std::vector<double>{kNaN, kNaN}, 0.05);
  EXPECT_EQ(none.m, 0u);
  EXPECT_EQ(none.k, 0u);
  EXPECT_THAT(none.flagged, ElementsAre(false, false));
}

TEST(BenjaminiHochbergTest, NothingPassesNothingFlagged) {
  const BhSelection s = BenjaminiHochberg(std::vector<double>{0.5, 0.6}, 0.1);
  EXPECT_EQ(s.k, 0u);
  EXPECT_TRUE(std::isnan(s.p_cutoff));
  EXPECT_THAT(s.flagged, ElementsAre(false, false));
  ExpectSame(s.adjusted, {0.6, 0.6});  // min(2 x 0.5 / 1, 2 x 0.6 / 2) = 0.6 for both
}

TEST(BenjaminiHochbergTest, DecimalTieCountsAsEqual) {
  // 0.15 / 3 is 0.049999999999999996 in doubles, below the double 0.05: the
  // decimal equality 0.05 <= 1 x 0.15 / 3 still passes.
  ASSERT_LT(0.15 / 3, 0.05);
  EXPECT_EQ(BenjaminiHochberg(std::vector<double>{0.05, 0.5, 0.9}, 0.15).k, 1u);
}

TEST(BenjaminiHochbergTest, RejectsLevelsOutsideTheOpenUnitIntervalAndBadPValues) {
  for (const double q : {0.0, 1.0, -0.1, 1.5, kNaN}) {
    EXPECT_THAT(ErrorOf([&] { BenjaminiHochberg(std::vector<double>{0.1}, q); }),
                HasSubstr("must be in (0, 1)"))
        << q;
  }
  EXPECT_THAT(ErrorOf([] {
                BenjaminiHochberg(std::vector<double>{0.1, 1.2}, 0.1);
              }),
              HasSubstr("p-value 1 = 1.2: must be in [0, 1]"));
}

TEST(BenjaminiHochbergTest, AdjustedPValueIsTheSmallestLevelThatFlags) {
  Rng rng(5);
  std::vector<double> p(40);
  for (double& v : p) v = std::pow(rng.Uniform(), 3);
  const BhSelection ref = BenjaminiHochberg(p, 0.5);
  for (const double q : {0.01, 0.05, 0.1, 0.2, 0.3}) {
    const BhSelection s = BenjaminiHochberg(p, q);
    for (std::size_t i = 0; i < p.size(); ++i)
      EXPECT_EQ(s.flagged[i], ref.adjusted[i] <= q * (1 + 1e-12)) << "q " << q << " i " << i;
  }
}

TEST(MinFlaggableTest, WorkedByHand) {
  // 96 test scenes against 960: 1/961 = 0.0010406 <= 0.1 / 96 = 0.0010417, so
  // one scene above every reference is enough.
  EXPECT_EQ(MinFlaggable(96, 960, 0.1), 1u);
  // Against 950: 1/951 = 0.0010515 > 0.0010417; 2 x 0.1 / 96 passes: 2.
  EXPECT_EQ(MinFlaggable(96, 950, 0.1), 2u);
  // q = 0.05 against 864 (a 960 pool less 96): 96 / (0.05 x 865) = 2.22 -> 3.
  EXPECT_EQ(MinFlaggable(96, 864, 0.05), 3u);
  // 96 against 96 at q = 0.1: 96 / 9.7 = 9.9 -> 10.
  EXPECT_EQ(MinFlaggable(96, 96, 0.1), 10u);
  // 8 references at q = 0.1: 1/9 > 0.1, so even all 5 of 5 cannot: 6 > m.
  EXPECT_EQ(MinFlaggable(5, 8, 0.1), 6u);
  EXPECT_EQ(MinFlaggable(0, 8, 0.1), 0u);
}

TEST(ParseFdrLevelTest, TakesNumbersStrictlyBetweenZeroAndOne) {
  EXPECT_DOUBLE_EQ(ParseFdrLevel("0.1"), 0.1);
  EXPECT_DOUBLE_EQ(ParseFdrLevel(".05"), 0.05);
  for (const char* bad : {"0", "1", "1.5", "-0.1", "abc", "", "0.1x", "nan"})
    EXPECT_THAT(ErrorOf([&] { ParseFdrLevel(bad); }), HasSubstr("must be a number in (0, 1)"))
        << bad;
}

// --- the statistical guarantee -------------------------------------------------------

TEST(ConformalBhTest, FamilyWiseErrorUnderTheGlobalNullStaysAtQ) {
  // 2000 independent repetitions of exchangeable data: 200 reference and 20
  // test scores, all uniform. Under the global null every flag is false, so
  // P(any flag) = FDR <= q. Binomial sigma at q = 0.1: sqrt(0.09 / 2000) =
  // 0.0067. Without the +1 (p = #{ref >= s} / n_ref) a test score above the
  // whole reference gets p = 0 and the rate climbs past the bound (with
  // this seed: 0.103 with the +1, 0.18 without).
  constexpr int kReps = 2000;
  const double q = 0.1, sigma = std::sqrt(q * (1 - q) / kReps);
  Rng rng(20241231);
  int any = 0, any_without_plus_one = 0;
  std::vector<double> ref(200), test(20);
  for (int r = 0; r < kReps; ++r) {
    for (double& v : ref) v = rng.Uniform();
    for (double& v : test) v = rng.Uniform();
    const std::vector<double> p = ConformalPValues(test, ref);
    any += BenjaminiHochberg(p, q).k > 0 ? 1 : 0;
    std::vector<double> naive(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) naive[i] = (p[i] * 201 - 1) / 200;
    any_without_plus_one += BenjaminiHochberg(naive, q).k > 0 ? 1 : 0;
  }
  const double fwer = static_cast<double>(any) / kReps;
  EXPECT_LE(fwer, q + 3 * sigma);
  // BH is not idle either: under independence it spends about q m0 / m = q.
  EXPECT_GE(fwer, q - 5 * sigma);
  EXPECT_GT(static_cast<double>(any_without_plus_one) / kReps, q + 3 * sigma);
}

TEST(CheckFdrCalibrationTest, UniformPoolHoldsAndFindsPlantedOutliers) {
  Rng rng(3);
  std::vector<double> pool(1000), planted(50);
  for (double& v : pool) v = rng.Uniform();
  for (double& v : planted) v = 1.0 + rng.Uniform();  // above every null score
  pool[7] = kNaN;                                     // left out: 999 null scores
  FdrCheckOptions o;
  o.splits = 300;
  o.test_size = 50;
  o.planted = {5, 25};
  const FdrCheck c = CheckFdrCalibration(pool, planted, o);
  EXPECT_EQ(c.pool, 999u);
  EXPECT_EQ(c.reference_size, 949u);
  ASSERT_EQ(c.null.size(), 3u);
  ASSERT_EQ(c.power.size(), 6u);
  for (const FdrNullRow& row : c.null) {
    EXPECT_TRUE(row.holds) << row.q << ": " << row.fwer;
    EXPECT_DOUBLE_EQ(row.margin, 1.96 * std::sqrt(row.q * (1 - row.q) / 300));
  }
  for (const FdrPowerRow& row : c.power) {
    // Every planted score beats the whole reference: p = 1/950 <= q / 50 for
    // every q here, so each one is found.
    EXPECT_DOUBLE_EQ(row.power, 1.0) << row.q << " " << row.planted;
    EXPECT_TRUE(row.holds) << row.q << " " << row.planted << ": " << row.fdr;
    EXPECT_DOUBLE_EQ(row.bound, row.q * (50.0 - row.planted) / 50.0);
  }
  // The same seed replays the same numbers.
  const FdrCheck again = CheckFdrCalibration(pool, planted, o);
  for (std::size_t i = 0; i < c.null.size(); ++i)
    EXPECT_EQ(again.null[i].any_flagged, c.null[i].any_flagged);
}

TEST(CheckFdrCalibrationTest, RejectsBadOptionsAndTooSmallInputs) {
  const std::vector<double> pool(100, 0.5), alt(3, 1.0);
  FdrCheckOptions o;
  o.test_size = 10;
  o.planted = {5};
  EXPECT_THAT(ErrorOf([&] { CheckFdrCalibration(pool, alt, o); }),
              HasSubstr("3 alternative scores"));
  o.planted = {};
  o.test_size = 100;
  EXPECT_THAT(ErrorOf([&] { CheckFdrCalibration(pool, alt, o); }), HasSubstr("no reference"));
  o.test_size = 10;
  o.splits = 0;
  EXPECT_THAT(ErrorOf([&] { CheckFdrCalibration(pool, alt, o); }),
              HasSubstr("splits = 0: must be >= 1"));
  o.splits = 1;
  o.q = {0.1, 1.0};
  EXPECT_THAT(ErrorOf([&] { CheckFdrCalibration(pool, alt, o); }), HasSubstr("q[1] = 1"));
  EXPECT_TRUE(FdrCheckOptions{}.Validate().empty());
}

// --- score tables --------------------------------------------------------------------

ScoreTable Table(const std::vector<double>& grm_avg, const std::string& prefix) {
  ScoreTable t;
  t.columns = {"grm_avg", "grm_wst"};
  for (std::size_t i = 0; i < grm_avg.size(); ++i) {
    t.scenes.push_back(prefix + std::to_string(i));
    t.values.push_back(grm_avg[i]);
    t.values.push_back(std::isnan(grm_avg[i]) ? kNaN : 2 * grm_avg[i]);
  }
  return t;
}

ScoreTable Reference(int n) {
  std::vector<double> v;
  for (int i = 1; i <= n; ++i) v.push_back(i / 100.0);  // 0.01 .. n / 100
  return Table(v, "ref-");
}

TEST(MineFdrTest, WorkedByHand) {
  // Reference 0.01..0.19 (n_ref = 19), so p = (1 + #{ref >= s}) / 20:
  //   0.5 -> 1/20, 0.3 -> 1/20, 0.15 -> (1 + 5) / 20 = 0.3, 0.05 -> 16/20.
  // m = 4 (the NaN is left out), q = 0.2, lines 0.05, 0.1, 0.15, 0.2: the
  // tied 0.05s have rank 2 and pass 0.1; 0.3 > 0.15, 0.8 > 0.2: k = 2.
  // p_cutoff = 1/20: c = 0 reference scores may be >= s, so the scene must
  // beat the highest reference score, 0.19.
  const ScoreTable test = Table({0.3, 0.15, kNaN, 0.5, 0.05}, "s");
  FdrOptions o;
  o.q = 0.2;
  const FdrResult r = MineFdr(test, Reference(19), o);
  EXPECT_EQ(r.column, "grm_avg");
  EXPECT_EQ(r.m, 4u);
  EXPECT_EQ(r.unscored, 1u);
  EXPECT_EQ(r.n_ref, 19u);
  EXPECT_EQ(r.k, 2u);
  EXPECT_DOUBLE_EQ(r.p_cutoff, 0.05);
  EXPECT_DOUBLE_EQ(r.score_cutoff, 0.19);
  EXPECT_EQ(r.min_flaggable, 1u);  // ceil(4 / (0.2 x 20)) = 1
  EXPECT_TRUE(r.warning.empty()) << r.warning;
  EXPECT_THAT(r.flagged, ElementsAre(3u, 0u));  // 0.5 before 0.3
  ASSERT_EQ(r.scenes.size(), 5u);
  EXPECT_DOUBLE_EQ(r.scenes[1].p, 0.3);
  EXPECT_DOUBLE_EQ(r.scenes[1].threshold, 0.15);  // rank 3 of 4 at q = 0.2
  EXPECT_FALSE(r.scenes[2].flagged);
  EXPECT_TRUE(std::isnan(r.scenes[2].p));
  // WstReg: the same scenes doubled against the doubled reference.
  o.aggregate = Aggregate::kWorst;
  const FdrResult w = MineFdr(test, Reference(19), o);
  EXPECT_EQ(w.column, "grm_wst");
  EXPECT_DOUBLE_EQ(w.score_cutoff, 0.38);
  EXPECT_THAT(w.flagged, ElementsAre(3u, 0u));
}

TEST(MineFdrTest, FlaggedExactlyWhenAboveTheScoreCutoff) {
  Rng rng(17);
  std::vector<double> test(60), ref(300);
  for (double& v : ref) v = std::floor(rng.Uniform() * 40) / 40;  // ties
  for (double& v : test) v = std::floor(rng.Uniform() * 48) / 40;
  FdrOptions o;
  o.q = 0.2;
  const FdrResult r = MineFdr(Table(test, "t"), Table(ref, "r"), o);
  ASSERT_GT(r.k, 0u);
  for (const FdrScene& s : r.scenes) EXPECT_EQ(s.flagged, s.score > r.score_cutoff) << s.score;
}

TEST(MineFdrTest, WarnsWhenALoneFailureCannotBeFlagged) {
  // m = 4 against 19 at q = 0.1: 1/20 > 0.1 / 4, 2 x 0.1 / 4 = 0.05 passes:
  // two scenes above every reference are needed; a lone one needs n_ref >=
  // 4 / 0.1 - 1 = 39.
  FdrOptions o;
  o.q = 0.1;
  const FdrResult r = MineFdr(Table({0.5, 0.02, 0.03, 0.04}, "s"), Reference(19), o);
  EXPECT_EQ(r.min_flaggable, 2u);
  EXPECT_EQ(r.k, 0u);  // the lone 0.5 has p = 0.05 > 0.025
  EXPECT_THAT(r.warning,
              HasSubstr("can flag only when at least 2 test scenes score above every reference"));
  EXPECT_THAT(r.warning, HasSubstr("needs 39 scenes"));
  const FdrResult two = MineFdr(Table({0.5, 0.6, 0.03, 0.04}, "s"), Reference(19), o);
  EXPECT_EQ(two.k, 2u);
}

TEST(MineFdrTest, RefusesWhatCannotWork) {
  FdrOptions o;
  o.q = 0.1;
  const ScoreTable test = Table({0.5, 0.1}, "s");
  // 8 references: the smallest p-value 1/9 = 0.111 > 0.1.
  EXPECT_THAT(ErrorOf([&] { MineFdr(test, Reference(8), o); }),
              HasSubstr("with 8 reference scenes the smallest p-value is 1/9 = 0.111 > q = 0.1: "
                        "BH can never flag a scene; the reference needs at least 9 scenes"));
  EXPECT_NO_THROW(MineFdr(test, Reference(9), o));  // 1/10 <= 0.1
  // Every reference score NaN: an empty reference.
  EXPECT_THAT(ErrorOf([&] {
                MineFdr(test, Table({kNaN, kNaN}, "r"), o);
              }),
              HasSubstr("the reference is empty"));
  // The reference lacks the column.
  ScoreTable avg_only;
  avg_only.columns = {"grm_avg"};
  avg_only.scenes = {"r0"};
  avg_only.values = {0.1};
  o.aggregate = Aggregate::kWorst;
  EXPECT_THAT(ErrorOf([&] { MineFdr(test, avg_only, o); }),
              HasSubstr("reference: has no column grm_wst"));
  o.aggregate = Aggregate::kMean;
  // Scored with another beta.
  ScoreTable other = Reference(20);
  other.params.beta = 2.0;
  EXPECT_THAT(ErrorOf([&] { MineFdr(test, other, o); }),
              HasSubstr("beta = 1, the reference with beta = 2"));
  o.metric = "rm";  // beta does not change RM, but rm_avg is missing
  EXPECT_THAT(ErrorOf([&] { MineFdr(test, other, o); }), HasSubstr("test scores: has no column"));
  o.metric = "grm";
  o.q = 1.0;
  EXPECT_THAT(ErrorOf([&] { MineFdr(test, Reference(20), o); }), HasSubstr("q = 1: must be in"));
  EXPECT_TRUE(FdrOptions{}.Validate().empty());
}

TEST(MineFdrTest, ByGroupComparesEachSceneWithItsOwnGroup) {
  EXPECT_EQ(SceneGroup("merge-0058"), "merge");
  EXPECT_EQ(SceneGroup("stop_and_go-0053"), "stop_and_go");
  EXPECT_EQ(SceneGroup("cut-in-0002"), "cut-in");
  EXPECT_EQ(SceneGroup("abc"), "abc");
  EXPECT_EQ(SceneGroup("x-"), "x-");
  EXPECT_EQ(SceneGroup("a-b"), "a-b");
  // Group a: 0.01..0.19, group b: 1..19 (19 each). A test scene of 0.5 is
  // above all of a (p = 1/20 within a) and below all of b (p = 20/20).
  // Pooled, both have p = (1 + 19) / 39 and nothing passes.
  ScoreTable ref;
  ref.columns = {"grm_avg", "grm_wst"};
  for (int i = 1; i <= 19; ++i) {
    ref.scenes.push_back(fmt::format("a-{:04d}", i));
    ref.values.insert(ref.values.end(), {i / 100.0, i / 50.0});
    ref.scenes.push_back(fmt::format("b-{:04d}", i));
    ref.values.insert(ref.values.end(), {1.0 * i, 2.0 * i});
  }
  ScoreTable test;
  test.columns = ref.columns;
  test.scenes = {"a-0100", "b-0100"};
  test.values = {0.5, 1.0, 0.5, 1.0};
  FdrOptions o;
  o.q = 0.2;
  const FdrResult pooled = MineFdr(test, ref, o);
  EXPECT_EQ(pooled.k, 0u);
  EXPECT_DOUBLE_EQ(pooled.scenes[0].p, 20.0 / 39);
  o.by_group = true;
  // m = 2, lines 0.1, 0.2: 0.05 passes, 1 does not.
  const FdrResult grouped = MineFdr(test, ref, o);
  EXPECT_EQ(grouped.groups, 2u);
  EXPECT_DOUBLE_EQ(grouped.scenes[0].p, 0.05);
  EXPECT_DOUBLE_EQ(grouped.scenes[1].p, 1.0);
  EXPECT_EQ(grouped.k, 1u);
  EXPECT_THAT(grouped.flagged, ElementsAre(0u));
  EXPECT_TRUE(std::isnan(grouped.score_cutoff));  // one threshold per group
  test.scenes = {"a-0100", "c-0001"};
  EXPECT_THAT(ErrorOf([&] { MineFdr(test, ref, o); }),
              HasSubstr("scene c-0001 (group c): no reference scene of that group"));
  // Too small a group for any p to reach q = 0.04: 1/20 > 0.04.
  test.scenes = {"a-0100", "b-0100"};
  o.q = 0.04;
  EXPECT_THAT(ErrorOf([&] { MineFdr(test, ref, o); }),
              HasSubstr("with 19 reference scenes of group a the smallest p-value is 1/20"));
}

TEST(CheckFdrTablesTest, ComparesWithTheTopSet) {
  // Pool 0.001..0.3 (300 scenes); deployment: three clear failures, a
  // middling scene and low ones. Top 4 takes the middling 0.2 too; BH against
  // 300 at q = 0.1 takes only the three above the whole pool.
  std::vector<double> pool;
  for (int i = 1; i <= 300; ++i) pool.push_back(i / 1000.0);
  const ScoreTable deploy = Table({0.9, 0.01, 0.8, 0.2, 0.7, 0.02, 0.03}, "d");
  FdrCheckOptions o;
  o.q = {0.1};
  o.splits = 10;
  o.test_size = 20;
  o.planted = {3};
  const FdrTableCheck t =
      CheckFdrTables(Table(pool, "p"), deploy, "grm", Aggregate::kMean, o, TopSpec::Count(4));
  ASSERT_EQ(t.versus_top.size(), 1u);
  const FdrVersusTop& v = t.versus_top[0];
  EXPECT_EQ(v.flagged, 3u);
  EXPECT_EQ(v.top, 4u);
  EXPECT_EQ(v.both, 3u);
  EXPECT_TRUE(v.only_flagged.empty());
  EXPECT_THAT(v.only_top, ElementsAre(3u));
  EXPECT_DOUBLE_EQ(v.score_cutoff, 0.3);
}

}  // namespace
}  // namespace hindsight
