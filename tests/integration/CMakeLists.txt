# SPDX-License-Identifier: Apache-2.0
# Command-line integration tests (bash): run the built tools on generated scenes that use
# the shared test meshes, and on broken inputs.
add_test(NAME bounds_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bounds_cli_test.sh
          $<TARGET_FILE:caustics-bounds> ${CAUSTICS_SHARED_DIR}/scenes/meshes
          ${PROJECT_SOURCE_DIR})
set_tests_properties(bounds_cli PROPERTIES LABELS integration TIMEOUT 900)
