// End-to-end tests of the `hindsight` command-line tool: each test runs the
// real binary (HINDSIGHT_CLI) in a fresh temporary directory and checks its
// standard output, standard error, exit code and the files it writes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "apps/hindsight/test/cli_harness.h"

namespace hindsight {
namespace {

namespace fs = std::filesystem;
using namespace cli_harness;
using nlohmann::json;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::EndsWith;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// The hand-written scene of the docs, the base every bad input is made from.
json MinimalScene() {
  return json::parse(ReadFile(SourcePath("docs/examples/minimal_scene.json")));
}

class CliTest : public CliFixture {
 protected:
  // The scene ids of a store, through `export` to standard output.
  std::vector<std::string> StoreSceneIds(const std::string& store) const {
    const RunResult r = RunOk({"export", store});
    std::vector<std::string> ids;
    for (const auto& line : Lines(r.out)) ids.push_back(json::parse(line).at("scene"));
    return ids;
  }
};

// A score CSV: comment line, header, rows.
struct Csv {
  std::string comment;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};
Csv ParseCsv(const std::string& text) {
  Csv csv;
  const auto lines = Lines(text);
  EXPECT_GE(lines.size(), 2u);
  if (lines.size() < 2) return csv;
  csv.comment = lines[0];
  csv.header = Split(lines[1], ',');
  for (std::size_t i = 2; i < lines.size(); ++i) csv.rows.push_back(Split(lines[i], ','));
  return csv;
}

// ---------------------------------------------------------------------------
// The workflow of the README: example -> score -> mine -> compare.

TEST_F(CliTest, ExampleScoreMineCompareWorkflow) {
  const RunResult example = RunOk({"example", "--out", "demo.db"});
  EXPECT_THAT(example.err, HasSubstr("example: wrote 8 scenes to demo.db"));
  ASSERT_TRUE(fs::exists(Path("demo.db")));

  // score: a table with a header and one row per scene, and the CSV.
  const RunResult score = RunOk({"score", "demo.db", "--out", "scores.csv"});
  EXPECT_THAT(score.err, HasSubstr("score: 8 scenes"));
  EXPECT_THAT(score.err, HasSubstr("table in scores.csv"));
  const auto table = Lines(score.out);
  ASSERT_EQ(table.size(), 9u) << score.out;
  const Csv csv = ParseCsv(ReadFile(Path("scores.csv")));
  EXPECT_THAT(csv.comment, StartsWith("# hindsight.scores/1 beta=1 min_k=5 trfd_p=0.2 "
                                      "metrics=grm,rm,ade,fde,trfd source=demo.db"));
  EXPECT_THAT(csv.header,
              ElementsAre("scene", "replans", "grm_avg", "grm_wst", "rm_avg", "rm_wst", "ade_avg",
                          "ade_wst", "minade_avg", "minade_wst", "fde_avg", "fde_wst", "minfde_avg",
                          "minfde_wst", "trfd_maxq", "trfd_flag"));
  EXPECT_EQ(Words(table[0]), csv.header) << "printed and written columns differ";
  ASSERT_EQ(csv.rows.size(), 8u);
  const std::vector<std::string> ids = StoreSceneIds("demo.db");
  for (std::size_t i = 0; i < 8; ++i) {
    const auto cells = Words(table[i + 1]);
    ASSERT_EQ(cells.size(), csv.header.size()) << table[i + 1];
    EXPECT_EQ(cells[0], ids[i]) << "rows follow the store's order";
    EXPECT_EQ(csv.rows[i][0], ids[i]);
    EXPECT_EQ(cells[1], "21") << "10 s at 0.1 s, a replan every 5 steps: steps 0, 5, ..., 100";
    ASSERT_EQ(csv.rows[i].size(), csv.header.size());
  }

  // mine --top 0.25 of 8 scenes: ceil(2) = 2, by grm_avg descending.
  const int grm = csv.Column("grm_avg");
  std::vector<std::pair<double, std::string>> by_grm;
  for (const auto& row : csv.rows) by_grm.emplace_back(-std::stod(row[grm]), row[0]);
  std::sort(by_grm.begin(), by_grm.end());
  const RunResult mine = RunOk({"mine", "scores.csv", "--metric", "grm", "--top", "0.25"});
  const auto mined = Lines(mine.out);
  ASSERT_EQ(mined.size(), 3u) << mine.out;
  EXPECT_THAT(Words(mined[0]), ElementsAre("rank", "scene", "grm_avg"));
  EXPECT_EQ(Words(mined[1])[0], "1");
  EXPECT_EQ(Words(mined[1])[1], by_grm[0].second);
  EXPECT_EQ(Words(mined[2])[0], "2");
  EXPECT_EQ(Words(mined[2])[1], by_grm[1].second);
  EXPECT_GE(std::stod(Words(mined[1])[2]), std::stod(Words(mined[2])[2]));
  EXPECT_THAT(mine.err, HasSubstr("mine: 2 of 8 scored scenes by grm_avg (--top 0.25)"));

  // mine --top 2 --out: the same two ids, one per line.
  RunOk({"mine", "scores.csv", "--top", "2", "--out", "list.txt"});
  EXPECT_EQ(ReadFile(Path("list.txt")), by_grm[0].second + "\n" + by_grm[1].second + "\n");

  // compare: set sizes, then the overlap matrix with a diagonal of 1.00.
  const RunResult compare = RunOk({"compare", "scores.csv", "--top", "0.25"});
  const auto lines = Lines(compare.out);
  const auto overlap = std::find(lines.begin(), lines.end(), "Overlap |row n col| / |row|");
  ASSERT_NE(overlap, lines.end()) << compare.out;
  const std::vector<std::string> metrics{"grm", "rm", "ade", "fde", "minade", "minfde", "trfd"};
  ASSERT_GT(lines.end() - overlap, 1 + static_cast<long>(metrics.size()));
  const auto header = Words(*(overlap + 1));
  ASSERT_EQ(header.size(), metrics.size() + 1);
  EXPECT_EQ(header[0], "metric");
  EXPECT_EQ(std::vector<std::string>(header.begin() + 1, header.end()), metrics);
  // TRFD's set is the flagged scenes, not a --top count (an empty set has "-").
  std::size_t flagged = 0;
  for (const auto& row : csv.rows) flagged += row[csv.Column("trfd_flag")] == "1";
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    const auto row = Words(*(overlap + 2 + static_cast<long>(i)));
    ASSERT_EQ(row.size(), metrics.size() + 1);
    EXPECT_EQ(row[0], metrics[i]);
    const bool empty = metrics[i] == "trfd" && flagged == 0;
    EXPECT_EQ(row[i + 1], empty ? "-" : "1.00") << "diagonal of " << metrics[i];
  }
  // The set sizes precede the matrix: ceil(0.25 x 8) = 2 for ranking metrics.
  std::map<std::string, std::string> sizes;
  for (auto it = lines.begin(); it != overlap; ++it) {
    const auto words = Words(*it);
    if (words.size() == 2) sizes[words[0]] = words[1];
  }
  for (const auto& m : metrics) {
    EXPECT_EQ(sizes[m], m == "trfd" ? std::to_string(flagged) : "2") << m;
  }
  EXPECT_THAT(compare.out, HasSubstr("Spearman rank correlation"));
}

TEST_F(CliTest, ScoresTheHandWrittenSceneOfTheDocs) {
  const std::string scene = SourcePath("docs/examples/minimal_scene.json");
  const RunResult r = RunOk({"score", scene, "--out", "minimal.json"});
  const auto lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 2u) << r.out;
  const auto row = Words(lines[1]);
  ASSERT_GE(row.size(), 2u);
  EXPECT_EQ(row[0], "minimal-0001");
  EXPECT_EQ(row[1], "2");
  const json scores = json::parse(ReadFile(Path("minimal.json")));
  EXPECT_EQ(scores.at("format"), "hindsight.scores/1");
  ASSERT_EQ(scores.at("scenes").size(), 1u);
  EXPECT_EQ(scores.at("scenes")[0].at("scene"), "minimal-0001");
}

// ---------------------------------------------------------------------------
// Getting logs in and out.

TEST_F(CliTest, CheckSaysIntactOrListsOneLinePerProblem) {
  RunOk({"example", "--out", "s.db", "--scenes", "3"});
  const RunResult ok = RunOk({"check", "s.db"});
  EXPECT_THAT(ok.err, HasSubstr("check: s.db: 3 scenes, 3 verified against their digest: intact"));
  // A truncated BLOB: the scene no longer reads back (the cause is named).
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(Path("s.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "UPDATE replans SET candidates = substr(candidates, 1, 16) WHERE rowid = "
                         "(SELECT min(rowid) FROM replans)",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  const RunResult bad = Run({"check", "s.db"});
  EXPECT_EQ(bad.exit_code, kInvalidInput) << bad.err;
  EXPECT_THAT(bad.err, HasSubstr("hindsight: check: s.db: corrupt store (scene \"cruise-0000\""));
  EXPECT_THAT(bad.err, HasSubstr("check: s.db: 3 scenes, 2 verified against their digest: 1 "
                                 "problem(s)"));
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 2) << bad.err;
  ExpectOneLineError(Run({"check", "missing.db"}), kIoError, {"missing.db"});
}

TEST_F(CliTest, ExportImportExportIsByteIdentical) {
  RunOk({"example", "--out", "demo.db", "--scenes", "5"});
  RunOk({"export", "demo.db", "--out", "a.jsonl"});
  const RunResult import = RunOk({"import", "a.jsonl", "--store", "b.db"});
  EXPECT_THAT(import.err, HasSubstr("import: 5 scenes added to b.db, 0 already there"));
  RunOk({"export", "b.db", "--out", "b.jsonl"});
  const std::string a = ReadFile(Path("a.jsonl")), b = ReadFile(Path("b.jsonl"));
  EXPECT_EQ(Lines(a).size(), 5u);
  EXPECT_TRUE(a == b) << "export -> import -> export changed the bytes";
  // Standard output (the default --out -) carries the same bytes.
  EXPECT_TRUE(RunOk({"export", "b.db"}).out == a);
  // A rerun of the import skips what is there.
  EXPECT_THAT(RunOk({"import", "a.jsonl", "--store", "b.db"}).err,
              HasSubstr("0 scenes added to b.db, 5 already there (skipped)"));
  // The JSON Lines example equals the store's export.
  RunOk({"example", "--out", "c.jsonl", "--scenes", "5"});
  EXPECT_TRUE(ReadFile(Path("c.jsonl")) == a);
}

TEST_F(CliTest, ExportsOneSceneAsASingleJsonDocument) {
  RunOk({"example", "--out", "demo.db", "--scenes", "4"});
  RunOk({"export", "demo.db", "--out", "all.jsonl"});
  const auto all = Lines(ReadFile(Path("all.jsonl")));
  ASSERT_EQ(all.size(), 4u);
  const std::string id = json::parse(all[2]).at("scene");
  const RunResult r = RunOk({"export", "demo.db", "--scene", id, "--out", "one.json"});
  EXPECT_THAT(r.err, HasSubstr("export: wrote 1 scenes to one.json"));
  const json one = json::parse(ReadFile(Path("one.json")));
  EXPECT_EQ(one.at("format"), "hindsight.deployment/1");
  EXPECT_EQ(one.at("scene"), id);
  EXPECT_EQ(one, json::parse(all[2]));
  // ... and it imports back to the same scene, byte for byte.
  RunOk({"import", "one.json", "--store", "one.db"});
  EXPECT_EQ(RunOk({"export", "one.db"}).out, all[2] + "\n");

  // A .json output holds exactly one scene; an unknown scene is an error.
  ExpectOneLineError(Run({"export", "demo.db", "--out", "many.json"}), kInvalidInput,
                     {"many.json", "4 scenes"});
  EXPECT_FALSE(fs::exists(Path("many.json")));
  ExpectOneLineError(Run({"export", "demo.db", "--scene", "no-such-scene", "--out", "x.jsonl"}),
                     kInvalidInput, {"demo.db", "no-such-scene"});
}

TEST_F(CliTest, ExampleStoreResumes) {
  EXPECT_THAT(RunOk({"example", "--out", "s.db", "--scenes", "4"}).err,
              HasSubstr("example: wrote 4 scenes to s.db\n"));
  EXPECT_THAT(RunOk({"example", "--out", "s.db", "--scenes", "6"}).err,
              HasSubstr("example: wrote 2 scenes to s.db (4 already there)"));
  EXPECT_EQ(StoreSceneIds("s.db").size(), 6u);
  // The resumed store holds what a fresh run writes.
  RunOk({"example", "--out", "fresh.db", "--scenes", "6"});
  EXPECT_TRUE(RunOk({"export", "s.db"}).out == RunOk({"export", "fresh.db"}).out);
}

// Regression (issue 14): out of memory aborted with "terminate called ...
// std::bad_alloc" (exit 134) from inside the JSON parser. A 39 MB scene
// parsed under a 100 MiB address-space limit (prlimit, util-linux).
TEST_F(CliTest, OutOfMemoryIsOneLineAndExitOne) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves far more address space than the limit";
#else
  if (std::system("command -v prlimit >/dev/null 2>&1") != 0) GTEST_SKIP() << "no prlimit(1)";
  RunOk({"example", "--out", "big.json", "--scenes", "1", "--candidates", "400", "--horizon", "30",
         "--humans", "12", "--duration", "19.9"});
  const RunResult r =
      RunIn(dir_, {"score", "big.json", "--threads", "1", "--quiet"}, {}, "prlimit --as=104857600");
  ExpectOneLineError(r, kIoError, {"out of memory"});
#endif
}

TEST_F(CliTest, FailedImportLeavesTheStoreUntouched) {
  RunOk({"example", "--out", "s.db", "--scenes", "3"});
  const std::string before_bytes = ReadFile(Path("s.db"));
  const std::string before = RunOk({"export", "s.db"}).out;
  ASSERT_EQ(Lines(before).size(), 3u);

  // good.json is a new scene; bad.json breaks a rule found while parsing, and
  // unknown_reward.json one found only by creating the reward.
  json good = MinimalScene();
  WriteFile(Path("good.json"), good.dump());
  json bad = MinimalScene();
  bad["scene"] = "bad-0001";
  bad["replans"][0]["executed"] = 7;
  WriteFile(Path("bad.json"), bad.dump());
  json unknown_reward = MinimalScene();
  unknown_reward["scene"] = "bad-0002";
  unknown_reward["reward"]["name"] = "no-such-reward";
  WriteFile(Path("unknown_reward.json"), unknown_reward.dump());

  for (const auto& inputs :
       std::vector<std::vector<std::string>>{{"good.json", "bad.json"},
                                             {"bad.json", "good.json"},
                                             {"good.json", "unknown_reward.json"}}) {
    SCOPED_TRACE(inputs[0] + " " + inputs[1]);
    const RunResult r = Run({"import", inputs[0], inputs[1], "--store", "s.db"});
    const bool bad_reward = inputs[1] == "unknown_reward.json";
    ExpectOneLineError(r, kInvalidInput,
                       {bad_reward ? "unknown_reward.json" : "bad.json",
                        bad_reward ? "no-such-reward" : "replans[0].executed = 7"});
    EXPECT_TRUE(ReadFile(Path("s.db")) == before_bytes) << "the store's bytes changed";
    EXPECT_EQ(RunOk({"export", "s.db"}).out, before);
  }
  // Nor is a missing store created.
  ExpectOneLineError(Run({"import", "good.json", "bad.json", "--store", "new.db"}), kInvalidInput,
                     {"bad.json"});
  EXPECT_FALSE(fs::exists(Path("new.db")));

  // The good file alone goes in.
  EXPECT_THAT(RunOk({"import", "good.json", "--store", "s.db"}).err,
              HasSubstr("import: 1 scenes added to s.db"));
  EXPECT_EQ(StoreSceneIds("s.db").size(), 4u);
}

TEST_F(CliTest, ImportRejectsDuplicateSceneIdsAndCountsReplacedScenes) {
  json other = MinimalScene();
  other["scene"] = "other-0001";
  json third = MinimalScene();
  third["scene"] = "third-0001";
  WriteFile(Path("a.jsonl"), MinimalScene().dump() + "\n" + other.dump() + "\n");
  WriteFile(Path("b.jsonl"), third.dump() + "\n" + MinimalScene().dump() + "\n");
  for (const bool replace : {false, true}) {
    std::vector<std::string> args = {"import", "a.jsonl", "b.jsonl", "--store", "s.db"};
    if (replace) args.push_back("--replace");
    ExpectOneLineError(
        Run(args), kInvalidInput,
        {"b.jsonl:2: scene \"minimal-0001\": duplicate scene id (also at a.jsonl:1)"});
    EXPECT_FALSE(fs::exists(Path("s.db"))) << "the store was created";
  }
  // Without the duplicate: a rerun with --replace counts what it replaced.
  WriteFile(Path("b.jsonl"), third.dump() + "\n");
  EXPECT_THAT(RunOk({"import", "a.jsonl", "--store", "s.db"}).err,
              HasSubstr("import: 2 scenes added to s.db, 0 already there (skipped)"));
  EXPECT_THAT(RunOk({"import", "a.jsonl", "b.jsonl", "--store", "s.db", "--replace"}).err,
              HasSubstr("import: 1 scenes added to s.db, 2 already there (replaced)"));
  EXPECT_THAT(StoreSceneIds("s.db"), ElementsAre("minimal-0001", "other-0001", "third-0001"));
}

// ---------------------------------------------------------------------------
// Bad input: one line, the file and field named, the documented exit code.

struct BadScene {
  std::string name;                   // test name suffix
  std::function<std::string()> text;  // the file's content
  std::vector<std::string> needles;   // what the one error line must say
};

std::string Edited(const std::function<void(json&)>& edit) {
  json scene = MinimalScene();
  edit(scene);
  return scene.dump();
}

std::vector<BadScene> BadScenes() {
  return {
      {"WrongFormat",
       [] { return Edited([](json& s) { s["format"] = "hindsight.deployment/0"; }); },
       {"format = \"hindsight.deployment/0\"", "must be \"hindsight.deployment/1\""}},
      {"MissingField",
       [] { return Edited([](json& s) { s.erase("dt_s"); }); },
       {"dt_s", "required"}},
      {"InfiniteNumber",
       [] {
         // nlohmann::json cannot write inf: write a marker and replace it.
         std::string text = Edited([](json& s) { s["states"]["ego"][3][0] = 123456.789; });
         const auto at = text.find("123456.789");
         return text.replace(at, std::string("123456.789").size(), "1e999");
       },
       {"1e999", "finite"}},
      {"NanLiteral",
       [] {
         // What Python's json.dump writes for float("nan").
         std::string text = Edited([](json& s) { s["states"]["a1"][3][2] = 123456.789; });
         const auto at = text.find("123456.789");
         return text.replace(at, std::string("123456.789").size(), "NaN");
       },
       {"scene \"minimal-0001\"", "line 1, column",
        "NaN is not a number in JSON: numbers must be finite"}},
      {"RaggedCandidates",
       [] { return Edited([](json& s) { s["replans"][0]["candidates"][1].erase(4); }); },
       {"replans[0].candidates[1]", "same H"}},
      {"ExecutedOutOfRange",
       [] { return Edited([](json& s) { s["replans"][0]["executed"] = 3; }); },
       {"replans[0].executed = 3", "[0, 3)"}},
      {"PredictionForUnknownAgent",
       [] {
         return Edited([](json& s) {
           s["replans"][0]["predictions"]["ghost"] = s["replans"][0]["predictions"]["a1"];
         });
       },
       {"replans[0].predictions.ghost", "no agent"}},
      {"ReplanStepPastTheEnd",
       [] { return Edited([](json& s) { s["replans"][1]["step"] = 30; }); },
       {"replans[1].step = 30", "must be < 30"}},
      {"TwoEgos",
       [] { return Edited([](json& s) { s["agents"][2]["ego"] = true; }); },
       {"ego", "exactly one"}},
      {"TruncatedJson",
       [] {
         const std::string text = ReadFile(SourcePath("docs/examples/minimal_scene.json"));
         return text.substr(0, text.size() / 2);
       },
       {"not valid JSON", "line"}},
  };
}

void PrintTo(const BadScene& s, std::ostream* os) { *os << s.name; }

class BadSceneTest : public CliTest, public ::testing::WithParamInterface<BadScene> {};

TEST_P(BadSceneTest, ScoreAndImportFailWithOneLine) {
  WriteFile(Path("bad.json"), GetParam().text());
  {
    SCOPED_TRACE("score");
    const RunResult r = Run({"score", "bad.json"});
    ExpectOneLineError(r, kInvalidInput, {"bad.json"});
    for (const auto& needle : GetParam().needles) EXPECT_THAT(r.err, HasSubstr(needle));
  }
  {
    SCOPED_TRACE("import");
    const RunResult r = Run({"import", "bad.json", "--store", "s.db"});
    ExpectOneLineError(r, kInvalidInput, {"bad.json"});
    for (const auto& needle : GetParam().needles) EXPECT_THAT(r.err, HasSubstr(needle));
    EXPECT_FALSE(fs::exists(Path("s.db")));
  }
}

INSTANTIATE_TEST_SUITE_P(Cli, BadSceneTest, ::testing::ValuesIn(BadScenes()),
                         [](const auto& info) { return info.param.name; });

TEST_F(CliTest, NotAStoreIsInvalidInput) {
  WriteFile(Path("notastore.db"), "this is not an SQLite file\n");
  ExpectOneLineError(Run({"score", "notastore.db"}), kInvalidInput,
                     {"notastore.db", "not a hindsight store"});
  ExpectOneLineError(Run({"export", "notastore.db"}), kInvalidInput,
                     {"notastore.db", "not a hindsight store"});
  // An import refuses to write into it, and leaves it alone.
  WriteFile(Path("good.json"), MinimalScene().dump());
  ExpectOneLineError(Run({"import", "good.json", "--store", "notastore.db"}), kInvalidInput,
                     {"notastore.db", "not a hindsight store"});
  EXPECT_EQ(ReadFile(Path("notastore.db")), "this is not an SQLite file\n");
}

TEST_F(CliTest, TruncatedStoreIsInvalidInput) {
  RunOk({"example", "--out", "demo.db", "--scenes", "4"});
  const auto size = fs::file_size(Path("demo.db"));
  fs::resize_file(Path("demo.db"), size / 2);
  ExpectOneLineError(Run({"score", "demo.db"}), kInvalidInput, {"demo.db", "corrupt store"});
  ExpectOneLineError(Run({"export", "demo.db", "--out", "x.jsonl"}), kInvalidInput,
                     {"demo.db", "corrupt store"});
}

TEST_F(CliTest, MissingInputFileIsAnIoError) {
  ExpectOneLineError(Run({"score", "missing.json"}), kIoError, {"missing.json", "cannot open"});
  ExpectOneLineError(Run({"score", "missing.db"}), kIoError, {"missing.db"});
  ExpectOneLineError(Run({"import", "missing.jsonl", "--store", "s.db"}), kIoError,
                     {"missing.jsonl"});
  EXPECT_FALSE(fs::exists(Path("s.db")));
  ExpectOneLineError(Run({"export", "missing.db"}), kIoError, {"missing.db"});
  ExpectOneLineError(Run({"mine", "missing.csv"}), kIoError, {"missing.csv"});
  ExpectOneLineError(Run({"compare", "missing.csv"}), kIoError, {"missing.csv"});
}

// Option values that parse but break a rule are usage errors (exit 2), like
// any bad command line; the message names the option and the value.
TEST_F(CliTest, BadOptionValuesAreUsageErrors) {
  const std::string scene = SourcePath("docs/examples/minimal_scene.json");
  ExpectOneLineError(Run({"score", scene, "--metrics", "grm,nosuch"}), kUsageError,
                     {"--metrics", "nosuch"});
  ExpectOneLineError(Run({"score", scene, "--beta", "-1"}), kUsageError, {"score: --beta -1"});
  ExpectOneLineError(Run({"score", scene, "--out", "scores.txt"}), kUsageError,
                     {"scores.txt", ".csv or .json"});
  ExpectOneLineError(Run({"example", "--out", "x.db", "--candidates", "0"}), kUsageError,
                     {"example: --candidates 0: must be >= 1"});
  // Issue 14: these were accepted (a seed wrapped or saturated to 2^64 - 1,
  // an infinite duration wrote one-row scenes).
  for (const std::string seed : {"18446744073709551616", "1e23", "-1", "2.5", ""}) {
    SCOPED_TRACE("--seed " + seed);
    ExpectOneLineError(Run({"example", "--out", "x.db", "--seed", seed}), kUsageError,
                       {"--seed: got '" + seed + "'; use an integer in [0, 18446744073709551615]"});
    ExpectOneLineError(Run({"simulate", "--out", "x.db", "--seed", seed}), kUsageError,
                       {"--seed: got '" + seed + "'"});
  }
  ExpectOneLineError(Run({"example", "--out", "x.db", "--threads", "-1"}), kUsageError,
                     {"--threads -1: must be >= 0"});
  ExpectOneLineError(Run({"example", "--out", "x.db", "--duration", "inf"}), kUsageError,
                     {"example: --duration inf: must be at most 3600"});
  EXPECT_FALSE(fs::exists(Path("x.db")));

  RunOk({"score", scene, "--out", "scores.csv", "--quiet"});
  for (const std::string top : {"1.0", "0", "-3", "2.5", "abc"}) {
    SCOPED_TRACE("--top " + top);
    ExpectOneLineError(Run({"mine", "scores.csv", "--top", top}), kUsageError,
                       {"--top", "'" + top + "'"});
    ExpectOneLineError(Run({"compare", "scores.csv", "--top", top}), kUsageError,
                       {"--top", "'" + top + "'"});
  }
  ExpectOneLineError(Run({"mine", "scores.csv", "--metric", "nosuch"}), kUsageError,
                     {"nosuch", "not a metric"});
  ExpectOneLineError(Run({"compare", "scores.csv", "--metrics", "grm,nosuch"}), kUsageError,
                     {"--metrics nosuch", "not a metric"});
  ExpectOneLineError(Run({"example", "--out", "x.json", "--scenes", "3"}), kUsageError,
                     {"x.json", "--scenes is 3"});
  // A metric the table was not scored with.
  RunOk({"score", scene, "--metrics", "ade", "--out", "ade.csv", "--quiet"});
  ExpectOneLineError(Run({"mine", "ade.csv", "--metric", "grm"}), kInvalidInput,
                     {"ade.csv", "grm_avg"});
}

// What CLI11 rejects (unknown option, missing argument, value not of the
// option's type or set) is a usage error, exit 2, and never a crash.
TEST_F(CliTest, BadCommandLinesAreUsageErrors) {
  for (const auto& args :
       std::vector<std::vector<std::string>>{{},
                                             {"nosuch"},
                                             {"score"},
                                             {"score", "x.db", "--nosuch"},
                                             {"score", "x.db", "--threads", "two"},
                                             {"mine", "scores.csv", "--aggregate", "median"},
                                             {"example"},
                                             {"import", "a.json"}}) {
    std::string joined;
    for (const auto& a : args) joined += " " + a;
    SCOPED_TRACE("hindsight" + joined);
    const RunResult r = Run(args);
    EXPECT_EQ(r.exit_code, kUsageError) << r.err;
    EXPECT_THAT(r.err, Not(HasSubstr("terminate called")));
    EXPECT_FALSE(r.err.empty());
  }
}

// CLI11's own messages are reformatted as one line with the usual prefix.
TEST_F(CliTest, UsageErrorsAreOneLine) {
  ExpectOneLineError(Run({"score", "x.db", "--nosuch"}), kUsageError, {"--nosuch"});
}

// An unregistered reward found while scoring names the file and the scene.
TEST_F(CliTest, UnknownRewardWhenScoringNamesTheFile) {
  WriteFile(Path("bad.json"), Edited([](json& s) { s["reward"]["name"] = "no-such-reward"; }));
  ExpectOneLineError(Run({"score", "bad.json"}), kInvalidInput, {"bad.json", "no-such-reward"});
}

TEST_F(CliTest, UnknownRewardWhenScoringIsOneLine) {
  WriteFile(Path("bad.json"), Edited([](json& s) { s["reward"]["name"] = "no-such-reward"; }));
  ExpectOneLineError(Run({"score", "bad.json"}), kInvalidInput,
                     {"minimal-0001", "reward.name = \"no-such-reward\""});
}

// ---------------------------------------------------------------------------
// Mining rules, on a hand-written table: NaN is never mined nor counted,
// ties go to the lower scene id, a fraction takes ceil(F x N).

TEST_F(CliTest, MiningRules) {
  WriteFile(Path("hand.csv"),
            "# hindsight.scores/1 beta=1 min_k=5 trfd_p=0.2 metrics=grm source=hand\n"
            "scene,replans,grm_avg,grm_wst\n"
            "c,1,0.5,0.5\n"
            "a,1,0.5,0.5\n"
            "b,1,,\n"
            "d,1,0.1,0.1\n"
            "e,1,0.9,0.2\n");
  auto mined = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args{"mine", "hand.csv", "--out", "ids.txt"};
    args.insert(args.end(), extra.begin(), extra.end());
    RunOk(args);
    return Lines(ReadFile(Path("ids.txt")));
  };
  EXPECT_THAT(mined({"--top", "0.5"}), ElementsAre("e", "a"));       // ceil(0.5 x 4) = 2
  EXPECT_THAT(mined({"--top", "0.6"}), ElementsAre("e", "a", "c"));  // ceil(2.4) = 3
  EXPECT_THAT(mined({"--top", "0.01"}), ElementsAre("e"));           // at least 1
  EXPECT_THAT(mined({"--top", "1"}), ElementsAre("e"));
  EXPECT_THAT(mined({"--top", "10"}), ElementsAre("e", "a", "c", "d"));  // b is NaN
  EXPECT_THAT(mined({"--top", "2", "--aggregate", "worst"}), ElementsAre("a", "c"));
  EXPECT_THAT(RunOk({"mine", "hand.csv", "--top", "10"}).err,
              HasSubstr("mine: 4 of 4 scored scenes by grm_avg (--top 10)"));
}

// ---------------------------------------------------------------------------
// Help, progress, threads.

TEST_F(CliTest, HelpOfEverySubcommandListsItsOptions) {
  const std::map<std::string, std::vector<std::string>> options{
      {"example",
       {"--out", "--scenes", "--duration", "--replan-every", "--candidates", "--horizon",
        "--humans", "--seed", "--threads"}},
      {"import", {"inputs", "--store", "--replace"}},
      {"export", {"store", "--out", "--scene"}},
      {"score",
       {"inputs", "--metrics", "--beta", "--min-k", "--trfd-p", "--threads", "--exact", "--out",
        "--steps", "--quiet", "--closed-loop"}},
      {"mine",
       {"scores", "--metric", "--top", "--aggregate", "--out", "--reference", "--fdr", "--pvalues",
        "--by-template"}},
      {"mine-check",
       {"pool", "--deployment", "--metric", "--aggregate", "--fdr", "--splits", "--test", "--plant",
        "--top", "--seed"}},
      {"compare", {"scores", "--top", "--aggregate", "--metrics"}},
  };
  for (const auto& [command, names] : options) {
    SCOPED_TRACE(command);
    const RunResult r = RunOk({command, "--help"});
    EXPECT_THAT(r.out, HasSubstr("Usage:"));
    for (const auto& name : names) EXPECT_THAT(r.out, HasSubstr(name));
  }
  const RunResult top = RunOk({"--help"});
  for (const auto& [command, names] : options) EXPECT_THAT(top.out, HasSubstr(command));
  EXPECT_THAT(top.out, HasSubstr("Exit codes: 0 ok, 1 I/O error, 2 usage error, 3 invalid input"));
  EXPECT_THAT(RunOk({"--version"}).out, StartsWith("hindsight "));
}

TEST_F(CliTest, ProgressIsQuietWhenStderrIsNotATerminal) {
  const RunResult example = RunOk({"example", "--out", "demo.db", "--scenes", "4"});
  const RunResult score = RunOk({"score", "demo.db", "--quiet"});
  RunOk({"export", "demo.db", "--out", "a.jsonl"});
  const RunResult import = RunOk({"import", "a.jsonl", "--store", "b.db"});
  for (const RunResult* r : {&example, &score, &import}) {
    EXPECT_EQ(r->err.find('\r'), std::string::npos) << r->err;
    EXPECT_EQ(r->err.find('\033'), std::string::npos) << r->err;
    EXPECT_EQ(Lines(r->err).size(), 1u) << "only the summary line: " << r->err;
  }
  EXPECT_THAT(score.err, StartsWith("score: 4 scenes"));
  EXPECT_EQ(score.out, "") << "--quiet prints no table";
}

// With a terminal (a pseudo-terminal from script(1)) the progress line shows.
TEST_F(CliTest, ProgressShowsOnATerminal) {
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "no script(1)";
  RunOk({"example", "--out", "demo.db", "--scenes", "2"});
  const std::string inner = ShellQuote(HINDSIGHT_CLI) + " score demo.db --quiet";
  const std::string command = "cd " + ShellQuote(dir_.string()) + " && script -qc " +
                              ShellQuote(inner) + " /dev/null > tty.txt 2>&1 </dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string tty = ReadFile(Path("tty.txt"));
  if (tty.empty()) GTEST_SKIP() << "script(1) produced no output here";
  EXPECT_THAT(tty, AllOf(HasSubstr("\r\033[Kscore  2/2 scenes"), HasSubstr("done in ")));
}

TEST_F(CliTest, ScoresDoNotDependOnTheThreadCount) {
  RunOk({"example", "--out", "demo.db", "--scenes", "6"});
  RunOk({"score", "demo.db", "--threads", "1", "--out", "a.csv", "--steps", "a_steps.csv",
         "--quiet"});
  RunOk({"score", "demo.db", "--threads", "2", "--out", "b.csv", "--steps", "b_steps.csv",
         "--quiet"});
  RunOk({"score", "demo.db", "--threads", "3", "--out", "c.json", "--quiet"});
  RunOk({"score", "demo.db", "--threads", "1", "--out", "d.json", "--quiet"});
  EXPECT_TRUE(ReadFile(Path("a.csv")) == ReadFile(Path("b.csv")));
  EXPECT_TRUE(ReadFile(Path("a_steps.csv")) == ReadFile(Path("b_steps.csv")));
  EXPECT_TRUE(ReadFile(Path("c.json")) == ReadFile(Path("d.json")));
  EXPECT_EQ(ParseCsv(ReadFile(Path("a.csv"))).rows.size(), 6u);
  const Csv steps = ParseCsv(ReadFile(Path("a_steps.csv")));
  EXPECT_THAT(steps.comment, StartsWith("# hindsight.steps/1"));
  EXPECT_THAT(std::vector<std::string>(steps.header.begin(), steps.header.begin() + 3),
              ElementsAre("scene", "replan", "step"));
  EXPECT_EQ(steps.rows.size(), 6u * 21u);
}

// The float32 kernel's builds (scalar, AVX2, AVX-512) give the same bytes:
// a score table does not depend on the machine it was computed on. Forced
// with HINDSIGHT_SIMD; an ISA this CPU lacks is refused with one line.
TEST_F(CliTest, ScoresAreTheSameBytesOnEveryInstructionSet) {
  RunOk({"example", "--out", "demo.db", "--scenes", "4"});
  std::vector<std::string> ran;
  for (const std::string isa : {"scalar", "avx2", "avx512"}) {
    const RunResult r =
        Run({"score", "demo.db", "--out", isa + ".csv", "--steps", isa + "_steps.csv", "--quiet"},
            {"HINDSIGHT_SIMD=" + isa});
    if (r.exit_code == kUsageError) {  // this CPU cannot run it
      EXPECT_THAT(r.err, HasSubstr("HINDSIGHT_SIMD = \"" + isa + "\": this CPU cannot run it"));
      EXPECT_EQ(Lines(r.err).size(), 1u) << r.err;
      continue;
    }
    ASSERT_EQ(r.exit_code, kOk) << r.err;
    EXPECT_THAT(r.err, HasSubstr("(rewards float32 " + isa + ")"));
    ran.push_back(isa);
    EXPECT_TRUE(ReadFile(Path(isa + ".csv")) == ReadFile(Path("scalar.csv"))) << isa;
    EXPECT_TRUE(ReadFile(Path(isa + "_steps.csv")) == ReadFile(Path("scalar_steps.csv"))) << isa;
  }
  std::string names;
  for (const auto& isa : ran) names += " " + isa;
  std::printf("instruction sets compared:%s\n", names.c_str());
  const RunResult bad = Run({"score", "demo.db", "--quiet"}, {"HINDSIGHT_SIMD=sse9"});
  EXPECT_EQ(bad.exit_code, kUsageError);
  EXPECT_THAT(bad.err, HasSubstr("HINDSIGHT_SIMD = \"sse9\": not an instruction set"));
  // --exact (float64) and --reference agree with the float32 default to 1e-5.
  RunOk({"score", "demo.db", "--exact", "--out", "f64.csv", "--quiet"});
  RunOk({"score", "demo.db", "--reference", "--out", "ref.csv", "--quiet"});
  const Csv f32 = ParseCsv(ReadFile(Path("scalar.csv")));
  for (const std::string other : {"f64.csv", "ref.csv"}) {
    const Csv o = ParseCsv(ReadFile(Path(other)));
    ASSERT_EQ(o.rows.size(), f32.rows.size());
    for (std::size_t i = 0; i < o.rows.size(); ++i)
      for (std::size_t c = 1; c < o.rows[i].size(); ++c) {
        if (o.rows[i][c].empty()) continue;
        const double a = std::stod(f32.rows[i][c]), b = std::stod(o.rows[i][c]);
        EXPECT_LE(std::abs(a - b), 1e-5 * std::max(1.0, std::abs(b))) << other << " " << c;
      }
  }
  EXPECT_EQ(Run({"score", "demo.db", "--exact", "--reference"}).exit_code, kUsageError);
}

TEST_F(CliTest, SimulateScoreMineOnASmallSuiteAndResume) {
  const std::vector<std::string> sim = {"simulate", "--scenes",    "3",  "--duration",
                                        "2",        "--predictor", "cv", "--out",
                                        "d.db",     "--threads",   "2"};
  const RunResult first = RunOk(sim);
  EXPECT_THAT(first.err, HasSubstr("3 simulated, 0 already in the store"));
  EXPECT_THAT(first.out, HasSubstr("with_collision"));  // the per-template summary
  const auto ids = StoreSceneIds("d.db");
  ASSERT_EQ(ids.size(), 3u);
  // Resumable: a rerun skips what is there, and keeps the store as it was.
  const std::string before = ReadFile(Path("d.db"));
  const RunResult again = RunOk(sim);
  EXPECT_THAT(again.err, HasSubstr("0 simulated, 3 already in the store"));
  EXPECT_EQ(ReadFile(Path("d.db")), before);
  // A longer suite adds only the new scenes, after the old ones.
  std::vector<std::string> more = sim;
  more[2] = "5";
  EXPECT_THAT(RunOk(more).err, HasSubstr("2 simulated, 3 already in the store"));
  const auto ids5 = StoreSceneIds("d.db");
  ASSERT_EQ(ids5.size(), 5u);
  EXPECT_TRUE(std::equal(ids.begin(), ids.end(), ids5.begin()));
  // The log carries its closed-loop measures and provenance.
  const json scene = json::parse(Lines(RunOk({"export", "d.db"}).out).at(0));
  EXPECT_TRUE(scene.contains("closed_loop"));
  EXPECT_EQ(scene.at("provenance").at("predictor"), "cv");
  RunOk({"score", "d.db", "--out", "s.csv", "--quiet"});
  RunOk({"mine", "s.csv", "--metric", "grm", "--top", "2", "--out", "ids.txt"});
  EXPECT_EQ(Lines(ReadFile(Path("ids.txt"))).size(), 2u);
}

TEST_F(CliTest, SimulateRefusesToMixPredictorsInOneStore) {
  RunOk({"simulate", "--scenes", "1", "--duration", "1", "--predictor", "cv", "--out", "d.db"});
  const RunResult r =
      Run({"simulate", "--scenes", "1", "--duration", "1", "--predictor", "idm", "--out", "d.db"});
  ExpectOneLineError(r, kInvalidInput, {"was simulated with predictor \"cv\""});
  RunOk({"simulate", "--scenes", "1", "--duration", "1", "--predictor", "idm", "--out", "d.db",
         "--replace"});
  const json scene = json::parse(Lines(RunOk({"export", "d.db"}).out).at(0));
  EXPECT_EQ(scene.at("provenance").at("predictor"), "idm");
}

TEST_F(CliTest, SimulateRejectsBadOptionsBeforeAnyWork) {
  ExpectOneLineError(Run({"simulate", "--predictor", "oracle", "--out", "d.db"}), kUsageError,
                     {"unknown predictor \"oracle\""});
  ExpectOneLineError(Run({"simulate", "--suite", "moon", "--out", "d.db"}), kUsageError, {"moon"});
  ExpectOneLineError(Run({"simulate", "--behavior", "polite", "--out", "d.db"}), kUsageError,
                     {"polite"});
  ExpectOneLineError(Run({"simulate", "--scenes", "0", "--out", "d.db"}), kUsageError, {"scenes"});
  ExpectOneLineError(Run({"simulate", "--replan-period", "0.25", "--out", "d.db"}), kUsageError,
                     {"replan"});
  ExpectOneLineError(Run({"simulate", "--out", "d.json"}), kUsageError, {"--out"});
  EXPECT_FALSE(fs::exists(Path("d.db")));
}

TEST_F(CliTest, CompareListsTheScenesOnlyOneMetricFlags) {
  RunOk({"example", "--out", "demo.db"});
  RunOk({"score", "demo.db", "--out", "s.csv", "--quiet"});
  const auto mined = [&](const std::string& metric) {
    RunOk({"mine", "s.csv", "--metric", metric, "--top", "3", "--out", metric + ".txt"});
    const auto ids = Lines(ReadFile(Path(metric + ".txt")));
    return std::set<std::string>(ids.begin(), ids.end());
  };
  const auto grm = mined("grm"), rm = mined("rm"), ade = mined("ade");
  std::vector<std::string> expected;
  for (const auto& id : ade)
    if (!grm.count(id) && !rm.count(id)) expected.push_back(id);
  std::sort(expected.begin(), expected.end());
  const RunResult r =
      RunOk({"compare", "s.csv", "--top", "3", "--only", "ade-grm-rm", "--only", "grm-rm"});
  std::string line;
  for (const auto& l : Lines(r.out))
    if (l.rfind("ade-grm-rm (", 0) == 0) line = l;
  ASSERT_FALSE(line.empty()) << r.out;
  std::vector<std::string> listed = Words(line.substr(line.find(':') + 1));
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(listed, expected);
  ExpectOneLineError(Run({"compare", "s.csv", "--only", "grm-nosuch"}), kUsageError,
                     {"nosuch", "not one of the compared metrics"});
  ExpectOneLineError(Run({"compare", "s.csv", "--only", "grm"}), kUsageError, {"A-B"});
}

// ---------------------------------------------------------------------------
// simulate: source training data (--ego-noise, --no-replans).

TEST_F(CliTest, SimulateWritesSourceTrainingDataWithEgoNoiseAndNoReplans) {
  const std::vector<std::string> base = {
      "simulate",   "--behavior", "source", "--predictor", "cv",        "--scenes", "6",
      "--duration", "3",          "--seed", "7",           "--threads", "2"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  const std::vector<std::string> source =
      with({"--ego-noise", "1", "--no-replans", "--out", "src.db"});
  const RunResult r = RunOk(source);
  EXPECT_THAT(r.err, HasSubstr("6 scenes (6 simulated, 0 already in the store)"));
  EXPECT_THAT(r.out, HasSubstr("with_collision"));  // the summary works without replans
  const auto lines = Lines(RunOk({"export", "src.db"}).out);
  ASSERT_EQ(lines.size(), 6u);
  for (const auto& line : lines) {
    const json scene = json::parse(line);
    EXPECT_TRUE(scene.at("replans").empty()) << scene.at("scene");
    EXPECT_EQ(scene.at("states").at("ego").size(), 61u);  // 3 s + the 3 s horizon, both ends
    EXPECT_TRUE(scene.contains("closed_loop"));
    const json& provenance = scene.at("provenance");
    EXPECT_EQ(provenance.at("behavior"), "source");
    EXPECT_EQ(provenance.at("predictor"), "cv");
    EXPECT_EQ(provenance.at("ego_noise"), "1");
    EXPECT_EQ(provenance.at("replans"), "not logged");
  }
  // The noise changes the robot's driving in the same scenes.
  RunOk(with({"--no-replans", "--out", "plain.db", "--quiet"}));
  const json noisy = json::parse(lines.at(0));
  const json plain = json::parse(Lines(RunOk({"export", "plain.db"}).out).at(0));
  EXPECT_EQ(noisy.at("scene"), plain.at("scene"));
  EXPECT_FALSE(plain.at("provenance").contains("ego_noise"));
  EXPECT_NE(noisy.at("states").at("ego"), plain.at("states").at("ego"));
  EXPECT_EQ(noisy.at("states").at("ego").at(0), plain.at("states").at("ego").at(0));
  // Resuming continues the same configuration; another one is refused.
  EXPECT_THAT(RunOk(source).err, HasSubstr("0 simulated, 6 already in the store"));
  ExpectOneLineError(Run(with({"--ego-noise", "0.5", "--no-replans", "--out", "src.db"})),
                     kInvalidInput, {"ego_noise \"1\"", "ego_noise \"0.5\""});
  ExpectOneLineError(Run(with({"--ego-noise", "1", "--out", "src.db"})), kInvalidInput,
                     {"replans \"not logged\"", "replans \"logged\""});
  ExpectOneLineError(Run(with({"--no-replans", "--out", "src.db"})), kInvalidInput,
                     {"ego_noise \"0\""});
  ExpectOneLineError(Run(with({"--ego-noise", "-1", "--out", "bad.db"})), kUsageError,
                     {"simulate: --ego-noise -1: must be finite and >= 0"});
  EXPECT_FALSE(fs::exists(Path("bad.db")));
  // There is nothing to score in such a store, and score says so by its counts.
  EXPECT_THAT(RunOk({"score", "src.db", "--out", "s.csv", "--quiet"}).err,
              HasSubstr("0 evaluations"));
}

// ---------------------------------------------------------------------------
// simulate --replicate: the same scenes with re-drawn drivers.

TEST_F(CliTest, SimulateReplicatesRedrawTheDriversOfTheSameScenes) {
  const std::vector<std::string> base = {"simulate", "--scenes",    "1",  "--duration",
                                         "1",        "--predictor", "cv", "--quiet"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  RunOk(with({"--out", "r0.db"}));
  RunOk(with({"--replicate", "1", "--out", "r1.db"}));
  const json r0 = json::parse(Lines(RunOk({"export", "r0.db"}).out).at(0));
  const json r1 = json::parse(Lines(RunOk({"export", "r1.db"}).out).at(0));
  EXPECT_FALSE(r0.at("provenance").contains("replicate"));  // replicate 0: as before
  EXPECT_EQ(r1.at("provenance").at("replicate"), "1");
  EXPECT_EQ(r1.at("scene"), r0.at("scene"));
  const json& s0 = r0.at("states");
  const json& s1 = r1.at("states");
  ASSERT_EQ(s0.size(), s1.size());
  bool differ = false;
  for (auto it = s0.begin(); it != s0.end(); ++it) {
    EXPECT_EQ(it.value().at(0), s1.at(it.key()).at(0)) << it.key();  // the same start
    differ = differ || it.value() != s1.at(it.key());
  }
  EXPECT_TRUE(differ);
  // A store holds one replicate; resuming with another is refused.
  EXPECT_THAT(RunOk(with({"--replicate", "1", "--out", "r1.db"})).err,
              HasSubstr("0 simulated, 1 already in the store"));
  ExpectOneLineError(Run(with({"--out", "r1.db"})), kInvalidInput,
                     {"replicate \"1\"", "replicate \"0\""});
  ExpectOneLineError(Run(with({"--replicate", "-1", "--out", "bad.db"})), kUsageError,
                     {"simulate: --replicate -1: must be >= 0"});
  EXPECT_FALSE(fs::exists(Path("bad.db")));
}

// ---------------------------------------------------------------------------
// score --closed-loop: the scene's closed-loop measures beside its regret.

TEST_F(CliTest, ScoreClosedLoopAddsTheMeasuresAsColumns) {
  const std::vector<std::string> measures = {"collision_cost",     "frames_in_collision",
                                             "collision_severity", "off_road_frames",
                                             "progress_m",         "min_separation_m"};
  RunOk({"simulate", "--scenes", "2", "--duration", "1", "--predictor", "cv", "--quiet", "--out",
         "d.db"});
  const RunResult r = RunOk({"score", "d.db", "--closed-loop", "--out", "s.csv"});
  const std::vector<std::string> printed = Words(Lines(r.out).at(0));
  for (const auto& m : measures)
    EXPECT_NE(std::find(printed.begin(), printed.end(), m), printed.end()) << m;
  const Csv csv = ParseCsv(ReadFile(Path("s.csv")));
  ASSERT_EQ(csv.rows.size(), 2u);
  ASSERT_GE(csv.Column("grm_avg"), 0);
  ASSERT_EQ(std::vector<std::string>(csv.header.end() - 6, csv.header.end()), measures);
  for (const auto& row : csv.rows) {
    EXPECT_NE(row[csv.Column("grm_avg")], "");
    EXPECT_GT(std::stod(row[csv.Column("progress_m")]), 1.0);  // it drove
    EXPECT_NE(row[csv.Column("min_separation_m")], "");
  }
  // The table works with mine and compare as one without the columns does.
  RunOk({"score", "d.db", "--closed-loop", "--out", "s.json", "--quiet"});
  for (const char* table : {"s.csv", "s.json"})
    RunOk({"mine", table, "--metric", "grm", "--top", "1"});
  EXPECT_THAT(RunOk({"compare", "s.csv", "--top", "1"}).out, HasSubstr("Spearman"));
  EXPECT_EQ(json::parse(ReadFile(Path("s.json"))).at("columns").back(), "min_separation_m");
  // Logs without closed-loop measures (the example's, as imported ones) give empty columns.
  RunOk({"example", "--out", "demo.db"});
  RunOk({"score", "demo.db", "--closed-loop", "--out", "e.csv", "--quiet"});
  const Csv example = ParseCsv(ReadFile(Path("e.csv")));
  ASSERT_FALSE(example.rows.empty());
  for (const auto& row : example.rows)
    for (const auto& m : measures) EXPECT_EQ(row.at(example.Column(m)), "") << m;
}

TEST_F(CliTest, ReportWritesOnePageWithItsSceneLinksAndFurtherFigures) {
  RunOk({"example", "--out", "demo.db"});
  RunOk({"score", "demo.db", "--out", "s.csv", "--quiet"});
  RunOk({"render", "demo.db", "--scene", "cut-in-0002", "--out", "scene.svg"});
  const RunResult r = RunOk({"report", "demo.db", "--scores", "s.csv", "--top", "2", "--figure",
                             "scene.svg", "--figure", "A cut-in=scene.svg", "--out", "r.html"});
  EXPECT_THAT(r.err, HasSubstr("report: wrote r.html (8 scenes, 2 failures, 0 case studies, 2 "
                               "further figures"));
  EXPECT_THAT(r.err, HasSubstr("and 2 scene pages in renders/"));
  const std::string page = ReadFile(Path("r.html"));
  EXPECT_THAT(page, HasSubstr("<section id=\"figures\">"));
  EXPECT_THAT(page, HasSubstr("<figure id=\"figure-2\">"));
  EXPECT_THAT(page, HasSubstr("data:image/svg+xml;base64,"));
  EXPECT_THAT(page, HasSubstr("<b>Figure 1.</b> scene.svg"));
  EXPECT_THAT(page, HasSubstr("<b>Figure 2.</b> A cut-in"));
  EXPECT_THAT(page, Not(HasSubstr("http")));  // nothing to fetch
  EXPECT_EQ(std::distance(fs::directory_iterator(Path("renders")), fs::directory_iterator()), 2);

  // Bad figures: not .svg, missing, not an SVG document.
  const RunResult png =
      Run({"report", "demo.db", "--scores", "s.csv", "--figure", "x.png", "--out", "r2.html"});
  EXPECT_EQ(png.exit_code, kUsageError);
  EXPECT_THAT(png.err, HasSubstr("--figure"));
  const RunResult missing =
      Run({"report", "demo.db", "--scores", "s.csv", "--figure", "none.svg", "--out", "r2.html"});
  EXPECT_EQ(missing.exit_code, kIoError);
  EXPECT_THAT(missing.err, HasSubstr("none.svg"));
  WriteFile(Path("fake.svg"), "hello");
  const RunResult fake =
      Run({"report", "demo.db", "--scores", "s.csv", "--figure", "fake.svg", "--out", "r2.html"});
  EXPECT_EQ(fake.exit_code, kInvalidInput);
  EXPECT_THAT(fake.err, HasSubstr("fake.svg: not an SVG document"));
  EXPECT_FALSE(fs::exists(Path("r2.html")));
}

// ---------------------------------------------------------------------------
// mine --reference --fdr: conformal p-values and Benjamini-Hochberg
// (docs/fdr.md), on hand-written tables with values worked out by hand and
// on example stores end to end.

// A score table: `rows` of (scene, grm_avg, grm_wst), "" for no value.
std::string ScoresCsv(const std::vector<std::vector<std::string>>& rows, double beta = 1) {
  std::string text = "# hindsight.scores/1 beta=" + std::to_string(static_cast<int>(beta)) +
                     " min_k=5 trfd_p=0.2 metrics=grm source=hand.db\nscene,grm_avg,grm_wst\n";
  for (const auto& r : rows) text += r[0] + "," + r[1] + "," + r[2] + "\n";
  return text;
}

// The reference 0.01, ..., n / 100 (grm_wst twice that).
std::string ReferenceCsv(int n, double beta = 1) {
  std::vector<std::vector<std::string>> rows;
  for (int i = 1; i <= n; ++i)
    rows.push_back(
        {"r" + std::to_string(i), std::to_string(i / 100.0), std::to_string(2 * i / 100.0)});
  return ScoresCsv(rows, beta);
}

TEST_F(CliTest, MineFdrFlagsWhatBenjaminiHochbergSelects) {
  WriteFile(Path("test.csv"), ScoresCsv({{"a", "0.5", "0.9"},
                                         {"b", "0.3", "0.6"},
                                         {"c", "0.15", "0.2"},
                                         {"d", "", ""},
                                         {"e", "0.05", "0.1"}}));
  WriteFile(Path("ref.csv"), ReferenceCsv(19));
  // n_ref = 19: p = (1 + #{ref >= s}) / 20 = 0.05, 0.05, 0.3, -, 0.8; m = 4
  // (d has no value); q = 0.2: lines 0.05, 0.1, 0.15, 0.2; the tied 0.05s
  // have rank 2 and pass 0.1, 0.3 > 0.15, 0.8 > 0.2: a and b. Adjusted:
  // 4 x 0.8 / 4 = 0.8, 4 x 0.3 / 3 = 0.4, 4 x 0.05 / 2 = 0.1.
  const RunResult r = RunOk({"mine", "test.csv", "--reference", "ref.csv", "--fdr", "0.2",
                             "--pvalues", "p.csv", "--out", "flagged.txt"});
  const auto lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_THAT(Words(lines[0]), ElementsAre("rank", "scene", "grm_avg", "p", "q_value"));
  EXPECT_THAT(Words(lines[1]), ElementsAre("1", "a", "0.5000", "0.050000", "0.1000"));
  EXPECT_THAT(Words(lines[2]), ElementsAre("2", "b", "0.3000", "0.050000", "0.1000"));
  EXPECT_EQ(r.err,
            "mine: BH at q = 0.2 flags 2 of m = 4 scenes by grm_avg against n_ref = 19 reference "
            "scenes (p <= 0.05, i.e. grm_avg > 0.19); 1 scene without a grm_avg value, never "
            "flagged\n");
  EXPECT_EQ(ReadFile(Path("flagged.txt")), "a\nb\n");
  const auto p = Lines(ReadFile(Path("p.csv")));
  ASSERT_EQ(p.size(), 9u);
  EXPECT_EQ(p[0],
            "# hindsight.fdr/1 column=grm_avg q=0.2 m=4 n_ref=19 k=2 p_cutoff=0.05 "
            "score_cutoff=0.19");
  EXPECT_EQ(p[1], "# scores: test.csv");
  EXPECT_EQ(p[2], "# reference: ref.csv");
  EXPECT_EQ(p[3], "scene,score,p,bh_threshold,flagged,q_value");
  EXPECT_EQ(p[4], "a,0.5,0.05,0.1,1,0.1");
  EXPECT_EQ(p[7], "d,,,,0,");
  EXPECT_EQ(p[8], "e,0.05,0.8,0.2,0,0.8");

  // WstReg: the doubled scores against the doubled reference, same scenes.
  const RunResult w = RunOk({"mine", "test.csv", "--reference", "ref.csv", "--fdr", "0.2",
                             "--aggregate", "worst", "--out", "w.txt"});
  EXPECT_THAT(w.err, HasSubstr("by grm_wst"));
  EXPECT_THAT(w.err, HasSubstr("grm_wst > 0.38"));
  EXPECT_EQ(ReadFile(Path("w.txt")), "a\nb\n");

  // q = 0.1 with m = 4 and 19 references: a lone scene above every
  // reference has p = 1/20 > 0.1 / 4, so two are needed: a warning line.
  WriteFile(Path("one.csv"), ScoresCsv({{"a", "0.5", "0.9"},
                                        {"c", "0.15", "0.2"},
                                        {"e", "0.05", "0.1"},
                                        {"f", "0.02", "0.04"}}));
  const RunResult warn =
      RunOk({"mine", "one.csv", "--reference", "ref.csv", "--fdr", "0.1", "--out", "none.txt"});
  EXPECT_THAT(warn.err, HasSubstr("mine: warning: with 19 reference scenes and 4 test scenes BH "
                                  "at q = 0.1 can flag only when at least 2 test scenes"));
  EXPECT_THAT(warn.err, HasSubstr("for that the reference needs 39 scenes"));
  EXPECT_THAT(warn.err, HasSubstr("flags 0 of m = 4 scenes"));
  EXPECT_THAT(warn.err, HasSubstr("(nothing flagged)"));
  EXPECT_EQ(ReadFile(Path("none.txt")), "");
}

TEST_F(CliTest, MineFdrErrorsAreOneLine) {
  WriteFile(Path("test.csv"), ScoresCsv({{"a", "0.5", "0.9"}, {"b", "0.1", "0.2"}}));
  WriteFile(Path("ref.csv"), ReferenceCsv(19));
  WriteFile(Path("ref8.csv"), ReferenceCsv(8));
  WriteFile(Path("beta2.csv"), ReferenceCsv(19, 2));
  WriteFile(Path("avg.csv"), "# hindsight.scores/1 beta=1\nscene,grm_avg\nr1,0.1\n");
  WriteFile(Path("nan.csv"), "# hindsight.scores/1 beta=1\nscene,grm_avg,grm_wst\nr1,,\n");
  const std::vector<std::string> mine{"mine", "test.csv", "--reference"};
  auto with = [&](std::initializer_list<std::string> more) {
    std::vector<std::string> args = mine;
    args.insert(args.end(), more);
    return Run(args);
  };
  for (const char* q : {"0", "1", "1.5", "-0.1", "abc"})
    ExpectOneLineError(with({"ref.csv", "--fdr", q}), kUsageError,
                       {"--fdr", q, "must be a number in (0, 1)"});
  ExpectOneLineError(Run({"mine", "test.csv", "--fdr", "0.1"}), kUsageError, {"--reference"});
  ExpectOneLineError(Run({"mine", "test.csv", "--reference", "ref.csv"}), kUsageError, {"--fdr"});
  ExpectOneLineError(with({"ref.csv", "--fdr", "0.1", "--top", "5"}), kUsageError,
                     {"--fdr", "--top"});
  ExpectOneLineError(Run({"mine", "test.csv", "--pvalues", "p.csv"}), kUsageError, {"--fdr"});
  ExpectOneLineError(with({"ref.csv", "--fdr", "0.1", "--pvalues", "p.json"}), kUsageError,
                     {"--pvalues", ".csv"});
  ExpectOneLineError(with({"ref8.csv", "--fdr", "0.1"}), kInvalidInput,
                     {"test.csv against ref8.csv",
                      "with 8 reference scenes the smallest p-value "
                      "is 1/9 = 0.111 > q = 0.1: BH can never flag a scene; the reference needs "
                      "at least 9 scenes"});
  ExpectOneLineError(with({"nan.csv", "--fdr", "0.1"}), kInvalidInput, {"the reference is empty"});
  ExpectOneLineError(with({"avg.csv", "--fdr", "0.1", "--aggregate", "worst"}), kInvalidInput,
                     {"reference: has no column grm_wst"});
  ExpectOneLineError(with({"beta2.csv", "--fdr", "0.1"}), kInvalidInput,
                     {"beta = 1, the reference with beta = 2"});
  ExpectOneLineError(with({"missing.csv", "--fdr", "0.1"}), kIoError, {"missing.csv"});
  EXPECT_FALSE(fs::exists(Path("p.csv")));
}

TEST_F(CliTest, MineFdrByTemplateComparesEachSceneWithItsTemplate) {
  // Template a: 0.01..0.19, template b: 1..19. Both test scenes score 0.5:
  // pooled, p = 20/39 for both, nothing flagged; by template, a-0100 is
  // above all of a (p = 1/20 <= 0.2 x 1 / 2) and b-0100 below all of b.
  std::vector<std::vector<std::string>> ref;
  for (int i = 1; i <= 19; ++i) {
    ref.push_back({"a-" + std::to_string(1000 + i), std::to_string(i / 100.0), "0"});
    ref.push_back({"b-" + std::to_string(1000 + i), std::to_string(i), "0"});
  }
  WriteFile(Path("ref.csv"), ScoresCsv(ref));
  WriteFile(Path("test.csv"), ScoresCsv({{"a-0100", "0.5", "0"}, {"b-0100", "0.5", "0"}}));
  EXPECT_THAT(RunOk({"mine", "test.csv", "--reference", "ref.csv", "--fdr", "0.2"}).err,
              HasSubstr("flags 0 of m = 2"));
  const RunResult r = RunOk({"mine", "test.csv", "--reference", "ref.csv", "--fdr", "0.2",
                             "--by-template", "--out", "f.txt", "--pvalues", "p.csv"});
  EXPECT_THAT(r.err, HasSubstr("flags 1 of m = 2 scenes by grm_avg against n_ref = 38 reference "
                               "scenes (p <= 0.05; the score threshold differs by template); "
                               "each scene against the reference scenes of its template (2)"));
  EXPECT_EQ(ReadFile(Path("f.txt")), "a-0100\n");
  EXPECT_THAT(ReadFile(Path("p.csv")), HasSubstr("p_cutoff=0.05 score_cutoff=\n"));
  WriteFile(Path("other.csv"), ScoresCsv({{"c-0001", "0.5", "0"}}));
  ExpectOneLineError(
      Run({"mine", "other.csv", "--reference", "ref.csv", "--fdr", "0.2", "--by-template"}),
      kInvalidInput, {"scene c-0001 (group c): no reference scene of that group"});
  ExpectOneLineError(Run({"mine", "test.csv", "--by-template"}), kUsageError, {"--fdr"});
}

TEST_F(CliTest, MineFdrOnExampleStoresThenReportAndMineCheck) {
  RunOk({"example", "--out", "demo.db", "--scenes", "6", "--seed", "1"});
  RunOk({"example", "--out", "ref.db", "--scenes", "24", "--seed", "2"});
  RunOk({"score", "demo.db", "--out", "scores.csv", "--quiet"});
  RunOk({"score", "ref.db", "--out", "ref.csv", "--quiet"});
  const RunResult r = RunOk({"mine", "scores.csv", "--reference", "ref.csv", "--fdr", "0.3",
                             "--pvalues", "p.csv", "--out", "flagged.txt"});
  EXPECT_THAT(r.err, HasSubstr("of m = 6 scenes by grm_avg against n_ref = 24 reference scenes"));
  // The p-value file has every scene; its flagged rows are the failure list,
  // in score order, and each is above the score threshold the summary names.
  const auto p = Lines(ReadFile(Path("p.csv")));
  ASSERT_EQ(p.size(), 10u) << ReadFile(Path("p.csv"));
  std::vector<std::pair<double, std::string>> flagged;
  for (std::size_t i = 4; i < p.size(); ++i) {
    const auto f = Split(p[i], ',');
    ASSERT_EQ(f.size(), 6u) << p[i];
    const double pv = std::stod(f[2]);
    EXPECT_GE(pv, 1.0 / 25 - 1e-12);
    EXPECT_LE(pv, 1.0);
    if (f[4] == "1") flagged.emplace_back(-std::stod(f[1]), f[0]);
  }
  std::sort(flagged.begin(), flagged.end());
  std::string list;
  for (const auto& [score, id] : flagged) list += id + "\n";
  EXPECT_EQ(ReadFile(Path("flagged.txt")), list);
  // The report shows the calibrated set next to the top set.
  RunOk({"report", "demo.db", "--scores", "scores.csv", "--fdr", "p.csv", "--top", "2",
         "--no-renders", "--out", "r.html"});
  const std::string html = ReadFile(Path("r.html"));
  EXPECT_THAT(html, HasSubstr("<section id=\"fdr\">"));
  EXPECT_THAT(html, HasSubstr("id=\"fdr-table\""));
  EXPECT_THAT(html, HasSubstr("href=\"#fdr\""));
  ExpectOneLineError(Run({"report", "demo.db", "--scores", "scores.csv", "--fdr", "scores.csv",
                          "--no-renders", "--out", "r2.html"}),
                     kInvalidInput, {"scores.csv:1", "hindsight.fdr/1"});
  // mine-check runs its three sections on the same tables.
  const RunResult check = RunOk({"mine-check", "ref.csv", "--deployment", "scores.csv", "--splits",
                                 "20", "--test", "4", "--plant", "1,2", "--fdr", "0.2,0.4"});
  EXPECT_THAT(check.out, HasSubstr("(1) Global null: 20 random splits of the 24 pool scenes"));
  EXPECT_THAT(check.out, HasSubstr("(2) Planted"));
  EXPECT_THAT(check.out, HasSubstr("(3) The deployment table (6 scenes)"));
  EXPECT_THAT(check.err, HasSubstr("mine-check: 20 splits x 2 levels in"));
  ExpectOneLineError(
      Run({"mine-check", "ref.csv", "--deployment", "scores.csv", "--test", "4", "--plant", "5"}),
      kUsageError, {"mine-check: --plant[0] = 5: must be >= 1 and at most --test 4"});
  ExpectOneLineError(Run({"mine-check", "ref.csv", "--deployment", "scores.csv", "--splits", "0"}),
                     kUsageError, {"--splits 0: must be >= 1"});
}

}  // namespace
}  // namespace hindsight
