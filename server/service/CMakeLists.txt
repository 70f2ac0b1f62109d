# SPDX-License-Identifier: Apache-2.0
# gRPC handlers (proto <-> domain), the domain core they call, and the server host.
target_sources(caustics_server_lib PRIVATE
  cache_core.cpp
  cache_core_admin.cpp
  convert.cpp
  service_admin.cpp
  service_host.cpp
  service_jobs.cpp
  service_tables.cpp
  status.cpp
  table_summary.cpp)
