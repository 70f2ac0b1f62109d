# SPDX-License-Identifier: Apache-2.0
target_sources(caustics_common PRIVATE specular_solve.cpp path_geometry.cpp solve_record.cpp
                                       interval_search.cpp cone_exclusion.cpp
                                       two_vertex_map.cpp two_vertex_solve.cpp)
