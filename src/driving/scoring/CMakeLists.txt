hindsight_module(NAME scoring
  SOURCES replay.cc scorer.cc scene_grm.cc attribution.cc
  DEPS hindsight::log hindsight::reward hindsight::metrics
  TESTS test/attribution_test.cc test/replay_test.cc test/scorer_test.cc test/scene_grm_test.cc test/accepted_is_scorable_test.cc
  TEST_DEPS hindsight::io)
