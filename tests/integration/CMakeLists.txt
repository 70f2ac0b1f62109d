# SPDX-License-Identifier: Apache-2.0
# Command-line integration tests (bash): run the built tools on generated scenes that use
# the shared test meshes, and on broken inputs.
add_test(NAME bounds_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bounds_cli_test.sh
          $<TARGET_FILE:caustics-bounds> ${CAUSTICS_SHARED_DIR}/scenes/meshes
          ${PROJECT_SOURCE_DIR})
set_tests_properties(bounds_cli PROPERTIES LABELS integration TIMEOUT 900)

# caustics-cache --db on a store file filled by caustics-cache-fixture (the tables of two
# small scenes, computed in-process, with their mesh), checked against caustics-bounds.
add_executable(caustics-cache-fixture cache_fixture_main.cpp)
target_link_libraries(caustics-cache-fixture PRIVATE caustics_store caustics_common
  caustics_warnings)
add_test(NAME cache_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cache_cli_test.sh
          $<TARGET_FILE:caustics-cache> $<TARGET_FILE:caustics-cache-fixture>
          $<TARGET_FILE:caustics-bounds> ${PROJECT_SOURCE_DIR})
set_tests_properties(cache_cli PROPERTIES LABELS integration TIMEOUT 600)
