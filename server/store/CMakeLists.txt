# SPDX-License-Identifier: Apache-2.0
# caustics_store: the SQLite-backed table and mesh store (the only SQLite user).
add_library(caustics_store STATIC
  db_lock.cpp
  migrations.cpp
  payload_check.cpp
  sqlite_db.cpp
  sqlite_jobs.cpp
  sqlite_stats.cpp
  sqlite_store.cpp
  sqlite_table_reads.cpp
  sqlite_tables.cpp
  statistic.cpp
  store.cpp)
target_include_directories(caustics_store PUBLIC ${PROJECT_SOURCE_DIR})
# SQLite stays PRIVATE: store.h and sqlite_store.h do not include sqlite3.h.
target_link_libraries(caustics_store
  PUBLIC caustics_common
  PRIVATE SQLite::SQLite3 PkgConfig::XXHASH caustics_warnings)
