# SPDX-License-Identifier: Apache-2.0
# Command-line tools. caustics-bounds runs in-process on caustics_common (no server).
add_subdirectory(image)
add_subdirectory(render)
add_subdirectory(net)

# The flag loop and usage-error reporting shared by the three tools (cli/cli_args.h).
# With the output checks of cli/cli_outputs.h (same file, writability) they all run.
add_library(caustics_cli_args STATIC cli/cli_args.cpp cli/cli_outputs.cpp)
target_include_directories(caustics_cli_args PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(caustics_cli_args PUBLIC caustics_common PRIVATE caustics_warnings)

add_executable(caustics-bounds cli/bounds_main.cpp cli/scene_summary.cpp
  cli/bounds_report.cpp)
target_link_libraries(caustics-bounds PRIVATE caustics_cli_args caustics_common
  caustics_warnings)
target_compile_definitions(caustics-bounds PRIVATE
  CAUSTICS_VERSION="${PROJECT_VERSION}")

# caustics-render: the render worker (CONTRACT.md). Tables come from render_tables.cpp.
add_executable(caustics-render cli/render_main.cpp cli/render_options.cpp
  cli/render_output.cpp cli/render_tables.cpp cli/scene_summary.cpp)
target_link_libraries(caustics-render PRIVATE caustics_cli_args caustics_render
  caustics_image caustics_common caustics_warnings)
target_compile_definitions(caustics-render PRIVATE CAUSTICS_VERSION="${PROJECT_VERSION}")
# Tables through the cache service: remote (--server) or embedded (client/net).
target_link_libraries(caustics-render PRIVATE caustics_net_embedded)

# caustics-cache: the cache inspection CLI (CONTRACT.md). Offline (--db) it opens the
# server's DB through caustics_store; --server talks caustics.v1 through client/net.
add_executable(caustics-cache cli/cache_main.cpp cli/cache_commands.cpp cli/cache_admin.cpp
  cli/cache_db_backend.cpp cli/cache_server_backend.cpp cli/cache_server_meshes.cpp
  cli/cache_format.cpp cli/cache_json.cpp cli/cache_jobs.cpp)
target_link_libraries(caustics-cache PRIVATE caustics_cli_args caustics_store
  caustics_net_admin caustics_common nlohmann_json::nlohmann_json caustics_warnings)
target_compile_definitions(caustics-cache PRIVATE CAUSTICS_VERSION="${PROJECT_VERSION}")

# caustics-merge: sums the tile EXRs of one render into the frame (README "Tiles").
add_executable(caustics-merge cli/merge_main.cpp)
target_link_libraries(caustics-merge PRIVATE caustics_cli_args caustics_image
  caustics_warnings)
