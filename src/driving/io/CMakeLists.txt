hindsight_module(NAME io
  SOURCES scene_rules.cc deployment_json.cc store.cc score_files.cc scene_sources.cc import.cc
          fdr_file.cc
  DEPS hindsight::core hindsight::storage hindsight::log hindsight::reward hindsight::metrics nlohmann_json::nlohmann_json SQLite::SQLite3
       fmt::fmt
  TESTS test/deployment_json_test.cc test/store_test.cc test/score_files_test.cc
        test/import_test.cc)
