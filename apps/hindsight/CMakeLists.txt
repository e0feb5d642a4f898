add_executable(hindsight main.cc cli.cc commands_data.cc commands_score.cc commands_sim.cc
                         commands_render.cc commands_learn.cc)
target_include_directories(hindsight PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hindsight PRIVATE hindsight::io hindsight::scoring hindsight::experiments
                                        hindsight::sim hindsight::report hindsight::prediction hindsight::learned
                                        CLI11::CLI11)
set_target_properties(hindsight PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(HINDSIGHT_BUILD_TESTS)
  # End-to-end tests: run the real binary on files in a temporary directory.
  add_executable(hindsight_cli_test test/cli_test.cc)
  target_include_directories(hindsight_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(hindsight_cli_test PRIVATE nlohmann_json::nlohmann_json
                                                   GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(hindsight_cli_test PRIVATE HINDSIGHT_CLI="$<TARGET_FILE:hindsight>"
                                                        HINDSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(hindsight_cli_test hindsight)
  gtest_discover_tests(hindsight_cli_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "cli")
endif()

if(HINDSIGHT_BUILD_TESTS)
  # End-to-end tests of `hindsight render` (same harness, test/cli_harness.h).
  add_executable(hindsight_render_cli_test test/render_cli_test.cc)
  target_include_directories(hindsight_render_cli_test PRIVATE ${PROJECT_SOURCE_DIR}
                                                               ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(hindsight_render_cli_test PRIVATE GTest::gtest GTest::gmock
                                                          GTest::gtest_main)
  target_compile_definitions(hindsight_render_cli_test
                             PRIVATE HINDSIGHT_CLI="$<TARGET_FILE:hindsight>"
                                     HINDSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(hindsight_render_cli_test hindsight)
  gtest_discover_tests(hindsight_render_cli_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "cli")
endif()

if(HINDSIGHT_BUILD_TESTS)
  # End-to-end tests of train-predictor, eval-predictor, finetune (same harness).
  add_executable(hindsight_learn_cli_test test/learn_cli_test.cc)
  target_include_directories(hindsight_learn_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(hindsight_learn_cli_test PRIVATE GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(hindsight_learn_cli_test
                             PRIVATE HINDSIGHT_CLI="$<TARGET_FILE:hindsight>"
                                     HINDSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(hindsight_learn_cli_test hindsight)
  gtest_discover_tests(hindsight_learn_cli_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "cli")
endif()
