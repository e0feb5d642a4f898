# The built-in example dataset: a small driving suite written without the
# simulator, for the docs, the report tests and the fuzz corpus.
hindsight_module(NAME example
  SOURCES example_dataset.cc
  DEPS hindsight::log hindsight::reward hindsight::metrics
  TESTS test/example_dataset_test.cc
  TEST_DEPS hindsight::scoring hindsight::io)
