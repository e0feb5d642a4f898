#include "driving/io/fdr_file.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <charconv>
#include <cmath>

#include "core/error.h"
#include "driving/io/score_files.h"
#include "storage/atomic_file.h"

namespace hindsight {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::vector<std::string> kHeader = {"scene",        "score",   "p",
                                          "bh_threshold", "flagged", "q_value"};

std::string Number(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return ShortestDouble(v);
}

// "" -> NaN; "inf" / "-inf" allowed only where `infinite` says so.
bool ParseNumber(std::string_view s, double* out, bool infinite = false) {
  if (s.empty()) {
    *out = kNaN;
    return true;
  }
  if (infinite && (s == "-inf" || s == "inf")) {
    *out = s == "inf" ? std::numeric_limits<double>::infinity()
                      : -std::numeric_limits<double>::infinity();
    return true;
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*out);
}

bool ParseCount(std::string_view s, std::size_t* out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

void ParseParams(std::string_view line, const std::string& where, FdrFile* f) {
  for (const auto& [key, value] : ParseHeaderParams(line, kFdrFormat, where)) {
    const bool ok = key == "column"         ? (f->column = value, !value.empty())
                    : key == "q"            ? ParseNumber(value, &f->q) && f->q > 0 && f->q < 1
                    : key == "m"            ? ParseCount(value, &f->m)
                    : key == "n_ref"        ? ParseCount(value, &f->n_ref)
                    : key == "k"            ? ParseCount(value, &f->k)
                    : key == "p_cutoff"     ? ParseNumber(value, &f->p_cutoff)
                    : key == "score_cutoff" ? ParseNumber(value, &f->score_cutoff, true)
                                            : true;  // unknown parameters are ignored
    if (!ok) ThrowInvalid("{}: parameter {} = \"{}\": not a valid value", where, key, value);
  }
  if (f->column.empty() || f->q == 0.0)
    ThrowInvalid("{}: the first line must give column= and q=", where);
}

}  // namespace

FdrFile MakeFdrFile(const ScoreTable& test, const FdrResult& r, std::string scores,
                    std::string reference) {
  FdrFile f;
  f.column = r.column;
  f.q = r.q;
  f.m = r.m;
  f.n_ref = r.n_ref;
  f.k = r.k;
  f.p_cutoff = r.p_cutoff;
  f.score_cutoff = r.score_cutoff;
  f.scores = std::move(scores);
  f.reference = std::move(reference);
  for (const FdrScene& s : r.scenes)
    f.rows.push_back({test.scenes[s.index], s.score, s.p, s.threshold, s.flagged, s.adjusted});
  return f;
}

std::string FdrFileToCsv(const FdrFile& f) {
  for (const std::string* path : {&f.scores, &f.reference})
    if (path->find_first_of("\r\n") != std::string::npos)
      ThrowInvalid("fdr file: the path \"{}\" holds a line break", *path);
  std::string out = fmt::format(
      "# {} column={} q={} m={} n_ref={} k={} p_cutoff={} score_cutoff={}\n", kFdrFormat, f.column,
      Number(f.q), f.m, f.n_ref, f.k, Number(f.p_cutoff), Number(f.score_cutoff));
  out += fmt::format("# scores: {}\n# reference: {}\n", f.scores, f.reference);
  out += fmt::format("{}\n", fmt::join(kHeader, ","));
  for (const FdrFileRow& row : f.rows) {
    if (row.scene.find_first_of("\r\n") != std::string::npos)
      ThrowInvalid("fdr file: scene id \"{}\" holds a line break", row.scene);
    out +=
        fmt::format("{},{},{},{},{},{}\n", CsvQuoted(row.scene), Number(row.score), Number(row.p),
                    Number(row.bh_threshold), row.flagged ? 1 : 0, Number(row.q_value));
  }
  return out;
}

FdrFile ParseFdrFileCsv(std::string_view text, const std::string& source) {
  FdrFile f;
  std::size_t line_number = 0;
  bool header = false;
  while (!text.empty()) {
    const std::string_view line = PopLine(&text);
    ++line_number;
    const std::string where = fmt::format("{}:{}", source, line_number);
    if (line_number == 1) {
      ParseParams(line, where, &f);
      continue;
    }
    if (line.empty()) continue;
    if (!header && line.starts_with('#')) {
      constexpr std::string_view kScores = "# scores: ", kReference = "# reference: ";
      if (line.starts_with(kScores)) f.scores = std::string(line.substr(kScores.size()));
      if (line.starts_with(kReference)) f.reference = std::string(line.substr(kReference.size()));
      continue;
    }
    const std::vector<std::string> fields = SplitCsvLine(line, where);
    if (!header) {
      if (fields != kHeader)
        ThrowInvalid("{}: header = \"{}\": must be \"{}\"", where, line.substr(0, 80),
                     fmt::join(kHeader, ","));
      header = true;
      continue;
    }
    if (fields.size() != kHeader.size())
      ThrowInvalid("{}: {} fields: the header has {}", where, fields.size(), kHeader.size());
    FdrFileRow row;
    row.scene = fields[0];
    if (!ParseNumber(fields[1], &row.score))
      ThrowInvalid("{}: column score = \"{}\": must be a finite number or empty", where, fields[1]);
    const auto probability = [&](std::size_t c, double* out) {
      if (!ParseNumber(fields[c], out) || *out < 0 || *out > 1)
        ThrowInvalid("{}: column {} = \"{}\": must be a number in [0, 1] or empty", where,
                     kHeader[c], fields[c]);
    };
    probability(2, &row.p);
    probability(3, &row.bh_threshold);
    probability(5, &row.q_value);
    if (fields[4] != "0" && fields[4] != "1")
      ThrowInvalid("{}: column flagged = \"{}\": must be 0 or 1", where, fields[4]);
    row.flagged = fields[4] == "1";
    if (row.flagged && std::isnan(row.p))
      ThrowInvalid("{}: scene {} is flagged without a p-value", where, row.scene);
    f.rows.push_back(std::move(row));
  }
  if (line_number == 0) ThrowInvalid("{}: empty file: expected \"# {} ...\"", source, kFdrFormat);
  if (!header) ThrowInvalid("{}: no header line", source);
  std::size_t flagged = 0;
  for (const FdrFileRow& row : f.rows) flagged += row.flagged ? 1 : 0;
  if (flagged != f.k)
    ThrowInvalid("{}: k = {} on the first line, but {} rows are flagged", source, f.k, flagged);
  return f;
}

void WriteFdrFile(const FdrFile& file, const std::filesystem::path& path) {
  if (path.extension() != ".csv")
    ThrowInvalid("{}: a p-value file must end in .csv", path.string());
  WriteFileAtomically(path.string(), FdrFileToCsv(file));
}

FdrFile ReadFdrFile(const std::filesystem::path& path) {
  if (path.extension() != ".csv")
    ThrowInvalid("{}: a p-value file must end in .csv", path.string());
  return ParseFdrFileCsv(ReadWholeFile(path.string()), path.string());
}

}  // namespace hindsight
