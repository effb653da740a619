# The app layer: config parsing, stage orchestration and every file the project writes.
add_library(mineloop_app
  scenario.cpp
  sensor_list.cpp
  output.cpp
  staging.cpp      # staging directories removed on a signal, or by the next command
  plan_json.cpp
  map_figure.cpp
  commands.cpp
  survey_files.cpp
  format.cpp
  dataset.cpp
  pcd_file.cpp     # the only file that includes PCL (any PCD encoding)
  matching.cpp
  match_shards.cpp # `match` split across processes, merged into the same bytes
  localization.cpp # the mapper over a data set, graded against the true map
  experiment.cpp   # `mineloop run`: surveys, then every matcher under both protocols
  resources.cpp    # wall time and peak memory of a stage
  report.cpp
  regress.cpp
  sweep.cpp
  mpi.cpp          # the only file that includes MPI
  export.cpp       # the only file that includes HDF5
)
target_link_libraries(mineloop_app
  PUBLIC mineloop_worldgen mineloop_sensors mineloop_robot mineloop_matcher mineloop_mapper mineloop_results
         nlohmann_json::nlohmann_json
  PRIVATE mineloop_warnings yaml-cpp TBB::tbb MPI::MPI_C HDF5::HDF5 pcl_io pcl_common)
target_include_directories(mineloop_app SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
set_source_files_properties(pcd_file.cpp PROPERTIES COMPILE_OPTIONS "-Wno-pedantic")

add_executable(mineloop main.cpp)
target_link_libraries(mineloop PRIVATE mineloop_app mineloop_warnings CLI11::CLI11)
# The plotting scripts of the report and the sweeps (MINELOOP_RESULTS_DIR overrides it).
target_compile_definitions(mineloop_app PRIVATE MINELOOP_RESULTS_DIR="${PROJECT_SOURCE_DIR}/results")
