# Module scenarios: being built (see its headers).
add_library(hindsight_scenarios INTERFACE)
add_library(hindsight::scenarios ALIAS hindsight_scenarios)
target_include_directories(hindsight_scenarios INTERFACE ${PROJECT_SOURCE_DIR}/src)
