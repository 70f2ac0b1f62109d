# SPDX-License-Identifier: Apache-2.0
# caustics_common: math, geometry, scene, bounds, table. Depends on nothing of ours and
# on no service library (no gRPC, no SQLite, no Embree).
add_library(caustics_common STATIC)
target_include_directories(caustics_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(caustics_common
  PUBLIC glm::glm tl::expected Threads::Threads caustics_settings
  PRIVATE caustics_warnings nlohmann_json::nlohmann_json PkgConfig::XXHASH)

add_subdirectory(util)
add_subdirectory(math)
add_subdirectory(geometry)
add_subdirectory(scene)
add_subdirectory(table)
add_subdirectory(bounds)
add_subdirectory(solve)
