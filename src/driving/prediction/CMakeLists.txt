# Prediction (docs/method.md §4): the ego-conditioned batched predictor interface, the
# constant-velocity baseline, the reactive IDM rollout and the spec registry.
hindsight_module(NAME prediction
  SOURCES predictor.cc constant_velocity.cc idm_rollout.cc registry.cc
  DEPS hindsight::map hindsight::traffic
  TESTS test/predictor_test.cc test/constant_velocity_test.cc test/idm_rollout_test.cc
        test/registry_test.cc test/conformance_test.cc)
