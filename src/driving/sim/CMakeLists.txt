hindsight_module(NAME sim
  SOURCES closed_loop.cc suite_runner.cc causal_replan.cc explain.cc
  DEPS hindsight::scenarios hindsight::planning hindsight::prediction hindsight::traffic
       hindsight::metrics hindsight::log hindsight::scoring nlohmann_json::nlohmann_json
  TESTS test/closed_loop_test.cc test/causal_replan_test.cc test/ego_noise_test.cc
  TEST_DEPS hindsight::io)
