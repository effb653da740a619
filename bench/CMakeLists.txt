add_executable(mineloop_bench bench_worldgen.cpp bench_sensors.cpp bench_survey.cpp bench_matcher.cpp
               bench_scancontext.cpp bench_matchers.cpp bench_pcl_baselines.cpp
               bench_mapper.cpp bench_retrieval.cpp bench_bruceton_pairs.cpp
               bench_pair_scores.cpp)
target_link_libraries(mineloop_bench PRIVATE mineloop_app mineloop_warnings benchmark::benchmark
                      benchmark::benchmark_main nanoflann::nanoflann TBB::tbb
                      # The PCL baseline of bench_matcher.cpp, templates compiled in (trap 1).
                      pcl_registration pcl_kdtree pcl_search pcl_common FLANN::FLANN)
target_include_directories(mineloop_bench PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(mineloop_bench PRIVATE MINELOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# PCL's headers are not -Wpedantic clean; GCC 12 warns falsely inside Eigen through PCL's
# SVD code (trap 4).
set_source_files_properties(bench_matcher.cpp PROPERTIES COMPILE_OPTIONS
                            "-Wno-pedantic;-Wno-array-bounds;-Wno-maybe-uninitialized")
