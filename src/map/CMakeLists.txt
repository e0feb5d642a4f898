hindsight_module(NAME map
  SOURCES road_map.cc lane_geometry.cc
  DEPS hindsight::geometry
  TESTS test/road_map_test.cc test/lane_geometry_test.cc)
