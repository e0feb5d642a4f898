# Module prediction: being built (see its headers).
add_library(hindsight_prediction INTERFACE)
add_library(hindsight::prediction ALIAS hindsight_prediction)
target_include_directories(hindsight_prediction INTERFACE ${PROJECT_SOURCE_DIR}/src)
