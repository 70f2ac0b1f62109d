# SPDX-License-Identifier: Apache-2.0
target_sources(caustics_common PRIVATE
  interval.cpp
  polynomial.cpp
  polynomial_transform.cpp
  bernstein.cpp
  bernstein_convert.cpp
  coeff_alloc.cpp
  rational_bound.cpp
  remainder.cpp)
