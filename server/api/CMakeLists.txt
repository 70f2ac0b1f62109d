# SPDX-License-Identifier: Apache-2.0
# The server's public API (the only server/ headers client/ may include): running the
# service in-process (embedded_server.h, in caustics_server_lib) and opening a cache DB
# offline (offline_store.h, in caustics_store, so caustics-cache needs no service code).
target_sources(caustics_server_lib PRIVATE embedded_server.cpp)
target_sources(caustics_store PRIVATE offline_store.cpp)
