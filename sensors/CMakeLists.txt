add_library(mineloop_sensors
  raycast_scene.cpp   # the only file that sees Embree
  lms200.cpp
  lms200_chunk.cpp    # per-chunk rays and casts of the LMS-200 model
  lms200_returns.cpp  # per-chunk noise: from hits to returns
  simd_kernels.cpp    # SSE2 batch kernels, bit-identical to their scalar references
)
target_link_libraries(mineloop_sensors PUBLIC mineloop_common TBB::tbb PRIVATE embree mineloop_warnings)
