# Module sim: being built (see its headers).
add_library(hindsight_sim INTERFACE)
add_library(hindsight::sim ALIAS hindsight_sim)
target_include_directories(hindsight_sim INTERFACE ${PROJECT_SOURCE_DIR}/src)
