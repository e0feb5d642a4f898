hindsight_module(NAME monitor
  SOURCES features.cc model.cc evaluation.cc
  DEPS hindsight::scoring hindsight::storage hindsight::geometry nlohmann_json::nlohmann_json
  TESTS test/monitor_test.cc)
