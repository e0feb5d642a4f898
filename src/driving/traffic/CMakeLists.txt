# Traffic (docs/method.md §2): reactive rule-based drivers (IDM, MOBIL, gap
# acceptance, stopped vehicles) on a LaneNetwork, and the named behaviour
# distributions of their parameters.
hindsight_module(NAME traffic
  SOURCES idm.cc behavior.cc topology.cc world.cc
  DEPS hindsight::core hindsight::map
  TESTS test/idm_test.cc test/behavior_test.cc test/world_test.cc test/generated_maps_test.cc
  TEST_DEPS hindsight::geometry)
