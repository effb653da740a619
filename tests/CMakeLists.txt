include(GoogleTest)

file(GLOB MINELOOP_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(mineloop_tests ${MINELOOP_UNIT_TESTS})
target_link_libraries(mineloop_tests PRIVATE mineloop_worldgen mineloop_sensors mineloop_robot mineloop_matcher mineloop_results mineloop_app mineloop_warnings
                      GTest::gtest GTest::gtest_main TBB::tbb
                      pcl_io pcl_common  # test_pcd_file.cpp writes PCDs in every encoding
                      GDAL::GDAL)        # test_plan_file.cpp converts plans between formats
target_include_directories(mineloop_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(mineloop_tests PRIVATE
  MINELOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(mineloop_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# End-to-end tests of the CLI: exit codes, files written, determinism. Three scripts, so that
# CTest runs them side by side: the commands on the default mine and bad input (cli), the
# paper's chain on bruceton (bruceton), every matcher and the mapper on a small mine (matchers).
# COST is about their time in seconds on 2 cores, so that a fresh build starts the longest first.
function(mineloop_e2e name cost)
  add_test(NAME e2e.${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/${name}.sh
           $<TARGET_FILE:mineloop> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/e2e-${name})
  set_tests_properties(e2e.${name} PROPERTIES LABELS e2e TIMEOUT 3000 COST ${cost})
endfunction()
mineloop_e2e(cli 85)
mineloop_e2e(bruceton 330)
mineloop_e2e(matchers 110)

# Sweeps: the same merged bytes serially, in shards, under mpirun -np 2 and after a resume.
add_test(NAME sweep.distributed COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep/distributed.sh
         $<TARGET_FILE:mineloop> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/sweep-out)
set_tests_properties(sweep.distributed PROPERTIES LABELS sweep TIMEOUT 900)

# The regression suite: small scenarios against their committed references; and a check
# that it catches a deliberately broken matcher.
file(GLOB MINELOOP_REGRESSION_SCENARIOS CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/scenarios/regression/*.yaml)
foreach(scenario ${MINELOOP_REGRESSION_SCENARIOS})
  get_filename_component(name ${scenario} NAME_WE)
  add_test(NAME regression.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/regression/check.sh $<TARGET_FILE:mineloop>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/regression-out ${name})
  set_tests_properties(regression.${name} PROPERTIES LABELS regression TIMEOUT 900)
endforeach()
add_test(NAME regression.catches_degradation
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/regression/degradation.sh $<TARGET_FILE:mineloop>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/regression-degraded)
set_tests_properties(regression.catches_degradation PROPERTIES LABELS regression TIMEOUT 900)

# Every shipped sweep parses and every item's scenario is valid (the sweeps themselves run in
# scripts/make-reference; their results are in results/reference/sweeps/).
file(GLOB MINELOOP_SWEEPS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/sweeps/*.yaml
     ${PROJECT_SOURCE_DIR}/scenarios/scale/*.yaml)
list(FILTER MINELOOP_SWEEPS EXCLUDE REGEX "/base\\.yaml$")
foreach(sweep ${MINELOOP_SWEEPS})
  get_filename_component(name ${sweep} NAME_WE)
  add_test(NAME sweep.valid.${name} COMMAND $<TARGET_FILE:mineloop> sweep ${sweep} --dry-run)
  set_tests_properties(sweep.valid.${name} PROPERTIES LABELS sweep)
endforeach()

# The HDF5 export read back in Python (h5py + numpy): shapes, labels, transforms, bad input.
add_test(NAME export.roundtrip COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/export/roundtrip.sh
         $<TARGET_FILE:mineloop> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/export-out)
set_tests_properties(export.roundtrip PROPERTIES LABELS export TIMEOUT 600)

# A matcher from outside: the HDF5 export scored by docs/examples/radial_histogram_matcher.py
# and graded with `mineloop grade`; the paper's own scores reproduce its figures; bad files.
add_test(NAME external.grade COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/external/run.sh
         $<TARGET_FILE:mineloop> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/external-out)
set_tests_properties(external.grade PROPERTIES LABELS external TIMEOUT 900)

# The scale ladder's plotter on made-up ladders of known exponents, and its bad input.
add_test(NAME scaling.plot COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scaling/check_plot.py
         ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scaling-out)
set_tests_properties(scaling.plot PROPERTIES LABELS scaling TIMEOUT 300)
