# SPDX-License-Identifier: Apache-2.0
target_sources(caustics_common PRIVATE excerpt.cpp host_port.cpp huge_buffer.cpp log.cpp
  output_files.cpp progress.cpp)
