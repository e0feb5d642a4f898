# The generators' tests check their maps against the log's validation rules,
# so the test program (only) links the log module.
hindsight_module(NAME map
  SOURCES road_map.cc lane_geometry.cc road_generators.cc
  DEPS hindsight::geometry
  TESTS test/road_map_test.cc test/lane_geometry_test.cc test/road_generators_test.cc
  TEST_DEPS hindsight::log)
