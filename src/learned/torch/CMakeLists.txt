# The LibTorch plugin (core/plugin.h): everything that includes LibTorch, i.e.
# the learned predictor's network, training, fine-tuning and predictors
# (namespace learned) and the VQ-VAE and CVAE (namespace genplan), behind the
# backend tables of learned/predictor/backend.h and learned/planners/backend.h.
#   hindsight_torchplugin  static library of the implementations (its tests
#                          and the benchmarks link it directly)
#   hindsight_torch        libhindsight_torch.so in bin/, next to hindsight:
#                          the implementations plus plugin.cc's entry points,
#                          the only symbols it exports; LibTorch is its
#                          private dependency
hindsight_module(NAME torchplugin
  SOURCES net.cc training.cc learned_predictor.cc genplan_nets.cc vqvae.cc cvae.cc
  DEPS hindsight::storage hindsight::learned hindsight::learned_planners ${TORCH_LIBRARIES}
  TESTS test/net_test.cc test/training_test.cc test/learned_predictor_test.cc test/vqvae_test.cc
        test/cvae_test.cc test/model_file_damage_test.cc test/sampler_conformance_test.cc
  TEST_DEPS hindsight::sim hindsight::scenarios
  ONE_PROCESS_UNDER_SANITIZERS)
set_target_properties(hindsight_torchplugin PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                       VISIBILITY_INLINES_HIDDEN ON)
if(TARGET hindsight_torchplugin_test)
  add_dependencies(hindsight_torchplugin_test hindsight_torch)  # training_test goes through it
endif()

add_library(hindsight_torch MODULE plugin.cc)
target_link_libraries(hindsight_torch PRIVATE hindsight_torchplugin)
target_link_options(hindsight_torch PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
set_target_properties(hindsight_torch PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
