# Scenarios: the seeded scene templates of the simulation study (map, ego,
# human vehicles with drawn driver parameters).
hindsight_module(NAME scenarios
  SOURCES scenarios.cc
  DEPS hindsight::traffic hindsight::map hindsight::geometry
  TESTS test/scenarios_test.cc)
