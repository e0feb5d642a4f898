# Module planning: being built (see its headers).
add_library(hindsight_planning INTERFACE)
add_library(hindsight::planning ALIAS hindsight_planning)
target_include_directories(hindsight_planning INTERFACE ${PROJECT_SOURCE_DIR}/src)
