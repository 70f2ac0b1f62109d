# SPDX-License-Identifier: Apache-2.0
# Render boundary tests: Embree queries against a double-precision brute force, shadow
# rays, and the pinhole camera.
caustics_add_unit_test(unit_render_tests embree_scene_test.cpp camera_test.cpp
  bsdf_test.cpp)
target_link_libraries(unit_render_tests PRIVATE caustics_render)

# Integrator and caustic estimator: closed forms on a flat mirror, unbiasedness of the
# bounded estimator against enumerate (R and T), camera paths, determinism.
caustics_add_unit_test(unit_integrator_tests integrator_test.cpp radiance_test.cpp
  caustic_estimator_test.cpp flat_refraction_test.cpp)
target_link_libraries(unit_integrator_tests PRIVATE caustics_render caustics_test_support)

# Render driver tests: the light tracer against closed forms (flat mirror, flat water,
# camera splat weight) and the renderer's modes against each other.
caustics_add_unit_test(unit_render_driver_tests light_tracer_test.cpp renderer_test.cpp
  area_light_test.cpp area_caustics_test.cpp two_bounce_light_tracer_test.cpp
  two_bounce_glass_test.cpp)
target_link_libraries(unit_render_driver_tests PRIVATE caustics_render caustics_test_support)

# --mode auto (issue 11): MIS weights of one path sum to 1, auto against enumerate and the
# light tracer, bounded alone behind specular vertices.
caustics_add_unit_test(unit_auto_mode_tests auto_mode_test.cpp auto_mode_specular_test.cpp)
target_link_libraries(unit_auto_mode_tests PRIVATE caustics_render caustics_test_support)
