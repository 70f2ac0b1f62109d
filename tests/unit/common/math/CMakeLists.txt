# SPDX-License-Identifier: Apache-2.0
caustics_add_unit_test(unit_math_tests
  interval_test.cpp
  polynomial_test.cpp
  poly2_differential_test.cpp
  bernstein_test.cpp
  rational_bound_test.cpp
  remainder_test.cpp
  taylor1_test.cpp)
