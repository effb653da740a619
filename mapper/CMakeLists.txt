# The multi-hypothesis topological mapper over arrivals, fed by any matcher. No simulator
# type: it runs on real robot data too.
add_library(mineloop_mapper
  settings.cpp    # declared parameters
  arrival.cpp     # arrivals from the sensed stops and the odometry
  evidence.cpp    # the matcher's pairs as log likelihood ratios
  sensing.cpp     # hidden and phantom exits: explanations of what an arrival saw
  geometry.cpp    # the loop residual of a place seen again
  hypothesis.cpp  # one map hypothesis: branches and their factors
  mapper.cpp      # expand, weigh, normalise, prune
  input_json.cpp  # the whole input as one JSON document (mapper_input.json)
)
target_include_directories(mineloop_mapper PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mineloop_mapper PUBLIC mineloop_matcher mineloop_common Eigen3::Eigen
                      PRIVATE mineloop_warnings)
