hindsight_module(NAME experiments
  SOURCES example_dataset.cc
  DEPS hindsight::log hindsight::reward hindsight::metrics
  TESTS test/example_dataset_test.cc
  TEST_DEPS hindsight::scoring)
