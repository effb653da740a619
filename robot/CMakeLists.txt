# The robot: Bullet vehicle, route, controller, odometry, node detection, survey.
add_library(mineloop_robot
  vehicle.cpp          # the only file that sees Bullet
  odometry.cpp
  route.cpp
  detour.cpp           # the shortest drive round a corridor the vehicle cannot drive
  controller.cpp
  node_detection.cpp   # the node, its radius and degree from the 2D local map
  detection_grid.cpp   # its occupancy grid and feature transform
  gvd_skeleton.cpp     # its GVD skeleton and meet points
  cloud.cpp            # the only file that sees PCL
  change_schedule.cpp  # which change sites are there at each pass
  lidar_pass.cpp       # spinning lidars on the move: poses, rotations in the odometry frame
  drive_through.cpp    # the survey that does not stop
  tour.cpp             # the stop-and-go tour, and a leg the vehicle cannot drive
  survey.cpp           # the only file that sees OctoMap
)
target_include_directories(mineloop_robot PRIVATE ${BULLET_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(mineloop_robot
  PUBLIC mineloop_worldgen mineloop_sensors
  PRIVATE ${BULLET_LIBRARIES} ${OCTOMAP_LIBRARIES} pcl_filters pcl_common nanoflann::nanoflann TBB::tbb
          mineloop_warnings)
# Bullet's and PCL's headers are not -Wpedantic clean.
set_source_files_properties(vehicle.cpp cloud.cpp PROPERTIES COMPILE_OPTIONS "-Wno-pedantic")
# GCC 12 at -O3 reports a false -Wfree-nonheap-object inside std::vector<int> for this file
# (inlined reallocation in the 1D distance transform); GCC 13 does not.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  set_source_files_properties(detection_grid.cpp PROPERTIES COMPILE_OPTIONS "-Wno-free-nonheap-object")
endif()
