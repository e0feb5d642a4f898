#include "driving/report/casestudy_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/error.h"
#include "report/chart.h"
#include "report/html.h"
#include "report/svg.h"

namespace hindsight {
namespace {

using Json = nlohmann::ordered_json;

constexpr std::string_view kDash = "\u2013";
constexpr std::string_view kPlusMinus = " \u00b1 ";

// --- parsing ------------------------------------------------------------------

CaseStudyValue ToValue(const Json& v, const std::string& where) {
  if (v.is_null()) return std::monostate{};
  if (v.is_boolean()) return v.get<bool>();
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(INT64_MAX)) return static_cast<double>(u);
    return static_cast<std::int64_t>(u);
  }
  if (v.is_number_integer()) return v.get<std::int64_t>();
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) return v.get<std::string>();
  ThrowInvalid("{}: must be a number, string, boolean or null (got {})", where, v.type_name());
}

CaseStudyRow ToRow(const Json& v, const std::string& where) {
  if (!v.is_object()) ThrowInvalid("{}: must be an object (got {})", where, v.type_name());
  CaseStudyRow row;
  for (const auto& [key, value] : v.items())
    row.cells.emplace_back(key, ToValue(value, where + "." + key));
  return row;
}

std::vector<CaseStudyRow> ToRows(const Json& doc, const char* member, const std::string& source) {
  std::vector<CaseStudyRow> rows;
  const auto it = doc.find(member);
  if (it == doc.end() || it->is_null()) return rows;
  if (!it->is_array())
    ThrowInvalid("{}: {}: must be an array (got {})", source, member, it->type_name());
  for (std::size_t i = 0; i < it->size(); ++i)
    rows.push_back(ToRow((*it)[i], fmt::format("{}: {}[{}]", source, member, i)));
  return rows;
}

// --- cells --------------------------------------------------------------------

bool IsNumeric(const CaseStudyValue& v) {
  return std::holds_alternative<std::int64_t>(v) || std::holds_alternative<double>(v);
}

// A value as plain text: integers as written, other numbers with 3
// significant digits, flags yes / no, null "–".
std::string PlainText(const CaseStudyValue& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return fmt::format("{}", *i);
  if (const auto* d = std::get_if<double>(&v)) return FormatSignificant(*d);
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "yes" : "no";
  return std::string(kDash);
}

// A standard deviation: 2 significant digits (the mean beside it has 3).
std::string StdText(const CaseStudyValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return FormatSignificant(*d, 2);
  return PlainText(v);
}

std::string CellHtml(const CaseStudyRow& row, std::string_view key) {
  const CaseStudyValue* v = row.Find(key);
  return v ? EscapeXml(PlainText(*v)) : std::string(kDash);
}

// "ADE (m)" -> {"ADE", " (m)"}; "severity (pooled)" stays whole (not a unit).
std::pair<std::string, std::string> SplitUnit(const std::string& header) {
  static const std::set<std::string> kUnits{" (m)", " (%)", " (s)", " (m/s)"};
  const std::size_t open = header.rfind(" (");
  if (open != std::string::npos && kUnits.contains(header.substr(open)))
    return {header.substr(0, open), header.substr(open)};
  return {header, ""};
}

// A table column made from the rows' keys.
struct KeyColumn {
  HtmlTableColumn column;
  std::function<std::string(const CaseStudyRow&)> cell;
};

// Columns for every key of `rows` (in order of first appearance) not in
// `skip`; X_mean / X_std and mean_X / std_X pairs as one "mean ± std" column.
std::vector<KeyColumn> KeyColumns(const std::vector<CaseStudyRow>& rows,
                                  const std::set<std::string>& skip) {
  std::vector<std::string> keys;
  std::set<std::string> seen;
  std::set<std::string> numeric;
  for (const auto& row : rows) {
    for (const auto& [k, v] : row.cells) {
      if (seen.insert(k).second) keys.push_back(k);
      if (IsNumeric(v)) numeric.insert(k);
    }
  }
  std::vector<KeyColumn> out;
  std::set<std::string> used;
  for (const std::string& k : keys) {
    if (skip.contains(k) || used.contains(k)) continue;
    std::string base, std_key;
    if (k.ends_with("_mean") && seen.contains(k.substr(0, k.size() - 5) + "_std")) {
      base = k.substr(0, k.size() - 5), std_key = base + "_std";
    } else if (k.starts_with("mean_") && seen.contains("std_" + k.substr(5))) {
      base = k.substr(5), std_key = "std_" + base;
    }
    if (!std_key.empty() && !skip.contains(std_key)) {
      used.insert(std_key);
      const auto [name, unit] = SplitUnit(CaseStudyHeader(base));
      out.push_back({{name + " mean" + std::string(kPlusMinus) + "std" + unit, true,
                      fmt::format("{} ± {}", k, std_key)},
                     [k, std_key](const CaseStudyRow& row) {
                       const CaseStudyValue* m = row.Find(k);
                       const CaseStudyValue* s = row.Find(std_key);
                       if (!m || std::holds_alternative<std::monostate>(*m))
                         return std::string(kDash);
                       std::string text = PlainText(*m);
                       if (s && !std::holds_alternative<std::monostate>(*s))
                         text += std::string(kPlusMinus) + StdText(*s);
                       return EscapeXml(text);
                     }});
      continue;
    }
    out.push_back({{CaseStudyHeader(k), numeric.contains(k), k},
                   [k](const CaseStudyRow& row) { return CellHtml(row, k); }});
  }
  return out;
}

// A table of `rows` with `leading` columns first, then KeyColumns of the
// remaining keys; a rule above each new value of `group_key` (when given).
std::string RowsTable(const std::string& id, const std::string& caption,
                      const std::vector<CaseStudyRow>& rows, std::vector<KeyColumn> leading,
                      const std::set<std::string>& leading_keys, const std::string& group_key) {
  if (rows.empty())
    return fmt::format("<p id=\"{}\" class=\"note\">{}: no rows in tables.json.</p>\n", id,
                       EscapeXml(caption));
  std::vector<KeyColumn> columns = std::move(leading);
  for (auto& c : KeyColumns(rows, leading_keys)) columns.push_back(std::move(c));
  std::vector<HtmlTableColumn> header;
  for (const auto& c : columns) header.push_back(c.column);
  std::vector<std::vector<std::string>> cells;
  std::vector<std::size_t> groups;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::vector<std::string> line;
    for (const auto& c : columns) line.push_back(c.cell(rows[r]));
    cells.push_back(std::move(line));
    if (!group_key.empty() && r > 0 && rows[r].Text(group_key) != rows[r - 1].Text(group_key))
      groups.push_back(r);
  }
  return HtmlTable(id, caption, header, cells, groups);
}

KeyColumn Plain(const std::string& key) {
  return {{CaseStudyHeader(key), false, key},
          [key](const CaseStudyRow& row) { return CellHtml(row, key); }};
}

// Table 2 / 3 rows: grouped by "group" (first), keeping each group's rows in
// file order, groups in order of first appearance.
std::vector<CaseStudyRow> GroupedRows(const std::vector<CaseStudyRow>& rows) {
  std::vector<std::string> order;
  for (const auto& r : rows)
    if (std::find(order.begin(), order.end(), r.Text("group")) == order.end())
      order.push_back(r.Text("group"));
  std::vector<CaseStudyRow> out;
  for (const auto& g : order)
    for (const auto& r : rows)
      if (r.Text("group") == g) out.push_back(r);
  return out;
}

// Table 1 / 2 / 3: the identifying keys first.
std::string KeyedTable(const std::string& id, const std::string& caption,
                       const std::vector<CaseStudyRow>& rows,
                       const std::vector<std::string>& identifying, bool grouped) {
  std::vector<KeyColumn> leading;
  std::set<std::string> keys;
  for (const auto& k : identifying) {
    const bool present = std::any_of(rows.begin(), rows.end(),
                                     [&](const CaseStudyRow& r) { return r.Find(k) != nullptr; });
    if (!present) continue;
    leading.push_back(Plain(k));
    keys.insert(k);
  }
  return RowsTable(id, caption, grouped ? GroupedRows(rows) : rows, std::move(leading), keys,
                   grouped ? "group" : "");
}

std::string ContrastsTable(const std::string& id, const std::vector<CaseStudyRow>& rows) {
  std::vector<KeyColumn> leading;
  for (const char* k : {"group", "measure"}) leading.push_back(Plain(k));
  leading.push_back({{"contrast (A \u2212 B)", false, "a \u2212 b"}, [](const CaseStudyRow& r) {
                       return EscapeXml(r.Text("a") + " \u2212 " + r.Text("b"));
                     }});
  leading.push_back({{"estimate", true, "estimate"},
                     [](const CaseStudyRow& r) { return CellHtml(r, "estimate"); }});
  leading.push_back({{"bootstrap CI", true,
                      "[ci_low, ci_high]; not testable when the scenes allow too few "
                      "distinct outcomes"},
                     [](const CaseStudyRow& r) {
                       const CaseStudyValue* t = r.Find("testable");
                       if (t && std::holds_alternative<bool>(*t) && !std::get<bool>(*t))
                         return std::string("not testable at this N");
                       return EscapeXml(fmt::format("[{}, {}]",
                                                    FormatSignificant(r.Number("ci_low")),
                                                    FormatSignificant(r.Number("ci_high"))));
                     }});
  const std::set<std::string> keys{"group",    "measure", "a",       "b",
                                   "estimate", "ci_low",  "ci_high", "testable"};
  return RowsTable(id, "Contrasts: differences A \u2212 B with bootstrap confidence intervals",
                   rows, std::move(leading), keys, "group");
}

std::string TestsTable(const std::string& id, const std::vector<CaseStudyRow>& rows) {
  std::vector<KeyColumn> leading;
  for (const char* k : {"name", "group", "statistic", "p_value", "min_p"}) {
    KeyColumn c = Plain(k);
    c.column.numeric = std::string_view(k) != "name" && std::string_view(k) != "group";
    leading.push_back(std::move(c));
  }
  const std::set<std::string> keys{"name", "group", "statistic", "p_value", "min_p"};
  return RowsTable(id, "Permutation tests: p-value and the smallest p this number of scenes allows",
                   rows, std::move(leading), keys, "");
}

// The "key = value · ..." line of a flat row.
std::string KeyValueLine(const CaseStudyRow& row) {
  std::vector<std::string> parts;
  for (const auto& [k, v] : row.cells) {
    const auto* d = std::get_if<double>(&v);
    parts.push_back(EscapeXml(k + " = " + (d ? fmt::format("{:.6g}", *d) : PlainText(v))));
  }
  return fmt::format("{}", fmt::join(parts, " \u00b7 "));
}

}  // namespace

// --- CaseStudyRow ---------------------------------------------------------------

const CaseStudyValue* CaseStudyRow::Find(std::string_view key) const {
  for (const auto& [k, v] : cells)
    if (k == key) return &v;
  return nullptr;
}

double CaseStudyRow::Number(std::string_view key) const {
  const CaseStudyValue* v = Find(key);
  if (!v) return std::numeric_limits<double>::quiet_NaN();
  if (const auto* i = std::get_if<std::int64_t>(v)) return static_cast<double>(*i);
  if (const auto* d = std::get_if<double>(v)) return *d;
  return std::numeric_limits<double>::quiet_NaN();
}

std::string CaseStudyRow::Text(std::string_view key) const {
  const CaseStudyValue* v = Find(key);
  return v ? PlainText(*v) : std::string();
}

// --- reading --------------------------------------------------------------------

CaseStudyTables ParseCaseStudyTables(std::string_view json_text, const std::string& source) {
  Json doc;
  try {
    doc = Json::parse(json_text);
  } catch (const nlohmann::json::parse_error& e) {
    ThrowInvalid("{}: not JSON ({})", source, e.what());
  }
  if (!doc.is_object()) ThrowInvalid("{}: must be a JSON object (got {})", source, doc.type_name());
  const auto format = doc.find("format");
  if (format == doc.end() || !format->is_string() || format->get<std::string>() != kCaseStudyFormat)
    ThrowInvalid("{}: format = {}: must be \"{}\"", source,
                 format == doc.end() ? std::string("(missing)") : format->dump(), kCaseStudyFormat);
  CaseStudyTables t;
  t.source = source;
  if (const auto it = doc.find("title"); it != doc.end() && !it->is_null()) {
    if (!it->is_string()) ThrowInvalid("{}: title: must be a string", source);
    t.title = it->get<std::string>();
  }
  if (t.title.empty()) {
    const std::filesystem::path p(source);
    t.title = p.has_parent_path() ? p.parent_path().filename().string() : source;
  }
  for (const auto& [member, row] : {std::pair{"options", &t.options}, {"tail", &t.tail}}) {
    const auto it = doc.find(member);
    if (it != doc.end() && !it->is_null()) *row = ToRow(*it, fmt::format("{}: {}", source, member));
  }
  t.table1 = ToRows(doc, "table1", source);
  t.table2 = ToRows(doc, "table2", source);
  t.table3 = ToRows(doc, "table3", source);
  t.contrasts = ToRows(doc, "contrasts", source);
  t.tests = ToRows(doc, "tests", source);
  t.dose_response = ToRows(doc, "dose_response", source);
  if (const auto it = doc.find("dose_base"); it != doc.end() && !it->is_null()) {
    if (!it->is_number())
      ThrowInvalid("{}: dose_base: must be a number or null (got {})", source, it->type_name());
    t.dose_base = it->get<double>();
  }
  if (const auto it = doc.find("rows"); it != doc.end() && !it->is_null()) {
    if (!it->is_array())
      ThrowInvalid("{}: rows: must be an array (got {})", source, it->type_name());
    t.rows = it->size();
  }
  return t;
}

CaseStudyTables ReadCaseStudyTables(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "tables.json";
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowIo("{}: cannot read (is {} a case-study folder?)", path.string(), dir.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) ThrowIo("{}: read failed", path.string());
  return ParseCaseStudyTables(text.str(), path.string());
}

std::string CaseStudyHeader(std::string_view key) {
  static const std::map<std::string_view, std::string_view> kKnown{
      {"p_value", "p"},
      {"min_p", "smallest p at this N"},
      {"distinct_outcomes", "distinct outcomes"},
      {"high_scenes", "high-regret scenes in the set"},
      {"with_collision", "with a collision"},
      {"grm_above_0_01", "GRM > 0.01"},
      {"ci_low", "CI low"},
      {"ci_high", "CI high"},
      {"a", "A"},
      {"b", "B"},
      {"severity_pooled", "severity (pooled)"},
      {"severity_scene", "severity (per scene)"},
      {"exact", "exact"},
  };
  if (const auto it = kKnown.find(key); it != kKnown.end()) return std::string(it->second);
  std::vector<std::string> words;
  std::string word;
  for (const char c : key) {
    if (c == '_') {
      if (!word.empty()) words.push_back(word);
      word.clear();
    } else {
      word += c;
    }
  }
  if (!word.empty()) words.push_back(word);
  std::string prefix, unit;
  if (words.size() > 1 && words.front() == "paper") {
    prefix = "paper: ";
    words.erase(words.begin());
  }
  static const std::map<std::string, std::string> kUnits{
      {"m", " (m)"}, {"pct", " (%)"}, {"s", " (s)"}, {"mps", " (m/s)"}};
  if (words.size() > 1) {
    if (const auto it = kUnits.find(words.back()); it != kUnits.end()) {
      unit = it->second;
      words.pop_back();
    }
  }
  static const std::map<std::string, std::string> kWords{
      {"ade", "ADE"},   {"fde", "FDE"}, {"grm", "GRM"}, {"rm", "RM"},
      {"trfd", "TRFD"}, {"ci", "CI"},   {"ft", "FT"},   {"n", "N"}};
  std::string joined;
  for (const auto& w : words) {
    if (!joined.empty()) joined += ' ';
    const auto it = kWords.find(w);
    joined += it != kWords.end() ? it->second : w;
  }
  if (!prefix.empty()) {
    const std::string rest(key.substr(6));
    if (const auto it = kKnown.find(rest); it != kKnown.end()) joined = std::string(it->second);
  }
  return prefix + joined + unit;
}

std::string DoseResponseSvg(const CaseStudyTables& t, const std::string& id) {
  struct Point {
    double x, mean, std;
    std::string x_text, seeds;
  };
  std::vector<Point> points;
  for (const auto& r : t.dose_response) {
    const double x = r.Number("high_scenes"), m = r.Number("collision_cost_mean");
    if (std::isfinite(x) && std::isfinite(m))
      points.push_back(
          {x, m, r.Number("collision_cost_std"), r.Text("high_scenes"), r.Text("seeds")});
  }
  if (points.empty())
    return fmt::format(
        "<p id=\"{}\" class=\"note\">Dose-response: no point with a number of high-regret scenes "
        "and a collision cost in tables.json.</p>\n",
        EscapeXml(id));
  std::stable_sort(points.begin(), points.end(),
                   [](const Point& a, const Point& b) { return a.x < b.x; });
  double y_lo = 0.0, y_hi = 0.0;
  for (const Point& p : points) {
    const double s = std::isfinite(p.std) ? p.std : 0.0;
    y_lo = std::min(y_lo, p.mean - s);
    y_hi = std::max(y_hi, p.mean + s);
  }
  const bool has_base = std::isfinite(t.dose_base);
  if (has_base) y_lo = std::min(y_lo, t.dose_base), y_hi = std::max(y_hi, t.dose_base);
  const NiceRange xr = MakeNiceRange(std::min(0.0, points.front().x), points.back().x, 8);
  const NiceRange yr = MakeNiceRange(y_lo, y_hi, 6);
  constexpr double kW = 700, kH = 340, kL = 76, kR = 220, kT = 16, kB = 56;
  const LinearScale sx{xr.lo, xr.hi, kL, kW - kR};
  const LinearScale sy{yr.lo, yr.hi, kH - kB, kT};
  std::string out = SvgOpenInline(
      kW, kH, id,
      "Dose-response: collision cost on held-out high scenes against high-regret scenes in the "
      "fine-tuning set");
  out +=
      "<title>Collision cost on the held-out high scenes against the number of high-regret "
      "scenes in the fine-tuning set</title>\n";
  std::vector<AxisTick> xt, yt;
  for (const double v : yr.Ticks()) yt.push_back({sy(v), yr.Label(v)});
  for (const double v : xr.Ticks()) xt.push_back({sx(v), xr.Label(v)});
  out += YAxisSvg(yt, kL, kH - kB, kT, kW - kR, "collision cost, held-out high scenes", 54);
  out += XAxisSvg(xt, kL, kW - kR, kH - kB,
                  "high-regret scenes in the fine-tuning set (count; the rest random)");
  if (has_base) {
    out += fmt::format(
        "<path class=\"ref\" stroke=\"#555555\" d=\"M{} {}H{}\"><title>base model: {}</title>"
        "</path>\n",
        SvgNumber(kL), SvgNumber(sy(t.dose_base)), SvgNumber(kW - kR),
        FormatSignificant(t.dose_base));
  }
  std::vector<Point2> line;
  for (const Point& p : points) line.push_back({sx(p.x), sy(p.mean)});
  if (line.size() >= 2)
    out += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"#b2182b\" stroke-width=\"2\"/>\n",
                       SvgPathData(line));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    const double x = line[i].x_m;
    if (std::isfinite(p.std) && p.std > 0) {
      const double y0 = sy(p.mean - p.std), y1 = sy(p.mean + p.std);
      out += fmt::format(
          "<path d=\"M{0} {1}V{2}M{3} {1}h10M{3} {2}h10\" stroke=\"#7a0010\" "
          "stroke-width=\"1.4\" fill=\"none\"/>\n",
          SvgNumber(x), SvgNumber(y0), SvgNumber(y1), SvgNumber(x - 5));
    }
    out += fmt::format(
        "<circle cx=\"{}\" cy=\"{}\" r=\"4.5\" fill=\"#b2182b\" stroke=\"#7a0010\"><title>{} "
        "high-regret scenes: collision cost {}{}{}</title></circle>\n",
        SvgNumber(x), SvgNumber(line[i].y_m), EscapeXml(p.x_text), FormatSignificant(p.mean),
        std::isfinite(p.std) ? std::string(kPlusMinus) + FormatSignificant(p.std, 2) : "",
        p.seeds.empty() ? "" : " over " + EscapeXml(p.seeds) + " seeds");
  }
  // Legend, right of the plot.
  const double lx = kW - kR + 18;
  out += fmt::format(
      "<path d=\"M{0} {1}h26\" stroke=\"#b2182b\" stroke-width=\"2\"/><circle cx=\"{2}\" "
      "cy=\"{1}\" r=\"4.5\" fill=\"#b2182b\" stroke=\"#7a0010\"/>\n"
      "<text class=\"lg\" x=\"{3}\" y=\"{4}\">fine-tuned model</text>\n"
      "<text class=\"tk\" x=\"{3}\" y=\"{5}\">mean \u00b1 std over seeds</text>\n",
      SvgNumber(lx), SvgNumber(kT + 20), SvgNumber(lx + 13), SvgNumber(lx + 34), SvgNumber(kT + 24),
      SvgNumber(kT + 40));
  if (has_base) {
    out += fmt::format(
        "<path class=\"ref\" stroke=\"#555555\" d=\"M{0} {1}h26\"/>\n"
        "<text class=\"lg\" x=\"{2}\" y=\"{3}\">base model</text>\n"
        "<text class=\"tk\" x=\"{2}\" y=\"{4}\">(not fine-tuned): {5}</text>\n",
        SvgNumber(lx), SvgNumber(kT + 66), SvgNumber(lx + 34), SvgNumber(kT + 70),
        SvgNumber(kT + 86), FormatSignificant(t.dose_base));
  }
  out += "</svg>\n";
  return out;
}

std::string RenderCaseStudySection(const CaseStudyTables& t, int index) {
  const std::string id = fmt::format("casestudy-{}", index);
  std::string out = fmt::format("<section id=\"{}\">\n<h2>Case study {}: {}</h2>\n", id, index,
                                EscapeXml(t.title));
  out += fmt::format("<p class=\"note\">From {}.</p>\n", EscapeXml(t.source));
  if (!t.options.cells.empty())
    out += fmt::format("<p class=\"opts\">options: {}</p>\n", KeyValueLine(t.options));

  out += "<h3>The tail: scenes where regret or collisions happen</h3>\n";
  CaseStudyRow tail = t.tail;
  std::string note;
  std::erase_if(tail.cells, [&](const auto& cell) {
    if (cell.first != "note") return false;
    note = PlainText(cell.second);
    return true;
  });
  if (tail.cells.empty()) {
    out += fmt::format("<p id=\"{}-tail\" class=\"note\">No tail measurement in tables.json.</p>\n",
                       id);
  } else {
    out += RowsTable(id + "-tail", "Scenes of the deployment, and how many are in the tail", {tail},
                     {}, {}, "");
  }
  if (!note.empty()) out += fmt::format("<p class=\"note\">{}</p>\n", EscapeXml(note));

  out += "<h3>Table 1: open loop (prediction error)</h3>\n";
  out += KeyedTable(id + "-table1", "Table 1: displacement errors of each model, per split (m)",
                    t.table1, {"method", "split"}, false);
  out += "<h3>Table 2: closed loop, per group of held-out scenes</h3>\n";
  out += KeyedTable(id + "-table2",
                    "Table 2: closed-loop collision cost, severity and regret of each fine-tuning "
                    "method, per group",
                    t.table2, {"group", "method"}, true);
  out += "<h3>Table 3: ablations</h3>\n";
  out += KeyedTable(id + "-table3", "Table 3: ablations of the regret-based selection", t.table3,
                    {"group", "ablation", "method"}, true);
  out += "<h3>Contrasts</h3>\n";
  out += ContrastsTable(id + "-contrasts", t.contrasts);
  out += "<h3>Permutation tests</h3>\n";
  out += TestsTable(id + "-tests", t.tests);
  out += "<h3>Dose-response</h3>\n<figure>\n";
  out += DoseResponseSvg(t, id + "-dose-response");
  out +=
      "<figcaption>Collision cost on the held-out high-regret scenes after fine-tuning on sets "
      "with more and more high-regret scenes (the rest drawn at random): mean over seeds, error "
      "bars one standard deviation; the dashed line is the base model before "
      "fine-tuning.</figcaption>\n</figure>\n";
  out += fmt::format(
      "<p class=\"note\">{} per-scene row{} in tables.json (not shown; the tables above are "
      "computed from them).</p>\n",
      t.rows, t.rows == 1 ? "" : "s");
  out += "</section>\n";
  return out;
}

}  // namespace hindsight
