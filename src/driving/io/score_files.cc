#include "driving/io/score_files.h"

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/error.h"
#include "driving/log/deployment.h"
#include "storage/atomic_file.h"
#include "storage/json_guard.h"

namespace hindsight {
namespace {

using Json = nlohmann::ordered_json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Both table kinds as one: key columns (scene, or scene/replan/step) and a
// [rows, columns] block of values. Every reader and writer below works on it.
struct LongTable {
  bool steps = false;  // key columns scene,replan,step (else scene)
  ScoreParams params;
  std::vector<std::string> columns;
  std::vector<std::string> scenes;
  std::vector<std::int64_t> replan, step;  // only when steps
  std::vector<double> values;

  std::size_t num_rows() const { return scenes.size(); }
  const char* format() const { return steps ? kStepsFormat : kScoresFormat; }
  std::vector<std::string> key_names() const {
    return steps ? std::vector<std::string>{"scene", "replan", "step"}
                 : std::vector<std::string>{"scene"};
  }
};

std::string FormatDouble(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

// Column names are printable without ',' or '"' (they head a CSV column and
// name fields in messages); `where` prefixes the error.
void CheckColumnName(const std::string& c, std::string_view where) {
  if (HasControlCharacter(c) || c.find_first_of(",\"") != std::string::npos)
    ThrowInvalid("{}: column name {:?} must be printable without ',' or '\"'", where, c);
}

// Every column name valid (CheckColumnName) and no two alike (a JSON row
// is an object keyed by them).
void CheckColumns(const std::vector<std::string>& columns, std::string_view where) {
  std::set<std::string_view> seen;
  for (const std::string& c : columns) {
    CheckColumnName(c, where);
    if (!seen.insert(c).second) ThrowInvalid("{}: column {:?} appears twice", where, c);
  }
}

void CheckWritable(const LongTable& t) {
  if (t.values.size() != t.num_rows() * t.columns.size())
    ThrowInvalid("score table: {} values for {} rows x {} columns", t.values.size(), t.num_rows(),
                 t.columns.size());
  if (t.steps && (t.replan.size() != t.num_rows() || t.step.size() != t.num_rows()))
    ThrowInvalid("step table: {} rows but {} replan and {} step entries", t.num_rows(),
                 t.replan.size(), t.step.size());
  for (std::size_t i = 0; i < t.values.size(); ++i)
    if (std::isinf(t.values[i]))
      ThrowInvalid("score table: scene \"{}\" column {} = {}: values must be finite or NaN",
                   t.scenes[i / t.columns.size()], t.columns[i % t.columns.size()], t.values[i]);
  for (const std::string& s : t.scenes)
    if (HasControlCharacter(s))
      ThrowInvalid("score table: scene id {:?} contains a control character (a line break, a tab)",
                   s);
  CheckColumns(t.columns, "score table");
}

// A table read must be one that can be written again (a scene id with a
// line break read from JSON would break the CSV): the reader's last check.
// `source` replaces the writer's "score table" in the message.
void CheckReadable(const LongTable& t, const std::string& source) {
  try {
    CheckWritable(t);
  } catch (const InvalidInput& e) {
    std::string what = e.what();
    constexpr std::string_view kPrefix = "score table: ";
    if (what.starts_with(kPrefix)) what = what.substr(kPrefix.size());
    ThrowInvalid("{}: {}", source, what);
  }
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string ToCsv(const LongTable& t) {
  CheckWritable(t);
  const ScoreParams& p = t.params;
  std::string out =
      fmt::format("# {} beta={} min_k={} trfd_p={} metrics={} source={}\n", t.format(),
                  FormatDouble(p.beta), p.min_k, FormatDouble(p.trfd_p), p.metrics, p.source);
  std::vector<std::string> header = t.key_names();
  for (const auto& c : t.columns) header.push_back(CsvField(c));
  out += fmt::format("{}\n", fmt::join(header, ","));
  for (std::size_t r = 0; r < t.num_rows(); ++r) {
    out += CsvField(t.scenes[r]);
    if (t.steps) out += fmt::format(",{},{}", t.replan[r], t.step[r]);
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      const double v = t.values[r * t.columns.size() + c];
      out += ',';
      if (!std::isnan(v)) out += FormatDouble(v);
    }
    out += '\n';
  }
  return out;
}

Json ToJson(const LongTable& t) {
  CheckWritable(t);
  Json doc = Json::object();
  doc["format"] = t.format();
  doc["params"] = Json{{"beta", t.params.beta},
                       {"min_k", t.params.min_k},
                       {"trfd_p", t.params.trfd_p},
                       {"metrics", t.params.metrics},
                       {"source", t.params.source}};
  doc["columns"] = t.columns;
  Json rows = Json::array();
  for (std::size_t r = 0; r < t.num_rows(); ++r) {
    Json values = Json::object();
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      const double v = t.values[r * t.columns.size() + c];
      values[t.columns[c]] = std::isnan(v) ? Json(nullptr) : Json(v);
    }
    Json row = Json{{"scene", t.scenes[r]}};
    if (t.steps) {
      row["replan"] = t.replan[r];
      row["step"] = t.step[r];
    }
    row["values"] = std::move(values);
    rows.push_back(std::move(row));
  }
  doc[t.steps ? "rows" : "scenes"] = std::move(rows);
  return doc;
}

// Splits one CSV line (RFC 4180 quotes, no embedded line breaks).
std::vector<std::string> SplitCsv(std::string_view line, const std::string& where) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"' && fields.back().empty()) {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  if (quoted) ThrowInvalid("{}: unterminated quoted field", where);
  return fields;
}

bool ParseDouble(std::string_view s, double* out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*out);
}

bool ParseInt(std::string_view s, std::int64_t* out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Parses the "# <format> key=value ..." line.
ScoreParams ParseCommentLine(std::string_view line, const char* format, const std::string& where) {
  ScoreParams p;
  // source= is last and takes the rest of the line (it may hold spaces).
  for (const auto& [key, value] : ParseHeaderParams(line, format, where, "source")) {
    std::int64_t i = 0;
    const bool ok = key == "beta"     ? ParseDouble(value, &p.beta)
                    : key == "trfd_p" ? ParseDouble(value, &p.trfd_p)
                    : key == "min_k"
                        ? (ParseInt(value, &i) && (p.min_k = static_cast<int>(i), true))
                    : key == "metrics" ? (p.metrics = value, true)
                    : key == "source"  ? (p.source = value, true)
                                       : true;  // unknown parameters are ignored
    if (!ok) ThrowInvalid("{}: parameter {} = \"{}\": must be a number", where, key, value);
  }
  return p;
}

LongTable FromCsv(std::string_view text, const std::string& source, bool steps) {
  LongTable t;
  t.steps = steps;
  std::size_t line_number = 0;
  std::size_t expected_fields = 0;
  const std::vector<std::string> keys = t.key_names();
  while (!text.empty()) {
    const std::string_view line = PopLine(&text);
    ++line_number;
    const std::string where = fmt::format("{}:{}", source, line_number);
    if (line_number == 1) {
      t.params = ParseCommentLine(line, t.format(), where);
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> fields = SplitCsv(line, where);
    if (expected_fields == 0) {  // the header
      for (std::size_t k = 0; k < keys.size(); ++k)
        if (fields.size() <= k || fields[k] != keys[k])
          ThrowInvalid("{}: header column {} = \"{}\": must be \"{}\"", where, k + 1,
                       fields.size() > k ? fields[k] : "", keys[k]);
      t.columns.assign(fields.begin() + keys.size(), fields.end());
      CheckColumns(t.columns, where);
      expected_fields = fields.size();
      continue;
    }
    if (fields.size() != expected_fields)
      ThrowInvalid("{}: {} fields: the header has {}", where, fields.size(), expected_fields);
    t.scenes.push_back(fields[0]);
    if (steps) {
      std::int64_t replan = 0, step = 0;
      if (!ParseInt(fields[1], &replan) || replan < 0)
        ThrowInvalid("{}: column replan = \"{}\": must be an integer >= 0", where, fields[1]);
      if (!ParseInt(fields[2], &step) || step < 0)
        ThrowInvalid("{}: column step = \"{}\": must be an integer >= 0", where, fields[2]);
      t.replan.push_back(replan);
      t.step.push_back(step);
    }
    for (std::size_t c = keys.size(); c < fields.size(); ++c) {
      double v = kNaN;
      if (!fields[c].empty() && !ParseDouble(fields[c], &v))
        ThrowInvalid("{}: column {} = \"{}\": must be a finite number or empty (NaN)", where,
                     t.columns[c - keys.size()], fields[c]);
      t.values.push_back(v);
    }
  }
  if (line_number == 0) ThrowInvalid("{}: empty file: expected \"# {} ...\"", source, t.format());
  if (expected_fields == 0) ThrowInvalid("{}: no header line", source);
  CheckReadable(t, source);
  return t;
}

LongTable FromJson(std::string_view text, const std::string& source, bool steps) {
  LongTable t;
  t.steps = steps;
  const Json doc = ParseJsonText(text, source);
  const auto fail = [&](const std::string& path, const Json& v, const char* rule) {
    ThrowInvalid("{}: {} = {}: {}", source, path, v.is_discarded() ? "<missing>" : BriefJson(v),
                 rule);
  };
  const Json missing(Json::value_t::discarded);
  const auto get = [&](const Json& obj, const char* key) -> const Json& {
    if (!obj.is_object()) return missing;
    const auto it = obj.find(key);
    return it == obj.end() ? missing : *it;
  };
  if (get(doc, "format") != t.format())
    fail("format", get(doc, "format"),
         steps ? "must be \"hindsight.steps/1\"" : "must be \"hindsight.scores/1\"");
  const Json& params = get(doc, "params");
  if (!params.is_object()) fail("params", params, "must be an object");
  const auto number = [&](const char* key, double* out) {
    const Json& v = get(params, key);
    if (!v.is_number()) fail(std::string("params.") + key, v, "must be a number");
    *out = v.get<double>();
  };
  number("beta", &t.params.beta);
  number("trfd_p", &t.params.trfd_p);
  const Json& min_k = get(params, "min_k");
  if (!min_k.is_number_integer()) fail("params.min_k", min_k, "must be an integer");
  t.params.min_k = min_k.get<int>();
  for (auto [key, out] :
       {std::pair{"metrics", &t.params.metrics}, std::pair{"source", &t.params.source}}) {
    const Json& v = get(params, key);
    if (!v.is_string()) fail(std::string("params.") + key, v, "must be a string");
    *out = v.get<std::string>();
  }
  const Json& columns = get(doc, "columns");
  if (!columns.is_array()) fail("columns", columns, "must be an array of strings");
  for (const Json& c : columns) {
    if (!c.is_string()) fail("columns", columns, "must be an array of strings");
    t.columns.push_back(c.get<std::string>());
  }
  CheckColumns(t.columns, source);  // before a message names a field after them
  const char* rows_key = steps ? "rows" : "scenes";
  const Json& rows = get(doc, rows_key);
  if (!rows.is_array()) fail(rows_key, rows, "must be an array");
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string path = fmt::format("{}[{}]", rows_key, r);
    const Json& scene = get(rows[r], "scene");
    if (!scene.is_string()) fail(path + ".scene", scene, "must be a string");
    t.scenes.push_back(scene.get<std::string>());
    if (steps) {
      for (auto [key, out] : {std::pair{"replan", &t.replan}, std::pair{"step", &t.step}}) {
        const Json& v = get(rows[r], key);
        if (!v.is_number_integer() || v.get<std::int64_t>() < 0)
          fail(path + "." + key, v, "must be an integer >= 0");
        out->push_back(v.get<std::int64_t>());
      }
    }
    const Json& values = get(rows[r], "values");
    if (!values.is_object()) fail(path + ".values", values, "must be an object");
    if (values.size() != t.columns.size())
      fail(path + ".values", values, "must have one entry per column");
    for (const std::string& c : t.columns) {
      const Json& v = get(values, c.c_str());
      if (v.is_null()) {
        t.values.push_back(kNaN);
      } else if (v.is_number()) {
        t.values.push_back(v.get<double>());
      } else {
        fail(path + ".values." + c, v, "must be a number or null");
      }
    }
  }
  CheckReadable(t, source);
  return t;
}

LongTable Long(const ScoreTable& s) {
  LongTable t;
  t.params = s.params;
  t.columns = s.columns;
  t.scenes = s.scenes;
  t.values = s.values;
  return t;
}

LongTable Long(const StepTable& s, const ScoreParams& params) {
  LongTable t;
  t.steps = true;
  t.params = params;
  t.columns = s.columns;
  t.scenes = s.scenes;
  t.replan.assign(s.replan.begin(), s.replan.end());
  t.step = s.step;
  t.values = s.values;
  return t;
}

ScoreTable ToScores(LongTable t) {
  return {std::move(t.params), std::move(t.columns), std::move(t.scenes), std::move(t.values)};
}

StepTable ToSteps(LongTable t, ScoreParams* params) {
  if (params != nullptr) *params = t.params;
  StepTable s;
  s.columns = std::move(t.columns);
  s.scenes = std::move(t.scenes);
  s.replan.assign(t.replan.begin(), t.replan.end());
  s.step = std::move(t.step);
  s.values = std::move(t.values);
  return s;
}

enum class FileKind { kCsv, kJson };

FileKind KindOf(const std::filesystem::path& path) {
  if (path.extension() == ".csv") return FileKind::kCsv;
  if (path.extension() == ".json") return FileKind::kJson;
  ThrowInvalid("{}: unknown score file extension \"{}\": must be .csv or .json", path.string(),
               path.extension().string());
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowIo("{}: cannot open: {}", path.string(), std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) ThrowIo("{}: read failed", path.string());
  return s.str();
}

std::string Serialize(const LongTable& t, FileKind kind) {
  return kind == FileKind::kCsv ? ToCsv(t) : ToJson(t).dump() + "\n";
}

LongTable Deserialize(const std::filesystem::path& path, bool steps) {
  const FileKind kind = KindOf(path);
  const std::string text = ReadText(path);
  return kind == FileKind::kCsv ? FromCsv(text, path.string(), steps)
                                : FromJson(text, path.string(), steps);
}

}  // namespace

std::string ScoreTableToCsv(const ScoreTable& table) { return ToCsv(Long(table)); }
std::string ScoreTableToJson(const ScoreTable& table) { return ToJson(Long(table)).dump(); }
ScoreTable ParseScoreTableCsv(std::string_view text, const std::string& source) {
  return ToScores(FromCsv(text, source, false));
}
ScoreTable ParseScoreTableJson(std::string_view text, const std::string& source) {
  return ToScores(FromJson(text, source, false));
}

std::string StepTableToCsv(const StepTable& table, const ScoreParams& params) {
  return ToCsv(Long(table, params));
}
std::string StepTableToJson(const StepTable& table, const ScoreParams& params) {
  return ToJson(Long(table, params)).dump();
}
StepTable ParseStepTableCsv(std::string_view text, const std::string& source, ScoreParams* params) {
  return ToSteps(FromCsv(text, source, true), params);
}
StepTable ParseStepTableJson(std::string_view text, const std::string& source,
                             ScoreParams* params) {
  return ToSteps(FromJson(text, source, true), params);
}

void WriteScoreTable(const ScoreTable& table, const std::filesystem::path& path) {
  WriteFileAtomically(path.string(), Serialize(Long(table), KindOf(path)));
}
ScoreTable ReadScoreTable(const std::filesystem::path& path) {
  return ToScores(Deserialize(path, false));
}
void WriteStepTable(const StepTable& table, const ScoreParams& params,
                    const std::filesystem::path& path) {
  WriteFileAtomically(path.string(), Serialize(Long(table, params), KindOf(path)));
}
StepTable ReadStepTable(const std::filesystem::path& path, ScoreParams* params) {
  return ToSteps(Deserialize(path, true), params);
}

}  // namespace hindsight

namespace hindsight {

std::string CsvQuoted(const std::string& field) { return CsvField(field); }
std::vector<std::string> SplitCsvLine(std::string_view line, const std::string& where) {
  return SplitCsv(line, where);
}
std::string_view PopLine(std::string_view* text) {
  const std::size_t nl = text->find('\n');
  std::string_view line = text->substr(0, nl);
  text->remove_prefix(nl == std::string_view::npos ? text->size() : nl + 1);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

std::vector<std::pair<std::string, std::string>> ParseHeaderParams(std::string_view line,
                                                                   std::string_view format,
                                                                   const std::string& where,
                                                                   std::string_view to_end_key) {
  const std::string prefix = fmt::format("# {}", format);
  if (line.substr(0, prefix.size()) != prefix ||
      (line.size() > prefix.size() && line[prefix.size()] != ' '))
    ThrowInvalid("{}: first line = \"{}\": must start with \"{}\"", where, line.substr(0, 60),
                 prefix);
  std::vector<std::pair<std::string, std::string>> params;
  std::string_view rest = line.substr(prefix.size());
  while (!rest.empty()) {
    rest.remove_prefix(std::min(rest.find_first_not_of(' '), rest.size()));
    if (rest.empty()) break;
    const std::size_t eq = rest.find('=');
    if (eq == std::string_view::npos)
      ThrowInvalid("{}: parameter \"{}\": must be key=value", where, rest.substr(0, 40));
    std::string key(rest.substr(0, eq));
    rest.remove_prefix(eq + 1);
    const std::size_t end = !to_end_key.empty() && key == to_end_key
                                ? rest.size()
                                : std::min(rest.find(' '), rest.size());
    params.emplace_back(std::move(key), std::string(rest.substr(0, end)));
    rest.remove_prefix(end);
  }
  return params;
}

std::string ShortestDouble(double v) { return FormatDouble(v); }

}  // namespace hindsight
