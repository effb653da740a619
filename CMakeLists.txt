cmake_minimum_required(VERSION 3.25)
# C is declared because PCL's VTK dependency asks for MPI's C target (DEPENDENCIES.md, trap 2).
project(mineloop VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(MINELOOP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MINELOOP_BUILD_BENCH "Build the Google Benchmark suites" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# ---- dependencies: Debian 12 packages only ---------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL 5.5 REQUIRED)
find_package(embree 3 REQUIRED)             # target `embree`, header <embree3/rtcore.h>
find_package(Bullet REQUIRED)               # CMake's module: absolute paths (trap 7)
find_package(octomap REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search filters features registration)
find_package(nanoflann REQUIRED)            # 1.4.3: SearchParams, squared distances (trap 8)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(MPI REQUIRED COMPONENTS C)   # Open MPI: sweeps across machines
find_package(HDF5 REQUIRED COMPONENTS C)  # the training-data export (apps/export.cpp)
find_package(GDAL CONFIG REQUIRED)        # plans from mine-map files (trap 9)
if(MINELOOP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(MINELOOP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

add_link_options(-Wl,--as-needed)

# Warnings on every target of ours; never -march=native (PCL is built without it, trap 3).
add_library(mineloop_warnings INTERFACE)
target_compile_options(mineloop_warnings INTERFACE -Wall -Wextra -Wpedantic)
# GCC 12 reports a false -Wrestrict inside std::string for `"literal" + std::string(...)` at -O2
# (GCC bug 105329); it says nothing about our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(mineloop_warnings INTERFACE -Wno-restrict)
endif()
# A unity build (the release and sanitize presets) includes the .cpp files into one source, and
# GCC then takes a type of a file's anonymous namespace held by one of its lambdas for a
# header's, which is what -Wsubobject-linkage is about; it says nothing about a .cpp file.
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(mineloop_warnings INTERFACE -Wno-subobject-linkage)
endif()

# CGAL's headers are heavy: only the .cpp files that need them link this.
add_library(mineloop_cgal INTERFACE)
target_link_libraries(mineloop_cgal INTERFACE CGAL::CGAL)
# CGAL throws on precondition failures; keep its assertions in Release too (cheap).
target_compile_definitions(mineloop_cgal INTERFACE CGAL_DISABLE_ROUNDING_MATH_CHECK)

add_subdirectory(common)
add_subdirectory(worldgen)
add_subdirectory(sensors)
add_subdirectory(robot)
add_subdirectory(matcher)
add_subdirectory(mapper)
add_subdirectory(results)
add_subdirectory(apps)

if(MINELOOP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MINELOOP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
