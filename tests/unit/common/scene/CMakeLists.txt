# SPDX-License-Identifier: Apache-2.0
# Scene and geometry tests: OBJ loading, scene.json validation, mesh hash, effects.
caustics_add_unit_test(unit_scene_tests
  effects_test.cpp
  geometry_test.cpp
  mesh_hash_test.cpp
  obj_loader_test.cpp
  scene_json_test.cpp)
