# SPDX-License-Identifier: Apache-2.0
target_sources(caustics_common PRIVATE chain_polynomials.cpp box_analysis.cpp
  triangle_bounder.cpp bound_params.cpp table_plan.cpp table_key.cpp table_compute.cpp
  leaf_splat.cpp pair_box.cpp pair_bounder.cpp
  pair_geometry.cpp pair_bvh.cpp pair_piece_tests.cpp pair_candidates.cpp)
# See common/math/CMakeLists.txt: the per-box kernels are inlined here.
set_source_files_properties(chain_polynomials.cpp box_analysis.cpp pair_box.cpp
  TARGET_DIRECTORY caustics_common PROPERTIES COMPILE_OPTIONS "-O3")
