hindsight_module(NAME io
  SOURCES json_guard.cc scene_rules.cc sqlite_error.cc deployment_json.cc store.cc score_files.cc scene_sources.cc import.cc
  DEPS hindsight::core hindsight::log hindsight::reward hindsight::metrics nlohmann_json::nlohmann_json SQLite::SQLite3
       fmt::fmt
  TESTS test/json_guard_test.cc test/deployment_json_test.cc test/store_test.cc test/score_files_test.cc
        test/import_test.cc)
