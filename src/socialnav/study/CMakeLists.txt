# The social-navigation study (docs/socialnav.md): deployments of a generative
# planner (the three qualitative cases, random batches, real pedestrian
# tracks through the hardware log path), their log (hindsight.socialnav/1)
# and SQLite store, their generalized-regret scores and the Figure-3 panels.
# No LibTorch: the planner is any JointSampler made by spec.
hindsight_module(NAME socialnav_study
  SOURCES planner.cc format.cc store.cc deployments.cc scoring.cc figure.cc
  DEPS hindsight::socialnav hindsight::generative hindsight::tracks hindsight::storage hindsight::io hindsight::report
       nlohmann_json::nlohmann_json SQLite::SQLite3 fmt::fmt
  TESTS test/planner_test.cc test/format_test.cc test/store_test.cc test/deployments_test.cc
        test/scoring_test.cc test/figure_test.cc
  TEST_DEPS hindsight::perception)
