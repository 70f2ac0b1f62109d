# SPDX-License-Identifier: Apache-2.0
# Brute-force oracle for the caustic bound tests (forward map, FD irradiance, sampler).
add_library(caustics_test_support STATIC
  forward_oracle.cpp
  photon_oracle.cpp
  photon_scene.cpp
  path_sampler.cpp
  procedural_meshes.cpp
  solver_comparison.cpp
  two_vertex_cases.cpp
  two_vertex_oracle.cpp)
target_include_directories(caustics_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(caustics_test_support
  PUBLIC caustics_common
  PRIVATE caustics_warnings)
