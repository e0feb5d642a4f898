hindsight_module(NAME report
  SOURCES svg.cc render.cc
  DEPS hindsight::scoring hindsight::log hindsight::geometry hindsight::metrics
  TESTS test/svg_test.cc test/render_test.cc
  TEST_DEPS hindsight::experiments)
