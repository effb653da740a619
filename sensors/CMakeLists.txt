add_library(mineloop_sensors
  raycast_scene.cpp   # the only file that sees Embree
  lms200.cpp
)
target_link_libraries(mineloop_sensors PUBLIC mineloop_common TBB::tbb PRIVATE embree mineloop_warnings)
