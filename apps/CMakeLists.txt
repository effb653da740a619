# The app layer: config parsing, stage orchestration and every file the project writes.
add_library(mineloop_app
  scenario.cpp
  output.cpp
  plan_json.cpp
  map_figure.cpp
  commands.cpp
  survey_files.cpp
  format.cpp
  dataset.cpp
  matching.cpp
  export.cpp
)
target_link_libraries(mineloop_app
  PUBLIC mineloop_worldgen mineloop_sensors mineloop_robot mineloop_matcher nlohmann_json::nlohmann_json
  PRIVATE mineloop_warnings yaml-cpp HDF5::HDF5)

add_executable(mineloop main.cpp)
target_link_libraries(mineloop PRIVATE mineloop_app mineloop_warnings CLI11::CLI11)
