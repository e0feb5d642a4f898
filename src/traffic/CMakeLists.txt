# Module traffic: being built (see its headers).
add_library(hindsight_traffic INTERFACE)
add_library(hindsight::traffic ALIAS hindsight_traffic)
target_include_directories(hindsight_traffic INTERFACE ${PROJECT_SOURCE_DIR}/src)
