# SPDX-License-Identifier: Apache-2.0
set(CAUSTICS_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
  "The team's shared/ folder (test meshes live in scenes/meshes)")
find_package(GTest CONFIG REQUIRED)
include(GoogleTest)
add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(bench)
add_subdirectory(integration)
add_subdirectory(golden)
