# Scenarios: the seeded scene templates of the simulation study (map, ego,
# human vehicles with drawn driver parameters). The suite and its dispatch
# (scenarios), what every template builds with (scene_builder), the list of
# templates (registry) and one file per template (templates/).
hindsight_module(NAME scenarios
  SOURCES scenarios.cc scene_builder.cc registry.cc
          templates/stopped_truck.cc templates/intersection.cc templates/parked_cars.cc
          templates/lane_changes.cc templates/merge.cc templates/stop_and_go.cc
  DEPS hindsight::traffic hindsight::map hindsight::geometry
  TESTS test/scenarios_test.cc)
