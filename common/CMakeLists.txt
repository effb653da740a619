add_library(mineloop_common
  geometry.cpp
  rng.cpp
  ply.cpp
  pcd.cpp
  raster.cpp
  params.cpp  # declared parameters of a module
)
target_include_directories(mineloop_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mineloop_common PUBLIC Eigen3::Eigen PRIVATE mineloop_warnings PNG::PNG)
