cmake_minimum_required(VERSION 3.25)
project(hindsight VERSION 0.1.0 DESCRIPTION "System-level prediction failures by regret" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(HINDSIGHT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(HINDSIGHT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HINDSIGHT_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(HINDSIGHT_BUILD_CLI "Build the hindsight command-line tool and its end-to-end tests" ON)
option(HINDSIGHT_FUZZ "Build the libFuzzer targets of fuzz/ (clang; adds ASan + UBSan and coverage instrumentation)" OFF)
option(HINDSIGHT_WITH_TORCH "Build the LibTorch plugin libhindsight_torch.so (learned predictor, VQ-VAE, CVAE)" ON)
option(HINDSIGHT_BUILD_PYTHON "Build the Python module (import hindsight; pybind11, NumPy; no LibTorch)" ON)
option(HINDSIGHT_WITH_MPI "Build hindsight-mpi, score and simulate across MPI ranks (when MPI is found)" ON)
# Every module is a static library; the LibTorch plugin (a shared library)
# links some of them, so all are position-independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(HINDSIGHT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(HINDSIGHT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HINDSIGHT_FUZZ needs clang (libFuzzer): use the preset \"fuzz\"")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
# LibTorch (Debian libtorch-dev, CPU): only the plugin src/learned/torch/ includes
# and links it (core/plugin.h).
if(HINDSIGHT_WITH_TORCH)
  find_package(Torch REQUIRED)
endif()
if(HINDSIGHT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
endif()

include(cmake/HindsightModule.cmake)

# Modules, bottom-up, as folders under src/. Each may depend only on modules
# listed before it (docs/architecture.md has the map and the rule for where
# new code goes). learned/torch is the LibTorch plugin: nothing links it, the
# torch-free sides load it with dlopen.
set(modules
  core geometry dynamics metrics generative tracks storage report     # foundations
  driving/map driving/log driving/reward driving/io driving/scoring driving/monitor
  driving/traffic driving/prediction driving/planning driving/scenarios driving/sim
  driving/example driving/report                                      # the driving domain
  socialnav/world perception socialnav/study                          # the reward-free domains
  learned/predictor learned/planners learned/torch                    # learned models
  casestudy distributed)                                              # across domains
if(NOT HINDSIGHT_WITH_TORCH)
  list(REMOVE_ITEM modules learned/torch)
endif()
foreach(module ${modules})
  add_subdirectory(src/${module})
endforeach()
# The module map (docs/architecture.md): every include goes to a module listed
# before its own (or, from a test, to one of its TEST_DEPS).
if(HINDSIGHT_BUILD_TESTS)
  find_program(HINDSIGHT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(HINDSIGHT_PYTHON3)
    add_test(NAME ModuleMap.IncludesGoOneWay
             COMMAND ${HINDSIGHT_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/module_map.py --check)
    set_tests_properties(ModuleMap.IncludesGoOneWay PROPERTIES LABELS "unit")
  endif()
endif()
if(HINDSIGHT_BUILD_CLI)
  add_subdirectory(apps/hindsight)
endif()
if(HINDSIGHT_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(HINDSIGHT_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

if(HINDSIGHT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
