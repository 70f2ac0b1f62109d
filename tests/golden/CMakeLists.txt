# SPDX-License-Identifier: Apache-2.0
# Golden image test: a short render of scene.json against reference.exr (a long enumerate
# render), judged per pixel by a z-test with the measured variance (golden_test.cpp).
add_executable(golden_render_test golden_test.cpp)
target_link_libraries(golden_render_test PRIVATE caustics_render caustics_image
  caustics_common caustics_warnings GTest::gtest_main)
target_compile_definitions(golden_render_test PRIVATE
  CAUSTICS_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(golden_render_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS golden)
