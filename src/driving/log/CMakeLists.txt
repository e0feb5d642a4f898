hindsight_module(NAME log
  SOURCES deployment.cc
  DEPS hindsight::map
  TESTS test/deployment_test.cc)
