# SPDX-License-Identifier: Apache-2.0
target_sources(caustics_common PRIVATE
  polynomial.cpp
  polynomial_transform.cpp
  bernstein.cpp
  bernstein_convert.cpp
  coeff_alloc.cpp
  poly2.cpp
  rational_bound.cpp
  remainder.cpp)
# The bounder's hot kernels: -O3 (vectorizer, unrolling). No fast-math and no FMA
# contraction target, so results stay bit-identical to -O2.
set_source_files_properties(bernstein_convert.cpp rational_bound.cpp polynomial.cpp
  TARGET_DIRECTORY caustics_common PROPERTIES COMPILE_OPTIONS "-O3")
