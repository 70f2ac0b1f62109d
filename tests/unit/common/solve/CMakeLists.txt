# SPDX-License-Identifier: Apache-2.0
# The exact specular path solver against the brute-force oracle (tests/support).
caustics_add_unit_test(unit_solve_tests specular_solve_test.cpp solve_cases_test.cpp)
target_link_libraries(unit_solve_tests PRIVATE caustics_test_support)
target_sources(unit_solve_tests PRIVATE solve_record_test.cpp solve_fast_vs_rigorous_test.cpp)
# Two-vertex chains: the composite map and the solver against the ray-geometry oracle.
caustics_add_unit_test(unit_two_vertex_tests two_vertex_map_test.cpp two_vertex_solve_test.cpp
                       two_vertex_hard_cases_test.cpp)
target_link_libraries(unit_two_vertex_tests PRIVATE caustics_test_support)
