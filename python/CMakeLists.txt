# The Python module: `import hindsight` (docs/python.md). pybind11 over the lean
# core libraries (io, scoring, metrics, log), never LibTorch, so that a user's
# own torch cannot clash with ours.
#
# After `cmake --build`, the importable package is ${CMAKE_CURRENT_BINARY_DIR}
# (hindsight/__init__.py + hindsight/_hindsight.<abi>.so); the install
# component `python` puts it into the interpreter's platlib
# (`cmake --install <build> --component python`).
#
# The interpreter is Debian's /usr/bin/python3 (its python3-numpy and
# python3-pytest) unless Python3_EXECUTABLE is given.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})  # pybind11's older tools read this name
find_package(pybind11 2.10 CONFIG)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR
          "The Python module needs Python >= 3.9 with its headers and pybind11 >= 2.10 (Debian: "
          "apt-get install python3-dev pybind11-dev python3-numpy; scripts/setup.sh does), or "
          "configure with -DHINDSIGHT_BUILD_PYTHON=OFF")
endif()

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/hindsight)
# NO_EXTRAS: no LTO (its flags on two cores cost more than the bindings gain),
# no stripping; visibility is hidden all the same.
pybind11_add_module(hindsight_python MODULE NO_EXTRAS src/module.cc src/scene.cc src/score.cc)
target_include_directories(hindsight_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hindsight_python PRIVATE hindsight::io hindsight::scoring hindsight::metrics
                                               hindsight::log)
target_compile_definitions(hindsight_python PRIVATE HINDSIGHT_VERSION="${PROJECT_VERSION}")
# The bindings at -O1 compile a quarter faster (pybind11 templates; 62 instead
# of 80 CPU-seconds for the three files) and lose nothing that shows: the work
# is in the libraries, which keep -O2 (from_dict 189 against 175 ms a scene).
target_compile_options(hindsight_python PRIVATE $<$<CONFIG:RelWithDebInfo,Release>:-O1>)
set_target_properties(hindsight_python PROPERTIES OUTPUT_NAME _hindsight
                                                  LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# The pure-Python part of the package, next to the extension.
file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hindsight/*.py)
set(copied)
foreach(source ${python_sources})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${package_dir}/${name}
                     DEPENDS ${source} COMMENT "python: hindsight/${name}" VERBATIM)
  list(APPEND copied ${package_dir}/${name})
endforeach()
add_custom_target(hindsight_python_sources ALL DEPENDS ${copied})
add_dependencies(hindsight_python hindsight_python_sources)

# cmake --install <build> --component python: the package into the platlib of
# Python3_EXECUTABLE (Debian: /usr/local/lib/python3.11/dist-packages).
if(NOT DEFINED HINDSIGHT_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                  OUTPUT_VARIABLE platlib OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  set(HINDSIGHT_PYTHON_INSTALL_DIR ${platlib} CACHE PATH
      "Where `cmake --install --component python` puts the package hindsight")
endif()
install(TARGETS hindsight_python LIBRARY DESTINATION ${HINDSIGHT_PYTHON_INSTALL_DIR}/hindsight
        COMPONENT python)
install(FILES ${python_sources} DESTINATION ${HINDSIGHT_PYTHON_INSTALL_DIR}/hindsight
        COMPONENT python)

if(HINDSIGHT_BUILD_TESTS)
  # pytest with Debian's python3-pytest, one CTest test per file (label
  # "python"). The tests import the package from the build tree and run the
  # CLI (when built) to compare against it.
  set(test_env "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "PYTHONDONTWRITEBYTECODE=1"
               "HINDSIGHT_PYTHON_DIR=${CMAKE_CURRENT_BINARY_DIR}"
               "HINDSIGHT_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "HINDSIGHT_BUILD_DIR=${PROJECT_BINARY_DIR}"
               "HINDSIGHT_PYTHON=${Python3_EXECUTABLE}")
  if(TARGET hindsight)
    list(APPEND test_env "HINDSIGHT_CLI=$<TARGET_FILE:hindsight>")
  endif()
  foreach(name metrics scene errors score example install)
    add_test(NAME python_${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${name}.py
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python_${name} PROPERTIES LABELS "python" ENVIRONMENT "${test_env}"
                                                   TIMEOUT 120)
  endforeach()
endif()
