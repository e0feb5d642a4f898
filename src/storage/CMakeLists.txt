# The storage layer: what the stores and log formats of every domain share.
# SQLite files (one handle with the open modes, the format and damage checks,
# transactions and prepared statements), JSON read with bounded nesting and
# field-path errors (json_guard, field_error), atomic text files, id lists and the failure-list file.
# Depends on core only.
hindsight_module(NAME storage
  SOURCES atomic_file.cc json_guard.cc field_error.cc sqlite_error.cc sqlite_database.cc
          id_list.cc failure_list.cc
  DEPS hindsight::core nlohmann_json::nlohmann_json SQLite::SQLite3 fmt::fmt
  TESTS test/atomic_file_test.cc test/json_guard_test.cc test/field_error_test.cc
        test/sqlite_database_test.cc
        test/id_list_test.cc test/failure_list_test.cc)
