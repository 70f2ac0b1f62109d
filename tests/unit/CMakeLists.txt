# SPDX-License-Identifier: Apache-2.0
# One test binary per folder of common/ (tests mirror the source tree).

# caustics_unit_tests: builds every unit-test binary and nothing else (the CI sanitizer
# pass builds only this target, then runs `ctest -L unit`).
add_custom_target(caustics_unit_tests)

# caustics_add_unit_test(NAME src...): a GoogleTest binary linked to caustics_common,
# registered per test case with the label "unit".
function(caustics_add_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE caustics_common caustics_warnings GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    CAUSTICS_TEST_MESHES="${CAUSTICS_TEST_MESHES_DIR}"
    CAUSTICS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  add_dependencies(caustics_unit_tests ${name})
endfunction()

add_subdirectory(common/math)
add_subdirectory(common/util)
add_subdirectory(common/scene)
add_subdirectory(support)
add_subdirectory(common/table)
add_subdirectory(common/bounds)
add_subdirectory(common/solve)
add_subdirectory(client/image)
add_subdirectory(client/render)
add_subdirectory(client/net)
add_subdirectory(server/store)
add_subdirectory(server/jobs)
