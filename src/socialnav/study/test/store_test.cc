#include "socialnav/study/store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/test/error_of.h"
#include "driving/io/store.h"
#include "socialnav/study/deployments.h"
#include "socialnav/study/test/temp_dir.h"
#include "socialnav/world/rule_based.h"

namespace hindsight::socialnav::study {
namespace {

namespace fs = std::filesystem;
using ::hindsight::testing::ErrorOf;
using ::testing::HasSubstr;
using Mode = SocialNavStore::Mode;

class StoreTest : public testing::TempDirTest {
 protected:
  // The three cases and two random deployments of the rule planner.
  static const std::vector<SocialNavDeployment>& Deployments() {
    static const std::vector<SocialNavDeployment> all = [] {
      const socialnav::SocialNavRuleSampler planner;
      std::vector<DeploymentSetup> setups = CaseSetups(1);
      for (DeploymentSetup& s : RandomSetups(2, 1)) setups.push_back(std::move(s));
      return DeployAll(planner, "socialnav-rules", setups, 30, 1, nullptr);
    }();
    return all;
  }
};

TEST_F(StoreTest, DeploymentsRoundTripInInsertionOrder) {
  {
    SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
    EXPECT_EQ(store.size(), 0u);
    EXPECT_EQ(store.Planner(), std::nullopt);
    store.Put(Deployments());
  }
  const SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kReadOnly);
  EXPECT_EQ(store.size(), 5u);
  EXPECT_EQ(store.Ids(),
            (std::vector<std::string>{"case-nominal", "case-harmless-misprediction",
                                      "case-close-proximity", "random-0000", "random-0001"}));
  EXPECT_EQ(store.Planner(), "socialnav-rules");
  EXPECT_TRUE(store.Has("random-0001"));
  EXPECT_FALSE(store.Has("random-0002"));
  const std::vector<SocialNavDeployment> all = store.GetAll();
  for (std::size_t i = 0; i < all.size(); ++i)
    EXPECT_EQ(DeploymentToJson(all[i]), DeploymentToJson(Deployments()[i]));
  EXPECT_EQ(store.GetJson("case-nominal"), DeploymentToJson(Deployments()[0]));
  EXPECT_THAT(ErrorOf([&] { store.Get("nosuch"); }),
              HasSubstr("sn.db: no deployment \"nosuch\" in the store"));
}

TEST_F(StoreTest, ADuplicateIdIsRefusedUnlessReplacedWhichKeepsItsPosition) {
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  store.Put(Deployments());
  EXPECT_THAT(ErrorOf([&] {
                store.Put({&Deployments()[1], 1});
              }),
              HasSubstr("deployment \"case-harmless-misprediction\" is already stored"));
  const std::vector<SocialNavDeployment> twice{Deployments()[0], Deployments()[0]};
  SocialNavStore other = SocialNavStore::Open(Path("other.db"), Mode::kCreate);
  EXPECT_THAT(ErrorOf([&] { other.Put(twice); }), HasSubstr("is given twice"));
  EXPECT_EQ(other.size(), 0u);  // nothing landed

  SocialNavDeployment changed = Deployments()[1];
  changed.seed += 1;  // not a derived field: still valid
  store.Put({&changed, 1}, /*replace=*/true);
  EXPECT_EQ(store.Ids()[1], "case-harmless-misprediction");
  EXPECT_EQ(store.Get("case-harmless-misprediction").seed, changed.seed);
  EXPECT_EQ(store.size(), 5u);
}

TEST_F(StoreTest, AStoreHoldsOnePlannersDeployments) {
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  store.Put({&Deployments()[0], 1});
  SocialNavDeployment other = Deployments()[1];
  other.planner_spec = "vqvae:model.pt";
  EXPECT_THAT(ErrorOf([&] {
                store.Put({&other, 1});
              }),
              HasSubstr("is of planner \"vqvae:model.pt\", the store's deployments of planner "
                        "\"socialnav-rules\""));
}

TEST_F(StoreTest, AnInvalidDeploymentIsRefusedBeforeAnythingIsWritten) {
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  std::vector<SocialNavDeployment> batch = Deployments();
  batch[3].context.behaviour_cue = 2.0;
  EXPECT_THAT(ErrorOf([&] { store.Put(batch); }),
              HasSubstr("deployment \"random-0000\": context.behaviour_cue = 2"));
  EXPECT_EQ(store.size(), 0u);
}

TEST_F(StoreTest, OpenErrorsSayWhatIsWrong) {
  EXPECT_THROW(SocialNavStore::Open(Path("missing.db"), Mode::kReadOnly), IoError);
  EXPECT_THAT(ErrorOf([&] { SocialNavStore::Open(Path("missing.db"), Mode::kReadWrite); }),
              HasSubstr("missing.db: no such store file"));
  EXPECT_FALSE(fs::exists(Path("missing.db")));  // a read open creates nothing
  std::ofstream(Path("garbage.db")) << "this is not a database, it is a text file of some length "
                                       "that SQLite will not take for a header";
  const std::string garbage =
      ErrorOf([&] { SocialNavStore::Open(Path("garbage.db"), Mode::kReadOnly); });
  EXPECT_THAT(garbage, HasSubstr("garbage.db: not a hindsight socialnav store ("));
  EXPECT_THROW(SocialNavStore::Open(Path("garbage.db"), Mode::kReadOnly), InvalidInput);
  DeploymentStore::Open(Path("driving.db"), DeploymentStore::Mode::kCreate);
  EXPECT_THAT(ErrorOf([&] { SocialNavStore::Open(Path("driving.db"), Mode::kReadOnly); }),
              HasSubstr("driving.db: not a hindsight socialnav store (format = "
                        "'hindsight.store/1', expected 'hindsight.socialnav-store/1')"));
  std::ofstream(Path("empty.db")).flush();
  EXPECT_THAT(ErrorOf([&] { SocialNavStore::Open(Path("empty.db"), Mode::kReadOnly); }),
              HasSubstr("not a hindsight socialnav store (no meta table)"));
  EXPECT_EQ(SocialNavStore::Open(Path("empty.db"), Mode::kCreate).size(), 0u);  // created in it
  EXPECT_THROW(SocialNavStore::Open(dir_, Mode::kCreate), IoError);
}

TEST_F(StoreTest, AReadOnlyStoreRefusesWrites) {
  SocialNavStore::Open(Path("sn.db"), Mode::kCreate);
  SocialNavStore store = SocialNavStore::Open(Path("sn.db"), Mode::kReadOnly);
  EXPECT_THROW(store.Put({&Deployments()[0], 1}), IoError);
}

}  // namespace
}  // namespace hindsight::socialnav::study
