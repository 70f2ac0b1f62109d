# SPDX-License-Identifier: Apache-2.0
# Precompute jobs: table plans as job-row JSON (plan_json), their meshes from the store
# (plan_meshes), mesh decoding, the scheduler.
target_sources(caustics_server_lib PRIVATE
  mesh_codec.cpp
  plan_json.cpp
  plan_meshes.cpp
  scheduler.cpp
  scheduler_status.cpp)
