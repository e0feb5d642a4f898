hindsight_module(NAME map
  SOURCES road_map.cc
  DEPS hindsight::geometry
  TESTS test/road_map_test.cc)
