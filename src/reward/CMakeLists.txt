hindsight_module(NAME reward
  SOURCES registry.cc tpp.cc
  DEPS hindsight::map
  TESTS test/tpp_test.cc)
