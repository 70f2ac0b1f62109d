# SPDX-License-Identifier: Apache-2.0
# caustics_store: the SQLite-backed table and mesh store (the only SQLite user).
