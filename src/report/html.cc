#include "report/html.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>

#include "core/error.h"
#include "report/svg.h"

namespace hindsight {

const std::string_view kReportPageCss =
    "body{font-family:sans-serif;margin:20px auto;max-width:1120px;padding:0 16px;"
    "color:#111111;line-height:1.4}"
    "h1{font-size:22px;margin:0 0 6px 0}"
    "h2{font-size:18px;margin:28px 0 6px 0;padding-top:8px;border-top:1px solid #cccccc}"
    "h3{font-size:15px;margin:18px 0 4px 0}"
    "p{margin:4px 0 8px 0;font-size:14px}"
    "nav ol{margin:4px 0 8px 0;font-size:14px}"
    "figure{margin:8px 0 14px 0}"
    "figcaption{font-size:13px;color:#333333;max-width:900px}"
    ".note{font-size:13px;color:#555555}"
    ".opts{font-family:monospace;font-size:12px;color:#333333}"
    ".tw{overflow-x:auto;max-width:100%}"
    "table{border-collapse:collapse;font-size:13px;margin:6px 0 12px 0}"
    "caption{text-align:left;font-size:13px;color:#333333;padding:2px 0 4px 0;"
    "white-space:nowrap}"
    "th,td{padding:3px 6px;border-bottom:1px solid #e2e2e2;vertical-align:top}"
    "th{vertical-align:bottom}"
    "th{background:#f2f2f2;text-align:left;font-weight:600;border-bottom:1px solid #999999}"
    "td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}"
    "th.n{text-align:right}"
    ".id{white-space:nowrap}"
    "tr.g td{border-top:2px solid #999999}"
    "table.kv th{background:none;border-bottom:1px solid #e2e2e2;font-weight:normal;color:#333333}"
    "a{color:#1452c8}";

std::string HtmlTable(std::string_view id, std::string_view caption,
                      std::span<const HtmlTableColumn> columns,
                      const std::vector<std::vector<std::string>>& rows,
                      std::span<const std::size_t> group_starts) {
  std::string out = "<div class=\"tw\">";
  out += id.empty() ? "<table>\n" : fmt::format("<table id=\"{}\">\n", EscapeXml(id));
  if (!caption.empty()) out += fmt::format("<caption>{}</caption>\n", EscapeXml(caption));
  out += "<thead><tr>";
  for (const HtmlTableColumn& c : columns) {
    out += fmt::format("<th{}{}>{}</th>", c.numeric ? " class=\"n\"" : "",
                       c.tooltip.empty() ? "" : fmt::format(" title=\"{}\"", EscapeXml(c.tooltip)),
                       EscapeXml(c.header));
  }
  out += "</tr></thead>\n<tbody>\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    HINDSIGHT_CHECK(rows[r].size() == columns.size());
    const bool group =
        r > 0 && std::find(group_starts.begin(), group_starts.end(), r) != group_starts.end();
    out += group ? "<tr class=\"g\">" : "<tr>";
    for (std::size_t c = 0; c < columns.size(); ++c)
      out += fmt::format("<td{}>{}</td>", columns[c].numeric ? " class=\"n\"" : "", rows[r][c]);
    out += "</tr>\n";
  }
  out += "</tbody>\n</table>\n</div>\n";
  return out;
}

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k)
      v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? kAlphabet[(v >> (18 - 6 * k)) & 0x3f] : '=';
  }
  return out;
}

}  // namespace hindsight
