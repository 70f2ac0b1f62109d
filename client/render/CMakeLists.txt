# SPDX-License-Identifier: Apache-2.0
# caustics_render: the ray-tracing boundary (embree_scene, the only Embree user) and the
# pinhole camera.
add_library(caustics_render STATIC embree_scene.cpp camera.cpp bsdf.cpp)
target_link_libraries(caustics_render
  PUBLIC caustics_common
  PRIVATE embree caustics_warnings)
