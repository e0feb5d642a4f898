# The social-navigation study (docs/method.md §3, issue 5 items 4-5): deployments of a
# generative planner (the three qualitative cases, random batches, real
# pedestrian tracks through the hardware log path), their log
# (hindsight.socialnav/1) and SQLite store, and their generalized-regret
# scores. No LibTorch: the planner is any JointSampler made by spec.
hindsight_module(NAME navstudy
  SOURCES planner.cc format.cc store.cc deployments.cc scoring.cc
  DEPS hindsight::socialnav hindsight::generative hindsight::tracks hindsight::io
       nlohmann_json::nlohmann_json SQLite::SQLite3 fmt::fmt
  TESTS test/planner_test.cc test/format_test.cc test/store_test.cc test/deployments_test.cc
        test/scoring_test.cc)
