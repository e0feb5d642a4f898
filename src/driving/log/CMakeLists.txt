hindsight_module(NAME log
  SOURCES deployment.cc
  DEPS hindsight::map hindsight::storage
  TESTS test/deployment_test.cc)
