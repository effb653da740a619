add_executable(mineloop_bench bench_worldgen.cpp bench_sensors.cpp)
target_link_libraries(mineloop_bench PRIVATE mineloop_app mineloop_warnings benchmark::benchmark
                      benchmark::benchmark_main)
target_compile_definitions(mineloop_bench PRIVATE MINELOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
