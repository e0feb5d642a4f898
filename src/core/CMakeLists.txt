hindsight_module(NAME core
  SOURCES parallel.cc progress.cc plugin.cc zip_check.cc
  DEPS fmt::fmt Threads::Threads ${CMAKE_DL_LIBS}
  TESTS test/parallel_test.cc test/progress_test.cc test/types_test.cc test/random_test.cc
        test/zip_check_test.cc)
# The LibTorch plugin's loader (plugin.h): the ABI string both sides compare,
# and where this build puts the plugin (src/learned/torch/), so that programs
# anywhere in the build tree find it.
set_property(SOURCE plugin.cc APPEND PROPERTY COMPILE_DEFINITIONS
             HINDSIGHT_VERSION="${PROJECT_VERSION}")
if(HINDSIGHT_SANITIZE)
  set_property(SOURCE plugin.cc APPEND PROPERTY COMPILE_DEFINITIONS HINDSIGHT_SANITIZE_BUILD)
endif()
if(HINDSIGHT_WITH_TORCH)
  set_property(SOURCE plugin.cc APPEND PROPERTY COMPILE_DEFINITIONS HINDSIGHT_WITH_TORCH
               HINDSIGHT_TORCH_PLUGIN_BUILD_PATH="${PROJECT_BINARY_DIR}/bin/libhindsight_torch.so")
endif()
