# Dynamics (docs/method.md §2): unicycle and kinematic bicycle steps, feasibility limits.
hindsight_module(NAME dynamics
  SOURCES dynamics.cc
  DEPS hindsight::core
  TESTS test/dynamics_test.cc)
