# libFuzzer targets for every reader of outside data (docs/reliability.md,
# "Fuzzing"). Built only with HINDSIGHT_FUZZ=ON (the CMake preset "fuzz":
# clang, libFuzzer, AddressSanitizer + UndefinedBehaviorSanitizer, no
# LibTorch). Each target is also a CTest test (label "fuzz") that replays its
# seed corpus and then fuzzes for HINDSIGHT_FUZZ_SECONDS with a fixed libFuzzer
# seed; it fails on any finding, whose input is saved under
# <build>/fuzz/findings/. scripts/fuzz.sh runs the targets for longer.
set(HINDSIGHT_FUZZ_SECONDS 15 CACHE STRING "Seconds each fuzz target runs as a CTest test")

add_custom_target(hindsight_fuzzers)

# hindsight_fuzz_target(<name> DEPS <libraries> SEEDS <folders> [DICT <file>])
# builds hindsight_fuzz_<name> from <name>_fuzz.cc. SEEDS are read-only seed
# folders (fuzz/corpus/<name> first: its files are also the regression inputs
# of past findings); new inputs go to <build>/fuzz/corpus/<name>.
function(hindsight_fuzz_target name)
  cmake_parse_arguments(F "" "DICT" "DEPS;SEEDS" ${ARGN})
  set(target hindsight_fuzz_${name})
  add_executable(${target} ${name}_fuzz.cc)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${F_DEPS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(hindsight_fuzzers ${target})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  set(findings ${CMAKE_CURRENT_BINARY_DIR}/findings)
  file(MAKE_DIRECTORY ${work} ${findings})
  set(dict)
  if(F_DICT)
    set(dict -dict=${CMAKE_CURRENT_SOURCE_DIR}/${F_DICT})
  endif()
  add_test(NAME fuzz.${name}
           COMMAND ${target} -seed=1 -max_total_time=${HINDSIGHT_FUZZ_SECONDS} -timeout=20
                   -rss_limit_mb=2560 -print_final_stats=1 -artifact_prefix=${findings}/${name}-
                   ${dict} ${work} ${F_SEEDS})
  math(EXPR limit "${HINDSIGHT_FUZZ_SECONDS} * 3 + 120")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS "fuzz" TIMEOUT ${limit})
endfunction()

set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
hindsight_fuzz_target(deployment_json DEPS hindsight::io hindsight::scoring DICT json.dict
                      SEEDS ${seeds}/deployment_json)
hindsight_fuzz_target(deployment_file DEPS hindsight::io DICT json.dict
                      SEEDS ${seeds}/deployment_file)
hindsight_fuzz_target(socialnav_log DEPS hindsight::socialnav_study DICT json.dict
                      SEEDS ${seeds}/socialnav_log)
hindsight_fuzz_target(score_table DEPS hindsight::io DICT json.dict SEEDS ${seeds}/score_table)
hindsight_fuzz_target(tracks DEPS hindsight::tracks SEEDS ${seeds}/tracks)
hindsight_fuzz_target(store DEPS hindsight::io SEEDS ${seeds}/store)
hindsight_fuzz_target(model_file DEPS hindsight::core SEEDS ${seeds}/model_file)
