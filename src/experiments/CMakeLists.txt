hindsight_module(NAME experiments
  SOURCES example_dataset.cc
  DEPS hindsight::log hindsight::reward
  TESTS test/example_dataset_test.cc
  TEST_DEPS hindsight::scoring)
