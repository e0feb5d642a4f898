# Module socialnav: being built (see its headers).
add_library(hindsight_socialnav INTERFACE)
add_library(hindsight::socialnav ALIAS hindsight_socialnav)
target_include_directories(hindsight_socialnav INTERFACE ${PROJECT_SOURCE_DIR}/src)
