hindsight_module(NAME sim
  SOURCES closed_loop.cc suite_runner.cc
  DEPS hindsight::scenarios hindsight::planning hindsight::prediction hindsight::traffic
       hindsight::metrics hindsight::log
  TESTS test/closed_loop_test.cc test/ego_noise_test.cc
  TEST_DEPS hindsight::scoring)
