# Perception failures (docs/perception.md): the perception world and its
# demonstrator (world), the rule sampler's spec (register), the study that
# scores a planner under four perception conditions (study) and its figure.
hindsight_module(NAME perception
  SOURCES world.cc register.cc study.cc figure.cc
  DEPS hindsight::socialnav hindsight::generative hindsight::metrics hindsight::report
  TESTS test/world_test.cc test/study_test.cc test/conformance_test.cc
  TEST_DEPS hindsight::io)
