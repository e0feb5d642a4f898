# The domain-free drawing layer every figure and page uses: the world → pixel
# frame and its SVG elements (canvas), SVG numbers, paths and colours (svg),
# charts (chart) and HTML pages (html). The driving pages are in
# driving/report/, the social-navigation and perception figures in their own
# domains.
hindsight_module(NAME report
  SOURCES canvas.cc svg.cc chart.cc html.cc
  DEPS hindsight::core nlohmann_json::nlohmann_json
  TESTS test/canvas_test.cc test/svg_test.cc test/chart_test.cc)
