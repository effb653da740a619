# Node matchers: the interface and registry, the paper's (Sec. 3) and the baselines. No
# simulator type, no Bullet, Embree or worldgen: they run on real robot data too.
# The k-d tree's 2D walk on the Delaunay graph (CGAL inside): a library of its own, so that
# CGAL's -frounding-math reaches this file only and not the matcher's arithmetic.
add_library(mineloop_matcher_delaunay OBJECT delaunay_walk.cpp)
set_target_properties(mineloop_matcher_delaunay PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(mineloop_matcher_delaunay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mineloop_matcher_delaunay PUBLIC Eigen3::Eigen
                      PRIVATE mineloop_warnings mineloop_cgal)

add_library(mineloop_matcher
  calibration.cpp        # a matcher's output as a likelihood ratio (for mappers)
  registry.cpp           # matchers by name
  node_source.cpp        # observations read one at a time
  pair_scores.cpp        # every pair's score, by column
  threshold_matcher.cpp  # the baselines' shared shape: degree gate, score, learnt threshold
  kdtree.cpp             # the closest-point k-d tree (nanoflann's splits, flat search)
  coherent_order.cpp     # the order its queries are made in (Morton)
  tricp.cpp              # trimmed ICP, 2D and 3D
  classifier.cpp         # Gaussian Phi and logistic regression
  retrieval.cpp          # retrieval before registration: radius signatures, k nearest
  prepare.cpp            # a node made ready for matching (centred, cropped, k-d trees)
  compare.cpp            # CompareNodes (Fig. 3)
  training.cpp           # thresholds and classifiers per degree
  paper_model.cpp        # the paper's model.json
  paper_matcher.cpp      # the paper's pipeline as a matcher
  radius_only.cpp        # baseline: degree and radius difference
  scancontext.cpp        # baseline: Scan Context (Kim & Kim 2018)
  gicp_matcher.cpp       # baseline: PCL GICP from the 8 starts (PCL inside)
  fpfh_ransac.cpp        # baseline: PCL FPFH + SampleConsensusPrerejective (PCL inside)
  voxel_thin.cpp         # 3D scans thinned to voxel centroids (both PCL baselines)
)
target_include_directories(mineloop_matcher PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(mineloop_matcher SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(mineloop_matcher
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE nanoflann::nanoflann TBB::tbb mineloop_warnings mineloop_matcher_delaunay
          # PCL's templates are compiled into the two files that use it (trap 1)
          pcl_registration pcl_features pcl_filters pcl_kdtree pcl_search pcl_common
          FLANN::FLANN)
# PCL's headers are not -Wpedantic clean; GCC 12 warns falsely inside Eigen through PCL (trap 4).
set_source_files_properties(gicp_matcher.cpp fpfh_ransac.cpp PROPERTIES COMPILE_OPTIONS
                            "-Wno-pedantic;-Wno-array-bounds;-Wno-maybe-uninitialized")
