# SPDX-License-Identifier: Apache-2.0
# Precompute jobs: scene slices, mesh decoding, the scheduler.
target_sources(caustics_server_lib PRIVATE
  mesh_codec.cpp
  scene_slice.cpp
  scheduler.cpp
  scheduler_status.cpp
  slice_scene.cpp)
