# SPDX-License-Identifier: Apache-2.0
# caustics-server command line and listen policy.
target_sources(caustics_server_lib PRIVATE server_config.cpp)
