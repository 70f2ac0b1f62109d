# SPDX-License-Identifier: Apache-2.0
# caustics-server and its libraries: store (the only SQLite user), jobs, service.
add_subdirectory(store)
