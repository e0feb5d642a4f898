# Metrics: pure functions over arrays (docs/method.md §1, §4.3). No dependence on the
# log or reward modules: callers pass rewards, positions and masks.
hindsight_module(NAME metrics
  SOURCES regret.cc displacement.cc trfd.cc aggregate.cc mining.cc overlap.cc
          failure_sets.cc conformal.cc
  DEPS hindsight::core
  TESTS test/regret_test.cc test/displacement_test.cc test/trfd_test.cc
        test/aggregate_test.cc test/mining_test.cc test/overlap_test.cc
        test/failure_sets_test.cc test/conformal_test.cc)
