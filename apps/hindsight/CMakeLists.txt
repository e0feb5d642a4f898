add_executable(hindsight main.cc cli.cc commands_data.cc commands_score.cc)
target_include_directories(hindsight PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hindsight PRIVATE hindsight::io hindsight::scoring hindsight::experiments
                                        CLI11::CLI11)
set_target_properties(hindsight PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
