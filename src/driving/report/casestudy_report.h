// The fine-tuning case study's results (`hindsight.casestudy/1`, the
// tables.json a case-study run writes) as a section of the report page
// (driving/report/dataset_report.h): the options line, the tail measurement, Table 1
// (open loop), Table 2 (closed loop, per group), Table 3 (ablations), the
// bootstrap contrasts, the permutation tests and the dose-response plot.
//
// tables.json:
//   {"format": "hindsight.casestudy/1", "title": "...",
//    "options": {key: value, ...},                    flat
//    "tail": {"scenes": 96, "with_collision": 10, ..., "note": "..."},
//    "table1": [row, ...], "table2": [...], "table3": [...],
//    "contrasts": [...], "tests": [...], "dose_response": [...],
//    "dose_base": 12.3, "rows": [per-scene rows]}
// Every row is a flat object: key -> number, string, boolean or null (NaN).
// Every member but "format" may be missing (an empty table).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace hindsight {

inline constexpr const char* kCaseStudyFormat = "hindsight.casestudy/1";

/// One value of a flat row: null (a missing number, NaN), an integer as
/// written in the file (3), any other number (0.49), a string or a flag.
using CaseStudyValue = std::variant<std::monostate, std::int64_t, double, std::string, bool>;

/// A flat row, keys in file order.
struct CaseStudyRow {
  std::vector<std::pair<std::string, CaseStudyValue>> cells;
  /// The value of `key`, or nullptr.
  const CaseStudyValue* Find(std::string_view key) const;
  /// The value of `key` as a number: NaN when missing, null or not a number.
  double Number(std::string_view key) const;
  /// The value of `key` as text ("" when missing; numbers formatted).
  std::string Text(std::string_view key) const;
};

/// A tables.json, read.
struct CaseStudyTables {
  std::string source;  ///< the file it was read from (messages, the section's footer)
  std::string title;   ///< "title", or the folder's name when missing
  CaseStudyRow options;
  CaseStudyRow tail;
  std::vector<CaseStudyRow> table1;                             ///< open loop: method × split
  std::vector<CaseStudyRow> table2;                             ///< closed loop: group × method
  std::vector<CaseStudyRow> table3;                             ///< ablations: group × ablation
  std::vector<CaseStudyRow> contrasts;                          ///< bootstrap CIs of differences
  std::vector<CaseStudyRow> tests;                              ///< permutation tests
  std::vector<CaseStudyRow> dose_response;                      ///< high_scenes → collision cost
  double dose_base = std::numeric_limits<double>::quiet_NaN();  ///< the base model's cost
  std::size_t rows = 0;                                         ///< per-scene rows (counted)
};

/// Parses tables.json text; `source` names it in messages. Throws
/// InvalidInput for malformed JSON, a "format" other than
/// hindsight.casestudy/1, a member of the wrong type or a row value that is
/// not flat ("tables.json: table2[3].seeds: must be a number, string, boolean
/// or null").
CaseStudyTables ParseCaseStudyTables(std::string_view json_text, const std::string& source);

/// Reads `dir`/tables.json (ParseCaseStudyTables). Throws IoError when it
/// cannot be read.
CaseStudyTables ReadCaseStudyTables(const std::filesystem::path& dir);

/// A readable column header for a row key: "best_ade_m" -> "best ADE (m)",
/// "collision_cost_change_pct" -> "collision cost change (%)",
/// "paper_regret" -> "paper: regret", "p_value" -> "p".
std::string CaseStudyHeader(std::string_view key);

/// The section of case study number `index` (1-based) as HTML: an <section>
/// with id "casestudy-<index>", its tables (ids "casestudy-<index>-tail",
/// "-table1", "-table2", "-table3", "-contrasts", "-tests"; a note with the
/// id when the array is empty or missing) and the dose-response plot
/// (an <svg> with id "casestudy-<index>-dose-response"). Pairs of columns
/// X_mean / X_std (and mean_X / std_X) are shown as one "mean ± std"
/// column; a contrast whose "testable" is false shows "not testable at this
/// N" instead of its CI.
std::string RenderCaseStudySection(const CaseStudyTables& tables, int index);

/// The dose-response plot alone: collision cost on the held-out high scenes
/// (y) against the number of high-regret scenes in the fine-tuning set (x),
/// mean ± std over seeds as error bars, the base model as a dashed line.
/// An inline <svg> with id `id`; a note instead when there are no points.
std::string DoseResponseSvg(const CaseStudyTables& tables, const std::string& id);

}  // namespace hindsight
