# Traffic (docs/method.md §2, the rules one by one in docs/traffic.md):
# reactive rule-based drivers (IDM, MOBIL, gap acceptance, stopped vehicles)
# on a LaneNetwork, and the named behavior distributions of their parameters.
# One file per rule of the step (world_internal.h declares them).
hindsight_module(NAME traffic
  SOURCES idm.cc behavior.cc topology.cc world.cc path_occupancy.cc priority.cc gap_acceptance.cc
          lane_change.cc from_poses.cc
  DEPS hindsight::core hindsight::map
  TESTS test/idm_test.cc test/behavior_test.cc test/world_test.cc test/generated_maps_test.cc
  TEST_DEPS hindsight::geometry)
