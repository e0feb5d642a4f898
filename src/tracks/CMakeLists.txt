# Module tracks: being built (see its headers).
add_library(hindsight_tracks INTERFACE)
add_library(hindsight::tracks ALIAS hindsight_tracks)
target_include_directories(hindsight_tracks INTERFACE ${PROJECT_SOURCE_DIR}/src)
