# SPDX-License-Identifier: Apache-2.0
# Command-line tools. caustics-bounds runs in-process on caustics_common (no server).
add_subdirectory(image)
add_subdirectory(render)
add_executable(caustics-bounds cli/bounds_main.cpp cli/scene_summary.cpp
  cli/bounds_report.cpp)
target_link_libraries(caustics-bounds PRIVATE caustics_common caustics_warnings)
target_compile_definitions(caustics-bounds PRIVATE
  CAUSTICS_VERSION="${PROJECT_VERSION}")
