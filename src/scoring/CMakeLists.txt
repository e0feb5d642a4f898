hindsight_module(NAME scoring
  SOURCES scorer.cc
  DEPS hindsight::log hindsight::reward hindsight::metrics
  TESTS test/scorer_test.cc)
