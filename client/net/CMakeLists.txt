# SPDX-License-Identifier: Apache-2.0
# caustics_net: the worker's side of the cache service — per-table requests built from a
# scene, the gRPC client (deadlines, retries, resume by band) and the acquisition flow.
# It needs no server code. caustics_net_embedded adds the in-process service (the
# server library on a local SQLite file) for caustics-render without --server.
add_library(caustics_net STATIC
  table_spec.cpp
  proto_convert.cpp
  band_assembly.cpp
  cache_client.cpp
  cache_stream.cpp
  grpc_channel.cpp
  table_fetch.cpp)
target_link_libraries(caustics_net
  PUBLIC caustics_common
  PRIVATE caustics_proto caustics_proto_codec gRPC::grpc++ absl::base caustics_warnings)

add_library(caustics_net_embedded STATIC embedded.cpp)
target_link_libraries(caustics_net_embedded
  PUBLIC caustics_net
  PRIVATE caustics_server_lib gRPC::grpc++ caustics_warnings)

# The cache-maintenance calls of caustics.v1 (admin_client.*), on caustics_net's deadline
# and retry rule; only caustics-cache --server uses them.
add_library(caustics_net_admin STATIC admin_client.cpp)
target_link_libraries(caustics_net_admin
  PUBLIC caustics_net
  PRIVATE caustics_proto caustics_proto_codec gRPC::grpc++ caustics_warnings)
