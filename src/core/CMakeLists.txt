hindsight_module(NAME core
  SOURCES atomic_file.cc parallel.cc progress.cc
  DEPS fmt::fmt Threads::Threads
  TESTS test/atomic_file_test.cc test/parallel_test.cc test/progress_test.cc test/types_test.cc test/random_test.cc)
