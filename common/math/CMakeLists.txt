# SPDX-License-Identifier: Apache-2.0
target_sources(caustics_common PRIVATE
  interval.cpp
  polynomial.cpp
  polynomial_transform.cpp
  bernstein.cpp
  rational_bound.cpp
  remainder.cpp)
