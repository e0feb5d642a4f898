// Score tables on disk (`hindsight.scores/1`): CSV or JSON, chosen by the
// file extension (.csv / .json; anything else is an InvalidInput).
//
// CSV: a comment line with the parameters, a header, one row per scene:
//   # hindsight.scores/1 beta=1 min_k=5 trfd_p=0.2 metrics=grm,rm,ade,fde,trfd source=<...>
//   scene,grm_avg,grm_wst,...
//   truck-0007,0.56,0.91,...
// NaN (not available) is an empty field; doubles are written in their
// shortest round-trip form. pandas: `pd.read_csv(path, comment='#')`.
// Fields holding ',', '"' are quoted RFC 4180 style.
// JSON: {"format":"hindsight.scores/1","params":{"beta":1.0,...},
//        "columns":[...],"scenes":[{"scene":id,"values":{col:value|null}}]}
// Step tables (`hindsight.steps/1`) are the same with key columns
// scene,replan,step in the CSV header and JSON rows
// {"scene":id,"replan":i,"step":t,"values":{...}} under "rows".
// Values must be finite or NaN; writing +-inf is an InvalidInput.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "metrics/score_table.h"

namespace hindsight {

inline constexpr const char* kScoresFormat = "hindsight.scores/1";
inline constexpr const char* kStepsFormat = "hindsight.steps/1";

/// Serialises a score table as CSV / JSON text. Throws InvalidInput for
/// +-inf values, a scene id with a line break, or a table whose values do not
/// have scenes x columns entries.
std::string ScoreTableToCsv(const ScoreTable& table);
std::string ScoreTableToJson(const ScoreTable& table);

/// Parses CSV / JSON text written by the functions above; `source` names the
/// text in errors ("scores.csv:3: column grm_avg = \"x\": must be a number").
/// Throws InvalidInput on any malformed line, column or value.
ScoreTable ParseScoreTableCsv(std::string_view text, const std::string& source);
ScoreTable ParseScoreTableJson(std::string_view text, const std::string& source);

/// Per-replan tables: as above; `params` go in the comment line / "params".
std::string StepTableToCsv(const StepTable& table, const ScoreParams& params);
std::string StepTableToJson(const StepTable& table, const ScoreParams& params);
/// `params` may be null when the caller does not need them.
StepTable ParseStepTableCsv(std::string_view text, const std::string& source, ScoreParams* params);
StepTable ParseStepTableJson(std::string_view text, const std::string& source, ScoreParams* params);

/// Writes / reads a file, CSV or JSON by its extension. Throws InvalidInput
/// for another extension or malformed content, IoError when the file cannot
/// be read or written.
void WriteScoreTable(const ScoreTable& table, const std::filesystem::path& path);
ScoreTable ReadScoreTable(const std::filesystem::path& path);
void WriteStepTable(const StepTable& table, const ScoreParams& params,
                    const std::filesystem::path& path);
StepTable ReadStepTable(const std::filesystem::path& path, ScoreParams* params = nullptr);

}  // namespace hindsight

namespace hindsight {

/// The CSV helpers of the files above, for the other tables written beside
/// them (driving/io/fdr_file.h): one field quoted RFC 4180 style when it holds
/// ',' or '"', and one line split into fields (`where` prefixes the error of
/// an unterminated quote).
std::string CsvQuoted(const std::string& field);
std::vector<std::string> SplitCsvLine(std::string_view line, const std::string& where);
/// Removes the first line from `text` and returns it without its '\n' and a
/// trailing '\r' (CRLF files); the whole of `text` when it has no '\n'.
std::string_view PopLine(std::string_view* text);
/// Shortest round-trip form of a double.
std::string ShortestDouble(double v);
/// The parameters of a first line "# <format> key=value key=value ...", in
/// order. The value of `to_end_key` (when given) runs to the end of the line,
/// so it may hold spaces (a path). Throws InvalidInput prefixed with `where`
/// when the line does not start with "# <format>" or a parameter is not
/// key=value.
std::vector<std::pair<std::string, std::string>> ParseHeaderParams(
    std::string_view line, std::string_view format, const std::string& where,
    std::string_view to_end_key = {});

}  // namespace hindsight
