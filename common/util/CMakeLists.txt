# SPDX-License-Identifier: Apache-2.0
target_sources(caustics_common PRIVATE log.cpp progress.cpp)
