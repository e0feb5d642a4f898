# hindsight_module(NAME <name> SOURCES ... DEPS ... [TESTS ...] [TORCH_TESTS ...] [TEST_DEPS ...]
#                  [ONE_PROCESS_UNDER_SANITIZERS])
# Defines the library target hindsight_<name> (alias hindsight::<name>) from
# src/<name>/, and, when TESTS are given, the test program hindsight_<name>_test
# registered with CTest test by test. TORCH_TESTS are tests that need the
# LibTorch plugin at run time (src/learned/torch/): they join the program, which
# then depends on the plugin, only when HINDSIGHT_WITH_TORCH is on.
# ONE_PROCESS_UNDER_SANITIZERS: in the sanitizer build the program runs as
# one CTest test (all its tests in one process) instead of one per test:
# for programs that link LibTorch, which takes ~2 s to start under ASan.
# Test programs: their own code needs no optimisation of its own (the
# libraries they test keep theirs: -O2, or -O1 under the sanitizers), and CI
# builds twice from cold: -O1 compiles them about a quarter faster in the
# optimised build, -O0 a third to a half faster in the sanitizer build.
function(hindsight_test_options target)
  target_compile_options(${target} PRIVATE $<$<CONFIG:RelWithDebInfo,Release>:-O1>
                                           $<$<CONFIG:Debug>:-O0>)
endfunction()

function(hindsight_module)
  cmake_parse_arguments(M "ONE_PROCESS_UNDER_SANITIZERS" "NAME"
                        "SOURCES;DEPS;TESTS;TORCH_TESTS;TEST_DEPS" ${ARGN})
  set(target hindsight_${M_NAME})
  add_library(${target} STATIC ${M_SOURCES})
  add_library(hindsight::${M_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${target} PUBLIC ${M_DEPS})
  if(HINDSIGHT_WITH_TORCH)
    list(APPEND M_TESTS ${M_TORCH_TESTS})
  endif()
  if(HINDSIGHT_BUILD_TESTS AND M_TESTS)
    add_executable(${target}_test ${M_TESTS})
    if(HINDSIGHT_WITH_TORCH AND M_TORCH_TESTS)
      add_dependencies(${target}_test hindsight_torch)
    endif()
    target_link_libraries(${target}_test PRIVATE ${target} ${M_TEST_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
    hindsight_test_options(${target}_test)
    target_compile_definitions(${target}_test PRIVATE HINDSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # Tests are listed when CTest runs (PRE_TEST). A torch-linked program under
    # ASan takes ~4 s just to start, more on a busy machine, so the 5 s default
    # discovery timeout is far too tight.
    if(HINDSIGHT_SANITIZE AND M_ONE_PROCESS_UNDER_SANITIZERS)
      add_test(NAME ${target}_test COMMAND ${target}_test)
      set_tests_properties(${target}_test PROPERTIES LABELS "unit;${M_NAME}")
    else()
      gtest_discover_tests(${target}_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 300
                           PROPERTIES LABELS "unit;${M_NAME}")
    endif()
  endif()
endfunction()
