# The domain-free drawing layer every figure and page uses: the SVG canvas
# (svg), charts (chart) and HTML pages (html). The driving pages are in
# driving/report/, the social-navigation and perception figures in their own
# domains.
hindsight_module(NAME report
  SOURCES svg.cc chart.cc html.cc
  DEPS hindsight::core nlohmann_json::nlohmann_json
  TESTS test/svg_test.cc test/chart_test.cc)
