#include "driving/io/score_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "core/test/error_of.h"
#include "driving/io/fdr_file.h"

namespace hindsight {
namespace {

using testing::ErrorOf;

using ::testing::HasSubstr;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ScoreTable SmallTable() {
  ScoreTable t;
  t.params.source = "runs/store with space.db";
  t.columns = {columns::kReplans, columns::kGrmAvg, columns::kAdeAvg};
  t.scenes = {"truck-0007", "odd,\"id\""};
  t.values = {40, 0.1 / 3.0, kNaN, 12, 0.56, 1e-300};
  return t;
}

StepTable SmallSteps() {
  StepTable t;
  t.columns = {columns::kGrmAvg, columns::kRmAvg};
  t.scenes = {"a", "a", "b"};
  t.replan = {0, 1, 0};
  t.step = {5, 15, 5};
  t.values = {0.25, kNaN, 1.0 / 7.0, 2.5, -0.0, 3};
  return t;
}

TEST(ScoreFilesTest, CsvHasTheDocumentedShape) {
  const std::string csv = ScoreTableToCsv(SmallTable());
  EXPECT_THAT(csv, ::testing::StartsWith(
                       "# hindsight.scores/1 beta=1 min_k=5 trfd_p=0.2 metrics=grm,rm,ade,fde,trfd "
                       "source=runs/store with space.db\nscene,replans,grm_avg,ade_avg\n"
                       "truck-0007,40,0.03333333333333333,\n"));
  EXPECT_THAT(csv, HasSubstr("\"odd,\"\"id\"\"\",12,0.56,1e-300\n"));
}

TEST(ScoreFilesTest, CsvAndJsonRoundTrip) {
  const ScoreTable t = SmallTable();
  EXPECT_EQ(ParseScoreTableCsv(ScoreTableToCsv(t), "mem"), t);
  EXPECT_EQ(ParseScoreTableJson(ScoreTableToJson(t), "mem"), t);
  EXPECT_EQ(ScoreTableToCsv(ParseScoreTableCsv(ScoreTableToCsv(t), "mem")), ScoreTableToCsv(t));
}

TEST(ScoreFilesTest, StepTablesRoundTripWithParams) {
  ScoreParams params;
  params.beta = 2.5;
  const StepTable t = SmallSteps();
  for (bool csv : {true, false}) {
    ScoreParams back_params;
    const StepTable back =
        csv ? ParseStepTableCsv(StepTableToCsv(t, params), "mem", &back_params)
            : ParseStepTableJson(StepTableToJson(t, params), "mem", &back_params);
    EXPECT_EQ(back_params, params);
    EXPECT_EQ(back.scenes, t.scenes);
    EXPECT_EQ(back.replan, t.replan);
    EXPECT_EQ(back.step, t.step);
    ASSERT_EQ(back.values.size(), t.values.size());
    for (std::size_t i = 0; i < t.values.size(); ++i)
      if (std::isnan(t.values[i]))
        EXPECT_TRUE(std::isnan(back.values[i]));
      else
        EXPECT_EQ(back.values[i], t.values[i]);
  }
  EXPECT_THAT(StepTableToCsv(t, params),
              HasSubstr("\nscene,replan,step,grm_avg,rm_avg\na,0,5,0.25,\n"));
}

TEST(ScoreFilesTest, FilesAreChosenByExtension) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto stem = "hindsight-scores-" + std::to_string(::getpid());
  for (const char* ext : {".csv", ".json"}) {
    const auto path = dir / (stem + ext);
    WriteScoreTable(SmallTable(), path);
    EXPECT_EQ(ReadScoreTable(path), SmallTable());
    std::filesystem::remove(path);
  }
  EXPECT_THAT(ErrorOf([&] { WriteScoreTable(SmallTable(), dir / (stem + ".txt")); }),
              HasSubstr("unknown score file extension \".txt\": must be .csv or .json"));
  EXPECT_THROW(ReadScoreTable(dir / "nonexistent-scores.csv"), IoError);
}

// Regression (issue 14): deep nesting in a scores JSON (its params) killed
// mine/compare with SIGSEGV.
TEST(ScoreFilesTest, RefusesDeeplyNestedJsonWithOneLine) {
  std::string text = ScoreTableToJson(SmallTable());
  const std::size_t params = text.find("\"params\":");
  ASSERT_NE(params, std::string::npos);
  text.insert(params, "\"deep\":" + std::string(100000, '[') + std::string(100000, ']') + ",");
  EXPECT_EQ(ErrorOf([&] { ParseScoreTableJson(text, "s.json"); }),
            "s.json: JSON nested deeper than 64 levels: no hindsight format nests that deep");
}

TEST(ScoreFilesTest, RejectsMalformedCsvNamingLineAndColumn) {
  const std::string good = ScoreTableToCsv(SmallTable());
  EXPECT_THAT(
      ErrorOf([&] { ParseScoreTableCsv("scene,a\nx,1\n", "s.csv"); }),
      HasSubstr("s.csv:1: first line = \"scene,a\": must start with \"# hindsight.scores/1\""));
  std::string bad = good;
  bad.replace(bad.find("0.56"), 4, "high");
  EXPECT_THAT(ErrorOf([&] { ParseScoreTableCsv(bad, "s.csv"); }),
              HasSubstr("s.csv:4: column grm_avg = \"high\": must be a finite number or empty"));
  EXPECT_THAT(ErrorOf([&] { ParseScoreTableCsv(good + "extra,1\n", "s.csv"); }),
              HasSubstr("s.csv:5: 2 fields: the header has 4"));
  bad = good;
  bad.replace(bad.find("\nscene,"), 7, "\nname,");
  EXPECT_THAT(ErrorOf([&] { ParseScoreTableCsv(bad, "s.csv"); }),
              HasSubstr("s.csv:2: header column 1 = \"name\": must be \"scene\""));
  EXPECT_THAT(ErrorOf([&] { ParseScoreTableCsv("", "s.csv"); }), HasSubstr("s.csv: empty file"));
}

TEST(ScoreFilesTest, RejectsMalformedJsonNamingTheField) {
  EXPECT_THAT(ErrorOf([&] { ParseScoreTableJson("{\"format\":\"x\"}", "s.json"); }),
              HasSubstr("s.json: format = \"x\": must be \"hindsight.scores/1\""));
  std::string bad = ScoreTableToJson(SmallTable());
  bad.replace(bad.find("0.56"), 4, "\"hi\"");
  EXPECT_THAT(ErrorOf([&] { ParseScoreTableJson(bad, "s.json"); }),
              HasSubstr("s.json: scenes[1].values.grm_avg = \"hi\": must be a number or null"));
  EXPECT_THAT(ErrorOf([&] { ParseScoreTableJson("{", "s.json"); }),
              HasSubstr("s.json: not valid JSON"));
}

// Fuzz finding (issue 14): a JSON table with a line break in a scene id was
// read, then refused when written (with the id quoted raw over two lines).
// A table the readers accept can always be written again.
TEST(ScoreFilesTest, RefusesWhatCouldNotBeWrittenAgain) {
  std::string bad = ScoreTableToJson(SmallTable());
  bad.replace(bad.find("truck-0007"), 10, "truck\\n0007");
  EXPECT_EQ(ErrorOf([&] { ParseScoreTableJson(bad, "s.json"); }),
            "s.json: scene id \"truck\\n0007\" contains a control character (a line break, a "
            "tab)");
  std::string comma = ScoreTableToJson(SmallTable());
  for (std::size_t at; (at = comma.find("\"grm_avg\"")) != std::string::npos;)
    comma.replace(at, 9, "\"grm,avg\"");
  EXPECT_THAT(ErrorOf([&] { ParseScoreTableJson(comma, "s.json"); }),
              HasSubstr("s.json: column name \"grm,avg\" must be printable without ','"));
  // Fuzz finding: a column name with a line break in "columns" reached a
  // message about a row's values before the end-of-read check.
  std::string broken = ScoreTableToJson(SmallTable());
  broken.replace(broken.find("\"grm_avg\""), 9, "\"grm\\navg\"");
  EXPECT_EQ(ErrorOf([&] { ParseScoreTableJson(broken, "s.json"); }),
            "s.json: column name \"grm\\navg\" must be printable without ',' or '\"'");
  // Fuzz finding: a column named twice read as two columns, then wrote one.
  std::string twice = ScoreTableToJson(SmallTable());
  twice.replace(twice.find("\"ade_avg\""), 9, "\"grm_avg\"");
  EXPECT_EQ(ErrorOf([&] { ParseScoreTableJson(twice, "s.json"); }),
            "s.json: column \"grm_avg\" appears twice");
  EXPECT_THAT(
      ErrorOf([&] { ParseScoreTableCsv("# hindsight.scores/1\nscene,a,a\nx,1,2\n", "s.csv"); }),
      HasSubstr("column \"a\" appears twice"));
  ScoreTable tab = SmallTable();
  tab.scenes[0] = "a\tb";
  EXPECT_THAT(ErrorOf([&] { ScoreTableToCsv(tab); }),
              HasSubstr("score table: scene id \"a\\tb\" contains a control character"));
}

TEST(ScoreFilesTest, RefusesToWriteInfinity) {
  ScoreTable t = SmallTable();
  t.values[1] = std::numeric_limits<double>::infinity();
  EXPECT_THAT(ErrorOf([&] { ScoreTableToCsv(t); }),
              HasSubstr("scene \"truck-0007\" column grm_avg = inf: values must be finite or NaN"));
}

}  // namespace
}  // namespace hindsight

namespace hindsight {
namespace {

FdrFile SmallFdrFile() {
  FdrFile f;
  f.column = "grm_avg";
  f.q = 0.1;
  f.m = 2;
  f.n_ref = 19;
  f.k = 1;
  f.p_cutoff = 0.05;
  f.score_cutoff = 0.19;
  f.scores = "runs/scores with space.csv";
  f.reference = "ref.csv";
  f.rows = {{"odd,\"id\"", 0.5, 0.05, 0.05, true, 0.1},
            {"low-0001", 0.01, 1.0, 0.1, false, 1.0},
            {"none-0002", kNaN, kNaN, kNaN, false, kNaN}};
  return f;
}

TEST(FdrFileTest, RoundTripsAndReadsAsCsv) {
  const FdrFile f = SmallFdrFile();
  const std::string csv = FdrFileToCsv(f);
  EXPECT_THAT(csv, HasSubstr("# hindsight.fdr/1 column=grm_avg q=0.1 m=2 n_ref=19 k=1 "
                             "p_cutoff=0.05 score_cutoff=0.19\n# scores: runs/scores with "
                             "space.csv\n# reference: ref.csv\nscene,score,p,bh_threshold,"
                             "flagged,q_value\n\"odd,\"\"id\"\"\",0.5,0.05,0.05,1,0.1\n"));
  EXPECT_THAT(csv, HasSubstr("\nnone-0002,,,,0,\n"));
  const FdrFile back = ParseFdrFileCsv(csv, "p.csv");
  EXPECT_EQ(back.column, "grm_avg");
  EXPECT_EQ(back.k, 1u);
  EXPECT_EQ(back.scores, f.scores);
  EXPECT_EQ(back.reference, f.reference);
  ASSERT_EQ(back.rows.size(), 3u);
  EXPECT_EQ(back.rows[0].scene, "odd,\"id\"");
  EXPECT_TRUE(back.rows[0].flagged);
  EXPECT_TRUE(std::isnan(back.rows[2].p));
  EXPECT_EQ(FdrFileToCsv(back), csv);
  FdrFile all = f;
  all.score_cutoff = -std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isinf(ParseFdrFileCsv(FdrFileToCsv(all), "p.csv").score_cutoff));
}

TEST(FdrFileTest, RefusesMalformedFiles) {
  const std::string csv = FdrFileToCsv(SmallFdrFile());
  std::string bad_p = csv;
  bad_p.replace(bad_p.find(",0.05,0.05,1"), 12, ",1.5,0.05,1");
  EXPECT_THAT(ErrorOf([&] { ParseFdrFileCsv(bad_p, "p.csv"); }),
              HasSubstr("p.csv:5: column p = \"1.5\": must be a number in [0, 1] or empty"));
  std::string bad_k = csv;
  bad_k.replace(bad_k.find("k=1"), 3, "k=2");
  EXPECT_THAT(ErrorOf([&] { ParseFdrFileCsv(bad_k, "p.csv"); }),
              HasSubstr("k = 2 on the first line, but 1 rows are flagged"));
  EXPECT_THAT(ErrorOf([&] { ParseFdrFileCsv("# hindsight.scores/1\n", "p.csv"); }),
              HasSubstr("must start with \"# hindsight.fdr/1\""));
  EXPECT_THAT(
      ErrorOf([&] { ParseFdrFileCsv("# hindsight.fdr/1 column=x q=0.1\nscene,p\n", "p.csv"); }),
      HasSubstr("p.csv:2: header"));
  EXPECT_THAT(ErrorOf([&] { ReadFdrFile("p.json"); }), HasSubstr("must end in .csv"));
}

}  // namespace
}  // namespace hindsight
