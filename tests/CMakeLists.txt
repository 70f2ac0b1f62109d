# SPDX-License-Identifier: Apache-2.0
# Every test finds its data inside the repository: the vendored test meshes
# (tests/data/README.md says where each comes from). Nothing outside the checkout is read.
set(CAUSTICS_TEST_MESHES_DIR "${PROJECT_SOURCE_DIR}/tests/data/meshes")
find_package(GTest CONFIG REQUIRED)
include(GoogleTest)
add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(bench)
add_subdirectory(integration)
add_subdirectory(golden)
