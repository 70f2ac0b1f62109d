# SPDX-License-Identifier: Apache-2.0
# Correctness of the caustic bounder against the brute-force oracle (tests/support).
caustics_add_unit_test(unit_bounds_tests
  hard_cases_test.cpp
  mesh_conservativeness_test.cpp
  pair_candidates_test.cpp
  pair_check.cpp
  pair_conservativeness_test.cpp
  pair_geometry_test.cpp
  pair_hard_cases_test.cpp
  pair_random_test.cpp
  pair_table_test.cpp
  pair_tightness_test.cpp
  table_compute_test.cpp
  table_key_pin_test.cpp
  two_bounce_plan_test.cpp)
target_link_libraries(unit_bounds_tests PRIVATE caustics_test_support)
