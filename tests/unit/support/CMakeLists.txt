# SPDX-License-Identifier: Apache-2.0
# Tests of the brute-force oracle itself (tests/support).
caustics_add_unit_test(unit_support_tests
  forward_oracle_test.cpp
  path_sampler_test.cpp
  photon_oracle_test.cpp
  procedural_meshes_test.cpp)
target_link_libraries(unit_support_tests PRIVATE caustics_test_support)
