hindsight_module(NAME core
  SOURCES parallel.cc progress.cc
  DEPS fmt::fmt Threads::Threads
  TESTS test/parallel_test.cc test/progress_test.cc test/types_test.cc test/random_test.cc)
