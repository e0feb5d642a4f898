hindsight_module(NAME geometry
  SOURCES box.cc polyline.cc
  DEPS hindsight::core
  TESTS test/box_test.cc test/polyline_test.cc)
