# SPDX-License-Identifier: Apache-2.0
# caustics_proto_codec: caustics.v1 <-> domain conversions shared by the worker
# (client/net) and the server (server/service), so that each message has one codec.
# Beside proto/ rather than in common/, which must not depend on protobuf.
add_library(caustics_proto_codec STATIC plan_codec.cpp)
target_include_directories(caustics_proto_codec PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(caustics_proto_codec
  PUBLIC caustics_proto caustics_common
  PRIVATE caustics_warnings)
