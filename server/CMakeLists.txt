# SPDX-License-Identifier: Apache-2.0
# caustics-server and its libraries: store (the only SQLite user), jobs, service, config.
add_subdirectory(store)

find_package(fmt CONFIG REQUIRED)

# caustics_server_lib: scheduler, handlers, host and config; linked by caustics-server, by
# the integration tests and by the worker's embedded mode.
add_library(caustics_server_lib STATIC)
target_include_directories(caustics_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(caustics_server_lib
  PUBLIC caustics_common caustics_store caustics_proto caustics_proto_codec gRPC::grpc++
  PRIVATE caustics_warnings gRPC::grpc++_reflection fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(caustics_server_lib PRIVATE CAUSTICS_VERSION="${PROJECT_VERSION}")
add_subdirectory(jobs)
add_subdirectory(service)
add_subdirectory(config)
add_subdirectory(api)

add_executable(caustics-server main.cpp)
target_link_libraries(caustics-server PRIVATE caustics_server_lib caustics_warnings fmt::fmt)
target_compile_definitions(caustics-server PRIVATE CAUSTICS_VERSION="${PROJECT_VERSION}")
