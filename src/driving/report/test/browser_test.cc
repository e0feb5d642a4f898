// The browser check (CTest label "browser"): headless Chromium opens a
// report made from a scored example store with a case study, and one of its
// scene pages. The DOM it builds must hold every figure, the screenshot must
// not be blank, and the console must show no error. Skipped, with one line,
// when `chromium` is not on PATH. With HINDSIGHT_BROWSER_OUT set, the files
// are kept in that folder (report.html, renders/, report.png, *.log).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "driving/report/dataset_report.h"
#include "driving/report/test/report_fixture.h"

namespace hindsight {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// The first `name` on PATH, or empty.
fs::path FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::string dirs = path;
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t colon = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(start, colon - start)) / name;
    std::error_code ec;
    if (colon > start && fs::is_regular_file(candidate, ec) &&
        ::access(candidate.c_str(), X_OK) == 0)
      return candidate;
    start = colon + 1;
  }
  return {};
}

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs headless Chromium on `page` with `args`, stdout to `out`, stderr
// (the console, --enable-logging=stderr) to `log`; returns its exit status.
int Chromium(const fs::path& chromium, const fs::path& profile, const std::string& args,
             const fs::path& page, const fs::path& out, const fs::path& log) {
  const std::string command =
      "timeout 180 " + Quote(chromium.string()) +
      " --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run "
      "--disable-extensions --user-data-dir=" +
      Quote(profile.string()) + " --enable-logging=stderr --v=0 " + args + " " +
      Quote("file://" + fs::absolute(page).string()) + " >" + Quote(out.string()) + " 2>" +
      Quote(log.string());
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Console messages in a Chromium log (--enable-logging=stderr): uncaught
// exceptions and every console message (console.error is logged as
// INFO:CONSOLE by this Chromium; the pages log nothing when all is well).
std::vector<std::string> ConsoleErrors(const std::string& log) {
  std::vector<std::string> errors;
  std::size_t start = 0;
  while (start < log.size()) {
    std::size_t end = log.find('\n', start);
    if (end == std::string::npos) end = log.size();
    const std::string line = log.substr(start, end - start);
    if (line.find("Uncaught") != std::string::npos || line.find(":CONSOLE") != std::string::npos)
      errors.push_back(line);
    start = end + 1;
  }
  return errors;
}

TEST(ReportBrowserTest, ChromiumRendersTheReportAndAScenePage) {
  const fs::path chromium = FindOnPath("chromium");
  if (chromium.empty()) GTEST_SKIP() << "chromium is not on PATH: browser check skipped";

  const char* keep = std::getenv("HINDSIGHT_BROWSER_OUT");
  fs::path dir;
  if (keep && *keep) {
    dir = keep;
    fs::remove_all(dir);
    fs::create_directories(dir);
  } else {
    dir = testing::FreshTempDir("browser");
  }
  // The console check sees an error when there is one.
  {
    const fs::path bad = dir / "bad.html";
    std::ofstream(bad) << "<html><body><script>throw new Error('boom');</script></body></html>";
    ASSERT_EQ(
        Chromium(chromium, dir / "profile", "--dump-dom", bad, dir / "bad.out", dir / "bad.log"),
        0);
    ASSERT_FALSE(ConsoleErrors(testing::ReadText(dir / "bad.log")).empty())
        << "the console check does not see an uncaught error: "
        << testing::ReadText(dir / "bad.log");
  }

  const auto ex = testing::MakeScoredExample(dir, 8);
  DatasetReportOptions options;
  options.top = TopSpec::Count(3);
  const std::vector<fs::path> studies{testing::CaseStudyFixtureDir()};
  const fs::path page = dir / "report.html";
  const DatasetReportSummary summary =
      WriteDatasetReport(ex.store, ex.scores, studies, page, options);
  ASSERT_EQ(summary.scene_pages.size(), 3u);

  // The DOM Chromium builds holds every section and figure.
  ASSERT_EQ(
      Chromium(chromium, dir / "profile", "--dump-dom", page, dir / "dom.html", dir / "dom.log"), 0)
      << testing::ReadText(dir / "dom.log");
  const std::string dom = testing::ReadText(dir / "dom.html");
  for (const char* id : {"summary", "contents", "score-params", "fig-grm-histogram", "fig-grm-ade",
                         "fig-overlap", "fig-rank-correlation", "failure-table", "casestudy-1",
                         "casestudy-1-table1", "casestudy-1-table2", "casestudy-1-table3",
                         "casestudy-1-contrasts", "casestudy-1-tests", "casestudy-1-dose-response"})
    EXPECT_THAT(dom, HasSubstr(std::string("id=\"") + id + "\"")) << id;
  EXPECT_THAT(dom, HasSubstr("not testable at this N"));
  EXPECT_TRUE(ConsoleErrors(testing::ReadText(dir / "dom.log")).empty())
      << testing::ReadText(dir / "dom.log");

  // A screenshot that is not blank: a blank 1280 x 5000 PNG is a few KiB.
  const fs::path png = dir / "report.png";
  ASSERT_EQ(
      Chromium(chromium, dir / "profile",
               "--hide-scrollbars --window-size=1280,5200 --screenshot=" + Quote(png.string()),
               page, dir / "shot.out", dir / "shot.log"),
      0)
      << testing::ReadText(dir / "shot.log");
  ASSERT_TRUE(fs::exists(png)) << testing::ReadText(dir / "shot.log");
  const std::string bytes = testing::ReadText(png);
  ASSERT_GE(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_GT(bytes.size(), 60u * 1024u) << "the screenshot looks blank";
  EXPECT_TRUE(ConsoleErrors(testing::ReadText(dir / "shot.log")).empty())
      << testing::ReadText(dir / "shot.log");

  // A linked scene page runs its script without errors.
  const fs::path scene = summary.scene_pages.front();
  ASSERT_EQ(Chromium(chromium, dir / "profile", "--dump-dom", scene, dir / "scene_dom.html",
                     dir / "scene.log"),
            0)
      << testing::ReadText(dir / "scene.log");
  EXPECT_THAT(testing::ReadText(dir / "scene_dom.html"), HasSubstr("id=\"frames\""));
  EXPECT_TRUE(ConsoleErrors(testing::ReadText(dir / "scene.log")).empty())
      << testing::ReadText(dir / "scene.log");

  if (!(keep && *keep)) fs::remove_all(dir);
}

}  // namespace
}  // namespace hindsight
