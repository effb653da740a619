add_executable(mineloop_bench bench_worldgen.cpp bench_sensors.cpp)
target_link_libraries(mineloop_bench PRIVATE mineloop_worldgen mineloop_sensors mineloop_warnings benchmark::benchmark
                      benchmark::benchmark_main)
