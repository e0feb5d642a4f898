# Case-study pipelines: the built-in example dataset (driving) and the
# perception-failure study of docs/method.md §3 (perception_study.h).
hindsight_module(NAME experiments
  SOURCES example_dataset.cc perception_study.cc perception_figure.cc
  DEPS hindsight::log hindsight::reward hindsight::metrics hindsight::generative
       hindsight::socialnav hindsight::report hindsight::io
  TESTS test/example_dataset_test.cc test/perception_study_test.cc
  TEST_DEPS hindsight::scoring)
