hindsight_module(NAME report
  SOURCES svg.cc render.cc socialnav_figure.cc
  DEPS hindsight::scoring hindsight::log hindsight::geometry hindsight::metrics hindsight::navstudy
  TESTS test/svg_test.cc test/render_test.cc test/socialnav_figure_test.cc
  TEST_DEPS hindsight::experiments)
