# SPDX-License-Identifier: Apache-2.0
# Scene: scene.json parser, OBJ loading, validation, mesh content hash, effect analysis.
target_sources(caustics_common PRIVATE
  effects.cpp
  mesh_hash.cpp
  obj_loader.cpp
  scene_json.cpp)
