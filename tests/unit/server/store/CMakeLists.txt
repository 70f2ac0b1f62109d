# SPDX-License-Identifier: Apache-2.0
# Store tests on real SQLite files in temp dirs: round trips, corruption, schema versions,
# read-only opens, jobs, eviction, kill -9 crash safety, concurrent readers. The tests
# link SQLite themselves only to damage files with raw statements.
caustics_add_unit_test(unit_store_tests
  store_basic_test.cpp
  store_corruption_test.cpp
  store_crash_test.cpp
  store_jobs_test.cpp
  store_lock_test.cpp)
target_link_libraries(unit_store_tests PRIVATE caustics_store SQLite::SQLite3
  PkgConfig::XXHASH)
