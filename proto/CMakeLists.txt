# SPDX-License-Identifier: Apache-2.0
# caustics_proto: the generated protobuf + gRPC library of proto/caustics/v1.
# protoc runs with --proto_path=proto, so generated headers are included as
# "caustics/v1/cache_service.grpc.pb.h" (from ${CMAKE_CURRENT_BINARY_DIR}/gen).
set(caustics_proto_files scene_slice cache_service)
set(caustics_proto_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${caustics_proto_gen_dir}/caustics/v1)

set(caustics_proto_sources)
set(caustics_proto_outputs)
foreach(name IN LISTS caustics_proto_files)
  list(APPEND caustics_proto_sources ${CMAKE_CURRENT_SOURCE_DIR}/caustics/v1/${name}.proto)
  set(out ${caustics_proto_gen_dir}/caustics/v1/${name})
  list(APPEND caustics_proto_outputs ${out}.pb.cc ${out}.pb.h ${out}.grpc.pb.cc ${out}.grpc.pb.h)
endforeach()

add_custom_command(OUTPUT ${caustics_proto_outputs}
  COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
          --cpp_out=${caustics_proto_gen_dir} --grpc_out=${caustics_proto_gen_dir}
          --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
          ${caustics_proto_sources}
  DEPENDS ${caustics_proto_sources} protobuf::protoc gRPC::grpc_cpp_plugin
  COMMENT "Generating protobuf and gRPC code for caustics.v1"
  VERBATIM)

add_library(caustics_proto STATIC ${caustics_proto_outputs})
# Generated code is not ours: no project warnings; -isystem keeps its warnings out of
# the files that include it.
target_include_directories(caustics_proto SYSTEM PUBLIC ${caustics_proto_gen_dir})
target_link_libraries(caustics_proto PUBLIC protobuf::libprotobuf gRPC::grpc++
  caustics_settings)

# The caustics.v1 <-> domain codec shared by the worker and the server.
add_subdirectory(codec)
