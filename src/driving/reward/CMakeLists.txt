# The float32 collision kernel and the float64 lane kernel are each one source
# (*_impl.h) built once per instruction set; -ffp-contract=off keeps the
# compiler from fusing multiplies and adds in some builds and not others, so
# every build computes the same bits (collision_kernel.h, lane_kernel.h).
set(kernel_sources collision_kernel_scalar.cc lane_kernel_scalar.cc)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  foreach(kernel collision_kernel lane_kernel)
    list(APPEND kernel_sources ${kernel}_avx2.cc ${kernel}_avx512.cc)
    set_source_files_properties(${kernel}_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2")
    set_source_files_properties(${kernel}_avx512.cc PROPERTIES COMPILE_OPTIONS "-mavx512f")
  endforeach()
endif()
set_property(SOURCE ${kernel_sources} APPEND PROPERTY COMPILE_OPTIONS "-ffp-contract=off")

hindsight_module(NAME reward
  SOURCES registry.cc tpp.cc simd.cc ${kernel_sources}
  DEPS hindsight::map
  TESTS test/tpp_test.cc test/collision_kernel_test.cc test/lane_kernel_test.cc)
