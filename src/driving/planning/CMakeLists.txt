# Planning (docs/method.md §2): the two-stage sampling tree planner over cubic
# Hermite stage trajectories, with ego-conditioned batched predictions and the
# `tpp` cost, L = −R.
hindsight_module(NAME planning
  SOURCES spline.cc tree_planner.cc
  DEPS hindsight::core hindsight::map hindsight::dynamics hindsight::prediction hindsight::reward
  TESTS test/spline_test.cc test/tree_planner_test.cc)
