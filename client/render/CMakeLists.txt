# SPDX-License-Identifier: Apache-2.0
# caustics_render: the ray-tracing boundary (embree_scene, the only Embree user), the
# pinhole camera, specular BSDFs, the camera-side integrator and the caustic estimator,
# and the render driver (light tracer, film and passes) that caustics-render runs.
add_library(caustics_render STATIC embree_scene.cpp camera.cpp bsdf.cpp
  integrator.cpp caustic_estimator.cpp caustic_pairs.cpp mis_weights.cpp light_tracer.cpp
  photon_budget.cpp renderer.cpp renderer_maps.cpp
  area_light.cpp area_caustics.cpp area_lighting.cpp)
target_link_libraries(caustics_render
  PUBLIC caustics_common
  PRIVATE embree caustics_warnings)
