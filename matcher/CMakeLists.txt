# The node matcher (the paper, Sec. 3): no simulator type, no Bullet, Embree or worldgen.
add_library(mineloop_matcher
  tricp.cpp        # trimmed ICP, 2D and 3D (nanoflann)
  classifier.cpp   # Gaussian Phi and logistic regression
  compare.cpp      # CompareNodes (Fig. 3)
  training.cpp     # thresholds and classifiers per degree
)
target_include_directories(mineloop_matcher PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mineloop_matcher
  PUBLIC Eigen3::Eigen
  PRIVATE nanoflann::nanoflann TBB::tbb mineloop_warnings)
