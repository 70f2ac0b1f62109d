# SPDX-License-Identifier: Apache-2.0
# Command-line integration tests (bash): run the built tools on generated scenes that use
# the vendored test meshes (tests/data/meshes), and on broken inputs.
add_test(NAME bounds_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bounds_cli_test.sh
          $<TARGET_FILE:caustics-bounds> ${CAUSTICS_TEST_MESHES_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(bounds_cli PROPERTIES LABELS integration TIMEOUT 900)

# caustics-server over loopback (real SQLite file in a temp dir, in-process server or the
# binary as a child process), driven through the generated caustics.v1 stubs.
add_library(caustics_server_harness STATIC server_harness.cpp)
target_link_libraries(caustics_server_harness PUBLIC caustics_server_lib caustics_net
  GTest::gtest PRIVATE caustics_warnings)
target_compile_definitions(caustics_server_harness PRIVATE
  CAUSTICS_TEST_MESHES="${CAUSTICS_TEST_MESHES_DIR}"
  CAUSTICS_SERVER_BINARY="$<TARGET_FILE:caustics-server>")
add_executable(server_integration_test
  server_admin_test.cpp
  server_cache_test.cpp
  server_errors_test.cpp
  server_key_test.cpp
  server_load_test.cpp
  server_progress_test.cpp
  server_conn_test.cpp
  server_restart_test.cpp)
target_link_libraries(server_integration_test PRIVATE caustics_server_harness
  caustics_warnings GTest::gtest_main)
target_compile_definitions(server_integration_test PRIVATE
  CAUSTICS_TEST_MESHES="${CAUSTICS_TEST_MESHES_DIR}"
  CAUSTICS_SERVER_BINARY="$<TARGET_FILE:caustics-server>")
add_dependencies(server_integration_test caustics-server)
gtest_discover_tests(server_integration_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS integration TIMEOUT 600)
# gRPC fuzz (issue 14): seeded adversarial calls on every RPC against the server binary,
# then the server must still serve correctly and the DB verify (well under a minute).
add_executable(server_fuzz_test server_fuzz_test.cpp server_fuzz_cases.cpp)
target_link_libraries(server_fuzz_test PRIVATE caustics_server_harness caustics_warnings
  GTest::gtest_main)
add_dependencies(server_fuzz_test caustics-server)
# (add_test, not gtest_discover_tests: the latter splits a LABELS list into arguments.)
add_test(NAME server_fuzz COMMAND server_fuzz_test)
set_tests_properties(server_fuzz PROPERTIES LABELS "integration;fuzz" TIMEOUT 300)
# Soak (issue 14): 32 worker threads (the real client flow) against one server process
# while tables are evicted and the server restarted (SIGTERM, SIGKILL); about 75 s
# (CAUSTICS_SOAK_SECONDS, default 60).
add_executable(server_soak_test server_soak_test.cpp)
target_link_libraries(server_soak_test PRIVATE caustics_server_harness caustics_warnings
  GTest::gtest_main)
add_dependencies(server_soak_test caustics-server)
add_test(NAME server_soak COMMAND server_soak_test)
set_tests_properties(server_soak PROPERTIES LABELS "integration;soak" TIMEOUT 600)
add_test(NAME server_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server_cli_test.sh $<TARGET_FILE:caustics-server>)
set_tests_properties(server_cli PROPERTIES LABELS integration TIMEOUT 120)

# caustics-cache --db on a store file filled by caustics-cache-fixture (the tables of two
# small scenes, computed in-process, with their mesh), checked against caustics-bounds.
add_executable(caustics-cache-fixture cache_fixture_main.cpp)
target_link_libraries(caustics-cache-fixture PRIVATE caustics_store caustics_common
  caustics_warnings)
add_test(NAME cache_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cache_cli_test.sh
          $<TARGET_FILE:caustics-cache> $<TARGET_FILE:caustics-cache-fixture>
          $<TARGET_FILE:caustics-bounds> ${PROJECT_SOURCE_DIR})
set_tests_properties(cache_cli PROPERTIES LABELS integration TIMEOUT 600)

# caustics-cache --db on a DB the user may read but not write (0444 file, 0555 folder; as
# root through setpriv as nobody): every read-only command works, no file appears.
add_test(NAME cache_readonly
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cache_readonly_test.sh
          $<TARGET_FILE:caustics-cache> $<TARGET_FILE:caustics-cache-fixture>
          ${PROJECT_SOURCE_DIR})
set_tests_properties(cache_readonly PROPERTIES LABELS integration TIMEOUT 300)

# The worker's cache flow (client/net) against the real service library on a loopback
# port and a SQLite file in a temp dir: miss then hit, bit-equal tables, uploads of
# missing meshes only, resume after a dropped connection, failures, embedded mode.
add_executable(worker_integration_test
  worker_cache_test.cpp
  worker_connect_test.cpp
  worker_drop_proxy.cpp
  worker_embedded_test.cpp
  worker_store_test.cpp
  worker_test_env.cpp)
target_link_libraries(worker_integration_test PRIVATE caustics_net_embedded caustics_warnings
  gRPC::grpc++ SQLite::SQLite3 GTest::gtest_main)
target_compile_definitions(worker_integration_test PRIVATE
  CAUSTICS_TEST_MESHES="${CAUSTICS_TEST_MESHES_DIR}")
gtest_discover_tests(worker_integration_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS integration TIMEOUT 300)

# caustics-render's table acquisition with the real binaries: embedded cache (default
# location, --cache-db), a caustics-server process (miss, then hit on a re-render), and
# the server gone (in-process fallback, --require-server failing fast).
add_test(NAME worker_render
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/worker_render_test.sh
          $<TARGET_FILE:caustics-render> $<TARGET_FILE:caustics-server>
          $<TARGET_FILE:caustics-cache> ${CAUSTICS_TEST_MESHES_DIR})
set_tests_properties(worker_render PROPERTIES LABELS integration TIMEOUT 300)

# Who may use a DB file: a render killed mid-precompute leaves a stale job that the next
# render neither runs nor waits for and caustics-cache jobs drops; server vs render locks.
add_test(NAME db_owner
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/db_owner_test.sh
          $<TARGET_FILE:caustics-render> $<TARGET_FILE:caustics-server>
          $<TARGET_FILE:caustics-cache> ${CAUSTICS_TEST_MESHES_DIR})
set_tests_properties(db_owner PROPERTIES LABELS integration TIMEOUT 300)

# caustics-cache --server against a caustics-server process on an ephemeral loopback port
# (its DB filled by caustics-cache-fixture), every command checked against --db.
add_test(NAME cache_server_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cache_server_cli_test.sh
          $<TARGET_FILE:caustics-cache> $<TARGET_FILE:caustics-cache-fixture>
          $<TARGET_FILE:caustics-server> ${PROJECT_SOURCE_DIR})
set_tests_properties(cache_server_cli PROPERTIES LABELS integration TIMEOUT 600)

# caustics-render on a tiny scene in every mode, EXR attributes read back with
# caustics-imgdiff, tiles, irradiance maps, broken inputs (exit codes, messages, no output).
add_test(NAME render_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render_cli_test.sh
          $<TARGET_FILE:caustics-render> $<TARGET_FILE:caustics-imgdiff>
          ${CAUSTICS_TEST_MESHES_DIR})
set_tests_properties(render_cli PROPERTIES LABELS integration TIMEOUT 300)

# caustics-render with quad and sphere lights in every mode (issue 13; no tables).
add_test(NAME area_light_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/area_light_cli_test.sh
          $<TARGET_FILE:caustics-render> $<TARGET_FILE:caustics-imgdiff>
          ${CAUSTICS_TEST_MESHES_DIR} $<TARGET_FILE:caustics-bounds>)
set_tests_properties(area_light_cli PROPERTIES LABELS integration TIMEOUT 300)

# caustics-merge: tile parts sum to the whole render; incomplete, repeated or mixed parts
# are refused.
add_test(NAME merge_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/merge_cli_test.sh
          $<TARGET_FILE:caustics-render> $<TARGET_FILE:caustics-merge>
          $<TARGET_FILE:caustics-imgdiff> ${CAUSTICS_TEST_MESHES_DIR})
set_tests_properties(merge_cli PROPERTIES LABELS integration TIMEOUT 300)

# Outputs never replace inputs or special files, unwritable folders are found before any
# work, a failed render leaves no output (issue 14, defects 5 and 6): all four tools.
add_test(NAME output_files_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/output_files_cli_test.sh
          $<TARGET_FILE:caustics-render> $<TARGET_FILE:caustics-bounds>
          $<TARGET_FILE:caustics-cache> $<TARGET_FILE:caustics-cache-fixture>
          $<TARGET_FILE:caustics-merge> ${CAUSTICS_TEST_MESHES_DIR})
set_tests_properties(output_files_cli PROPERTIES LABELS integration TIMEOUT 300)

# Stated limits for the sizes a user controls, checked before any work, and messages that
# name the problem and quote user text only as a short escaped excerpt (issue 14,
# defects 4 and 10).
add_test(NAME limits_messages_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/limits_messages_cli_test.sh
          $<TARGET_FILE:caustics-render> $<TARGET_FILE:caustics-bounds>
          $<TARGET_FILE:caustics-cache> $<TARGET_FILE:caustics-merge>
          ${CAUSTICS_TEST_MESHES_DIR})
set_tests_properties(limits_messages_cli PROPERTIES LABELS integration TIMEOUT 300)
