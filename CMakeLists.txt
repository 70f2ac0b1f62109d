# SPDX-License-Identifier: Apache-2.0
# caustics: precompute cache service for Bernstein bounds of specular caustics.
cmake_minimum_required(VERSION 3.25)
project(caustics VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CAUSTICS_ENABLE_TESTS "Build the unit and integration tests" ON)
option(CAUSTICS_ENABLE_BENCHMARKS "Build the Google Benchmark targets" OFF)
set(CAUSTICS_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# CI build type: optimized, debug info, assertions kept (ccache's "CI" type).
set(CMAKE_CXX_FLAGS_CI "-O2 -g" CACHE STRING "" FORCE)
# RelWithDebInfo keeps assertions too: bounds code relies on CAUSTICS_CHECK.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g" CACHE STRING "" FORCE)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Every dependency the project names is found here, so that a missing install step
# shows at configure time (DEPENDENCIES.md lists the verified targets).
find_package(Threads REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(tl-expected CONFIG REQUIRED)   # tl::expected (Result<T>)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
find_package(embree 3 CONFIG REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(Protobuf 3.21 REQUIRED)
find_package(gRPC 1.51 CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)

add_library(caustics_warnings INTERFACE)
target_compile_options(caustics_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)

add_library(caustics_settings INTERFACE)
if(CAUSTICS_SANITIZE)
  target_compile_options(caustics_settings INTERFACE -fsanitize=${CAUSTICS_SANITIZE}
    -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(caustics_settings INTERFACE -fsanitize=${CAUSTICS_SANITIZE})
endif()

add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(client)

if(CAUSTICS_ENABLE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
