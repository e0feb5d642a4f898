# Module generative: being built (see its headers).
add_library(hindsight_generative INTERFACE)
add_library(hindsight::generative ALIAS hindsight_generative)
target_include_directories(hindsight_generative INTERFACE ${PROJECT_SOURCE_DIR}/src)
