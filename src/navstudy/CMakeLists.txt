# The social-navigation study: deployments of a generative planner, their log
# (hindsight.socialnav/1) and store, and their generalized-regret scores.
hindsight_module(NAME navstudy
  SOURCES format.cc
  DEPS hindsight::socialnav hindsight::generative hindsight::tracks hindsight::io)
