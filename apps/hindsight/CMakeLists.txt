# The commands, as a library that both programs link: hindsight (main.cc) and,
# when MPI is found, hindsight-mpi (mpi_main.cc), which mpirun starts through
# hindsight; only hindsight-mpi links MPI.
add_library(hindsight_cli STATIC run.cc cli.cc commands/data.cc commands/score.cc commands/sim.cc
                                 commands/render.cc commands/explain.cc commands/report.cc commands/learn.cc
                                 commands/genplan.cc commands/socialnav.cc commands/perception.cc
                                 commands/casestudy.cc commands/monitor.cc)
target_include_directories(hindsight_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hindsight_cli PUBLIC hindsight::io hindsight::scoring hindsight::example
                                           hindsight::sim hindsight::driving_report hindsight::prediction
                                           hindsight::learned hindsight::socialnav_study hindsight::perception hindsight::learned_planners
                                           hindsight::casestudy hindsight::distributed hindsight::monitor CLI11::CLI11)
add_executable(hindsight main.cc)
target_link_libraries(hindsight PRIVATE hindsight_cli)
set_target_properties(hindsight PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(TARGET hindsight_distributed_mpi)
  add_executable(hindsight-mpi mpi_main.cc)
  target_link_libraries(hindsight-mpi PRIVATE hindsight_cli hindsight_distributed_mpi)
  set_target_properties(hindsight-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  add_dependencies(hindsight hindsight-mpi)  # mpirun -np N hindsight ... starts it
endif()
# The LibTorch commands load libhindsight_torch.so from beside the binary
# (core/plugin.h); building hindsight builds it.
if(HINDSIGHT_WITH_TORCH)
  add_dependencies(hindsight hindsight_torch)
endif()

if(HINDSIGHT_BUILD_TESTS)
  # End-to-end tests: run the real binary on files in a temporary directory
  # (the shared harness test/cli_harness.h).
  function(hindsight_cli_test name source)
    add_executable(${name} ${source})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gmock
                                          GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE HINDSIGHT_CLI="$<TARGET_FILE:hindsight>"
                                               HINDSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${name} hindsight)
    hindsight_test_options(${name})
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 300 PROPERTIES LABELS "cli")
  endfunction()
  # The command-line helpers themselves (cli.h), in process.
  add_executable(hindsight_cli_unit_test test/flag_binder_test.cc)
  target_link_libraries(hindsight_cli_unit_test PRIVATE hindsight_cli GTest::gtest GTest::gmock
                                                        GTest::gtest_main)
  hindsight_test_options(hindsight_cli_unit_test)
  gtest_discover_tests(hindsight_cli_unit_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 300
                       PROPERTIES LABELS "unit;cli_unit")
  hindsight_cli_test(hindsight_cli_test test/cli_test.cc)                # every command
  target_link_libraries(hindsight_cli_test PRIVATE SQLite::SQLite3)       # tampers with stores
  hindsight_cli_test(hindsight_render_cli_test test/render_cli_test.cc)  # render
  hindsight_cli_test(hindsight_explain_cli_test test/explain_cli_test.cc)  # explain
  # A full disk, a read-only folder, a store that is a folder, no parent folder.
  hindsight_cli_test(hindsight_resources_cli_test test/resources_cli_test.cc)
  # The LibTorch plugin seen from outside: who loads it, and what a missing or
  # foreign one does (two stand-in shared libraries).
  hindsight_cli_test(hindsight_plugin_cli_test test/plugin_cli_test.cc)
  add_library(hindsight_fake_plugin MODULE test/plugins/fake_plugin.cc)
  add_library(hindsight_not_a_plugin MODULE test/plugins/not_a_plugin.cc)
  add_dependencies(hindsight_plugin_cli_test hindsight_fake_plugin hindsight_not_a_plugin)
  target_compile_definitions(hindsight_plugin_cli_test PRIVATE
    HINDSIGHT_FAKE_PLUGIN="$<TARGET_FILE:hindsight_fake_plugin>"
    HINDSIGHT_NOT_A_PLUGIN="$<TARGET_FILE:hindsight_not_a_plugin>"
    $<$<BOOL:${HINDSIGHT_WITH_TORCH}>:HINDSIGHT_WITH_TORCH>)
  if(HINDSIGHT_WITH_TORCH)  # the LibTorch commands
    hindsight_cli_test(hindsight_learn_cli_test test/learn_cli_test.cc)    # train / eval / finetune
    hindsight_cli_test(hindsight_genplan_cli_test test/genplan_cli_test.cc)  # train-vqvae / train-cvae
    hindsight_cli_test(hindsight_casestudy_cli_test test/casestudy_cli_test.cc)  # casestudy
  endif()
  # mpirun -np 2 and 3: byte-identical outputs (skipped without MPI).
  hindsight_cli_test(hindsight_mpi_cli_test test/mpi_cli_test.cc)
  if(TARGET hindsight-mpi)
    target_compile_definitions(hindsight_mpi_cli_test PRIVATE HINDSIGHT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  hindsight_cli_test(hindsight_socialnav_cli_test test/socialnav_cli_test.cc)  # socialnav
  hindsight_cli_test(hindsight_perception_cli_test test/perception_cli_test.cc)  # perception
  hindsight_cli_test(hindsight_monitor_cli_test test/monitor_cli_test.cc)  # monitor train / eval
  # kill -9 at random moments, rerun until done: the same outputs. Labels "cli"
  # and "kill" (ctest -L kill), the second set once the tests are discovered:
  # gtest_discover_tests cannot pass a list-valued property in PRE_TEST mode.
  hindsight_cli_test(hindsight_kill_resume_test test/kill_resume_test.cc)
  target_compile_definitions(hindsight_kill_resume_test PRIVATE
    $<$<BOOL:${HINDSIGHT_WITH_TORCH}>:HINDSIGHT_WITH_TORCH>)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/hindsight_kill_resume_test_labels.cmake
       "if(hindsight_kill_resume_test_TESTS)\n"
       "  set_tests_properties(\${hindsight_kill_resume_test_TESTS} PROPERTIES LABELS \"cli;kill\")\n"
       "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
               ${CMAKE_CURRENT_BINARY_DIR}/hindsight_kill_resume_test_labels.cmake)
endif()
