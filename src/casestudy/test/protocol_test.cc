#include "casestudy/protocol.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/error.h"

namespace hindsight::casestudy {
namespace {

// 30 scenes "s00".."s29" ranked in id order; the top 6 are flagged; 2 + 4
// held out.
StudyInputs Inputs() {
  std::vector<std::string> ranked;
  for (int i = 0; i < 30; ++i) ranked.push_back(fmt::format("s{:02d}", i));
  StudyInputs in;
  in.flagged.assign(ranked.begin(), ranked.begin() + 6);
  in.split = StratifiedHoldout(ranked, 6, HoldoutSizes{2, 4}, 7);
  in.pool_by_worst = in.split.pool;
  std::reverse(in.pool_by_worst.begin(), in.pool_by_worst.end());
  return in;
}

CaseStudyOptions Small() {
  CaseStudyOptions o;
  o.scenes = 30;
  o.set_size = 5;
  o.dose = {0, 2, 5};
  o.seeds = 2;
  return o;
}

const FineTuneJob& Job(const std::vector<FineTuneJob>& jobs, const std::string& model) {
  for (const FineTuneJob& j : jobs)
    if (j.model == model) return j;
  throw std::runtime_error("no job " + model);
}

TEST(ProtocolTest, DefaultOptionsAreValidAndArePapersProtocol) {
  const CaseStudyOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.scenes, 96);
  EXPECT_EQ(o.Holdout().high, 3);
  EXPECT_EQ(o.Holdout().low, 17);
  EXPECT_EQ(o.epochs, 25);
  EXPECT_DOUBLE_EQ(o.lr, 5e-5);
  EXPECT_EQ(o.seeds, 3);
  EXPECT_EQ(o.replicates, 5);
}

TEST(ProtocolTest, BadOptionsNameTheField) {
  CaseStudyOptions o;
  o.scenes = 2;
  EXPECT_EQ(o.Validate(), "scenes = 2: must be >= 4");
  o = CaseStudyOptions{};
  o.dose = {0, 30};
  EXPECT_EQ(o.Validate(), "dose = 30: every entry must be in [0, set_size = 20]");
  o = CaseStudyOptions{};
  o.replicates = 0;
  EXPECT_EQ(o.Validate(), "replicates = 0: must be in [1, 1000]");
  o = CaseStudyOptions{};
  o.holdout_high = 20;
  o.holdout_low = 80;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.Holdout().high, 20);
  EXPECT_EQ(o.Holdout().low, 80);
}

TEST(ProtocolTest, SetsHaveTheirSizesAndComeFromThePool) {
  const StudyInputs in = Inputs();
  const std::vector<FineTuneJob> jobs = PlanJobs(in, Small());
  const std::set<std::string> pool(in.split.pool.begin(), in.split.pool.end());
  ASSERT_EQ(in.split.pool.size(), 24u);
  for (const FineTuneJob& j : jobs) {
    for (const std::string& id : j.scenes) EXPECT_TRUE(pool.count(id)) << j.model << " " << id;
    EXPECT_EQ(std::set<std::string>(j.scenes.begin(), j.scenes.end()).size(), j.scenes.size());
  }
  // High: the pool's 4 flagged scenes topped up by rank with the next one.
  const FineTuneJob& high = Job(jobs, "high-s1");
  EXPECT_EQ(high.scenes,
            std::vector<std::string>(in.split.pool.begin(), in.split.pool.begin() + 5));
  EXPECT_EQ(Job(jobs, "high-s2").scenes, high.scenes);  // seed-independent
  // Flagged only: the 4 flagged scenes left in the pool (6 flagged - 2 held out).
  EXPECT_EQ(Job(jobs, "high-flagged-s1").scenes.size(), 4u);
  // Low: the 5 lowest.
  EXPECT_EQ(Job(jobs, "low-s1").scenes,
            std::vector<std::string>(in.split.pool.end() - 5, in.split.pool.end()));
  // Random: 5, re-drawn per seed.
  EXPECT_EQ(Job(jobs, "random-s1").scenes.size(), 5u);
  EXPECT_NE(Job(jobs, "random-s1").scenes, Job(jobs, "random-s2").scenes);
  // All: the whole pool.
  EXPECT_EQ(Job(jobs, "all-s1").scenes, in.split.pool);
  // WstReg: the 5 first of the WstReg order (here the pool reversed), in pool order.
  EXPECT_EQ(Job(jobs, "wstreg-s1").scenes, Job(jobs, "low-s1").scenes);
  EXPECT_EQ(Job(jobs, "high-div-s1").loss, "pred,div");
  EXPECT_EQ(Job(jobs, "high-col-div-s1").loss, "pred,div,ec");
  // Dose 2: the 2 highest plus 3 random others; doses 0 and 5 are Random and High.
  const FineTuneJob& dose = Job(jobs, "dose02-s1");
  EXPECT_EQ(dose.dose, 2);
  EXPECT_EQ(dose.method, "High 2 + Random 3");
  ASSERT_EQ(dose.scenes.size(), 5u);
  EXPECT_EQ(dose.scenes[0], in.split.pool[0]);
  EXPECT_EQ(dose.scenes[1], in.split.pool[1]);
  EXPECT_EQ(
      std::count_if(jobs.begin(), jobs.end(), [](const FineTuneJob& j) { return j.dose == 0; }), 0);
  // 5 main methods x 2 seeds + 3 ablations + 1 dose x 2 seeds.
  EXPECT_EQ(jobs.size(), 15u);
}

TEST(ProtocolTest, PlanningIsDeterministicAndDrawnAllSetsHaveTheirSize) {
  CaseStudyOptions o = Small();
  o.all_size = 10;
  const std::vector<FineTuneJob> a = PlanJobs(Inputs(), o), b = PlanJobs(Inputs(), o);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].model, b[i].model);
    EXPECT_EQ(a[i].scenes, b[i].scenes);
  }
  EXPECT_EQ(Job(a, "all-s1").scenes.size(), 10u);
  EXPECT_NE(Job(a, "all-s1").scenes, Job(a, "all-s2").scenes);
}

TEST(ProtocolTest, FlaggedVariantIsDroppedWhenItEqualsHigh) {
  CaseStudyOptions o = Small();
  o.set_size = 3;  // the pool holds 4 flagged scenes: High is all flagged
  o.dose = {0, 3};
  const std::vector<FineTuneJob> jobs = PlanJobs(Inputs(), o);
  EXPECT_TRUE(std::none_of(jobs.begin(), jobs.end(),
                           [](const FineTuneJob& j) { return j.method == kHighFlagged; }));
}

TEST(ProtocolTest, SetsLargerThanThePoolAreRefused) {
  CaseStudyOptions o = Small();
  o.set_size = 25;
  o.dose = {0};
  EXPECT_THROW(PlanJobs(Inputs(), o), InvalidInput);
}

}  // namespace
}  // namespace hindsight::casestudy
