# SPDX-License-Identifier: Apache-2.0
target_sources(caustics_common PRIVATE chain_polynomials.cpp box_analysis.cpp
  triangle_bounder.cpp table_key.cpp table_compute.cpp)
