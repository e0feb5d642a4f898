# Module report: being built (see its headers).
add_library(hindsight_report INTERFACE)
add_library(hindsight::report ALIAS hindsight_report)
target_include_directories(hindsight_report INTERFACE ${PROJECT_SOURCE_DIR}/src)
