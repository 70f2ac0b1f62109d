# SPDX-License-Identifier: Apache-2.0
target_sources(caustics_common PRIVATE host_port.cpp log.cpp progress.cpp)
