# SPDX-License-Identifier: Apache-2.0
# Geometry: vec, triangle, mesh, receiver, transform (header-only except mesh.cpp).
target_sources(caustics_common PRIVATE mesh.cpp)
