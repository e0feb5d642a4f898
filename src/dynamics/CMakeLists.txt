# Module dynamics: being built (see its headers).
add_library(hindsight_dynamics INTERFACE)
add_library(hindsight::dynamics ALIAS hindsight_dynamics)
target_include_directories(hindsight_dynamics INTERFACE ${PROJECT_SOURCE_DIR}/src)
