include(GoogleTest)

file(GLOB MINELOOP_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(mineloop_tests ${MINELOOP_UNIT_TESTS})
target_link_libraries(mineloop_tests PRIVATE mineloop_worldgen mineloop_sensors mineloop_robot mineloop_matcher mineloop_app mineloop_warnings
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(mineloop_tests PRIVATE
  MINELOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(mineloop_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# End-to-end tests of the CLI: exit codes, files written, determinism.
add_test(NAME e2e.cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/cli.sh $<TARGET_FILE:mineloop>
         ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/e2e-out)
set_tests_properties(e2e.cli PROPERTIES LABELS e2e TIMEOUT 3000)

# The HDF5 export read back in Python (h5py + numpy): shapes, labels, transforms, bad input.
add_test(NAME export.roundtrip COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/export/roundtrip.sh
         $<TARGET_FILE:mineloop> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/export-out)
set_tests_properties(export.roundtrip PROPERTIES LABELS export TIMEOUT 600)
