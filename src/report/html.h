// HTML pieces shared by the report pages (driving/report/dataset_report.h,
// driving/report/casestudy_report.h): the page's stylesheet and tables with a
// caption, a header row and right-aligned numeric columns. Pure and
// deterministic; the HTML is also well-formed XML.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hindsight {

/// The stylesheet of a report page (layout, tables, figures, notes), to go in
/// its <style> element together with kChartCss (report/chart.h).
extern const std::string_view kReportPageCss;

/// A column of an HtmlTable.
struct HtmlTableColumn {
  std::string header;    ///< plain text (escaped when written)
  bool numeric = false;  ///< right-aligned, tabular digits
  std::string tooltip;   ///< plain text; a title attribute on the header when not empty
};

/// A table: `id` (may be empty), a caption (plain text, may be empty), the
/// header row and `rows` of cells that are already HTML (escape plain text
/// with EscapeXml). A row index in `group_starts` is drawn with a rule above
/// it (the first row of a group). Aborts when a row does not have one cell
/// per column (a broken invariant).
std::string HtmlTable(std::string_view id, std::string_view caption,
                      std::span<const HtmlTableColumn> columns,
                      const std::vector<std::vector<std::string>>& rows,
                      std::span<const std::size_t> group_starts = {});

/// `bytes` in Base64 (RFC 4648, with padding), e.g. for a data: URI.
std::string Base64(std::string_view bytes);

}  // namespace hindsight
