# Benchmarks (Google Benchmark). They never gate CI on an absolute time.
add_executable(hindsight_score_bench score_bench.cc)
target_link_libraries(hindsight_score_bench PRIVATE hindsight::io hindsight::scoring
                      hindsight::example benchmark::benchmark)
set_target_properties(hindsight_score_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(hindsight_sim_bench sim_bench.cc)
target_link_libraries(hindsight_sim_bench PRIVATE hindsight::sim benchmark::benchmark)
target_include_directories(hindsight_sim_bench PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(hindsight_sim_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The LibTorch benchmarks link the plugin's implementations directly.
if(HINDSIGHT_WITH_TORCH)
  add_executable(hindsight_learned_bench learned_bench.cc)
  target_link_libraries(hindsight_learned_bench PRIVATE hindsight::torchplugin hindsight::sim
                        hindsight::scenarios benchmark::benchmark)
  target_include_directories(hindsight_learned_bench PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(hindsight_learned_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  add_dependencies(hindsight_learned_bench hindsight_torch)

  add_executable(hindsight_genplan_bench genplan_bench.cc)
  target_link_libraries(hindsight_genplan_bench PRIVATE hindsight::torchplugin benchmark::benchmark)
  target_include_directories(hindsight_genplan_bench PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(hindsight_genplan_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  add_dependencies(hindsight_genplan_bench hindsight_torch)
endif()
